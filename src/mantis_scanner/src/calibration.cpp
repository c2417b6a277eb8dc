#include <mantis_scanner/calibration.hpp>

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

namespace mantis_scanner
{

BoardSpec BoardSpec::parse(const std::string & text, double square_m)
{
  const auto x = text.find_first_of("xX");
  BoardSpec b;
  try {
    if (x == std::string::npos) {
      throw std::invalid_argument("no 'x'");
    }
    size_t used = 0;
    b.cols = std::stoi(text.substr(0, x), &used);
    if (used != x) {
      throw std::invalid_argument("trailing text");
    }
    const std::string r = text.substr(x + 1);
    b.rows = std::stoi(r, &used);
    if (used != r.size()) {
      throw std::invalid_argument("trailing text");
    }
  } catch (const std::logic_error &) {
    throw std::invalid_argument("board '" + text + "': expected COLSxROWS inner corners, e.g. 8x6");
  }
  b.square_m = square_m;
  b.validate();
  return b;
}

void BoardSpec::validate() const
{
  if (cols < 2 || rows < 2) {
    throw std::invalid_argument("board: need at least 2x2 inner corners");
  }
  if (!(square_m > 0.0) || square_m > 10.0) {
    throw std::invalid_argument("board: square size must be in (0, 10] metres");
  }
}

std::vector<cv::Point3f> BoardSpec::object_points() const
{
  std::vector<cv::Point3f> p;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      p.emplace_back(static_cast<float>(c * square_m), static_cast<float>(r * square_m), 0.0f);
    }
  }
  return p;
}

bool find_board_corners(
  const cv::Mat & image, const BoardSpec & board, std::vector<cv::Point2f> & corners, int subpix_window)
{
  cv::Mat gray;
  if (image.channels() == 3) {
    cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
  } else {
    gray = image;
  }
  corners.clear();
  const bool found = cv::findChessboardCorners(gray, cv::Size(board.cols, board.rows), corners,
      cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE);
  if (!found) {
    return false;
  }
  cv::cornerSubPix(gray, corners, cv::Size(subpix_window, subpix_window), cv::Size(-1, -1),
    cv::TermCriteria(cv::TermCriteria::EPS | cv::TermCriteria::COUNT, 30, 1e-4));
  return true;
}

namespace
{
cv::Mat read_image(const std::string & file, int flags)
{
  cv::Mat m = cv::imread(file, flags);
  if (m.empty()) {
    throw std::invalid_argument("cannot read image '" + file + "'");
  }
  return m;
}
}  // namespace

CameraCalibrationResult calibrate_camera(
  const std::vector<std::string> & files, const BoardSpec & board,
  const CameraCalibrationOptions & options, const ProgressFn & progress)
{
  board.validate();
  CameraCalibrationResult res;
  std::vector<std::vector<cv::Point3f>> obj;
  std::vector<std::vector<cv::Point2f>> img;
  cv::Size size;
  const auto op = board.object_points();
  for (size_t i = 0; i < files.size(); ++i) {
    const cv::Mat gray = read_image(files[i], cv::IMREAD_GRAYSCALE);
    if (size.area() == 0) {
      size = gray.size();
    } else if (gray.size() != size) {
      throw std::invalid_argument("image '" + files[i] + "' is " + std::to_string(gray.cols) + "x" +
              std::to_string(gray.rows) + ", the first image is " + std::to_string(size.width) + "x" +
              std::to_string(size.height));
    }
    std::vector<cv::Point2f> corners;
    const bool ok = find_board_corners(gray, board, corners, options.subpix_window);
    if (ok) {
      obj.push_back(op);
      img.push_back(corners);
      res.used_images.push_back(files[i]);
    } else {
      res.rejected_images.push_back(files[i]);
    }
    if (progress) {
      progress(i + 1, files.size(), files[i], ok ? "board found" : "board NOT found");
    }
  }
  if (obj.size() < 3) {
    throw std::invalid_argument("camera calibration: the board was found in " +
            std::to_string(obj.size()) + " images, need at least 3");
  }
  int flags = 0;
  cv::Mat K = cv::Mat::eye(3, 3, CV_64F);
  if (options.fix_aspect_ratio) {
    flags |= cv::CALIB_FIX_ASPECT_RATIO;
  }
  if (options.zero_tangent_dist) {
    flags |= cv::CALIB_ZERO_TANGENT_DIST;
  }
  cv::Mat D;
  std::vector<cv::Mat> rvecs, tvecs;
  res.rms_px = cv::calibrateCamera(obj, img, size, K, D, rvecs, tvecs, flags);
  res.info.width = size.width;
  res.info.height = size.height;
  cv::cv2eigen(K, res.info.camera_matrix);
  res.info.distortion.assign(D.begin<double>(), D.end<double>());
  res.info.distortion_model = "plumb_bob";
  res.info.projection.setZero();
  res.info.projection.leftCols<3>() = res.info.camera_matrix;
  return res;
}

PlaneFit fit_plane(const std::vector<Eigen::Vector3d> & points, const PlaneFitOptions & options)
{
  if (points.size() < 3) {
    throw std::invalid_argument("fit_plane: need at least 3 points, got " + std::to_string(points.size()));
  }
  std::vector<char> inlier(points.size(), 1);
  PlaneFit fit;
  fit.total = points.size();
  for (int it = 0; it <= options.robust_iterations; ++it) {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    size_t n = 0;
    for (size_t i = 0; i < points.size(); ++i) {
      if (inlier[i]) {
        mean += points[i];
        ++n;
      }
    }
    if (n < 3) {
      throw std::invalid_argument("fit_plane: fewer than 3 inliers left");
    }
    mean /= static_cast<double>(n);
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (size_t i = 0; i < points.size(); ++i) {
      if (inlier[i]) {
        const Eigen::Vector3d q = points[i] - mean;
        cov += q * q.transpose();
      }
    }
    Eigen::JacobiSVD<Eigen::Matrix3d> svd(cov, Eigen::ComputeFullU);
    const Eigen::Vector3d s = svd.singularValues();
    if (!(s(1) > 1e-12 * std::max(1.0, s(0)))) {
      throw std::invalid_argument("fit_plane: points are collinear or coincident");
    }
    Plane p{svd.matrixU().col(2), 0.0};
    p.d = -p.normal.dot(mean);
    fit.plane = p.normalised();
    // Residuals, robust sigma, new inlier set.
    std::vector<double> res(points.size());
    std::vector<double> abs_in;
    double ss = 0.0;
    for (size_t i = 0; i < points.size(); ++i) {
      res[i] = fit.plane.signed_distance(points[i]);
      if (inlier[i]) {
        abs_in.push_back(std::abs(res[i]));
        ss += res[i] * res[i];
      }
    }
    fit.inliers = n;
    fit.rms_m = std::sqrt(ss / static_cast<double>(n));
    if (it == options.robust_iterations) {
      break;
    }
    std::nth_element(abs_in.begin(), abs_in.begin() + static_cast<long>(abs_in.size() / 2), abs_in.end());
    const double sigma = 1.4826 * abs_in[abs_in.size() / 2];
    const double lim = options.outlier_sigma * std::max(sigma, 1e-9);
    bool changed = false;
    for (size_t i = 0; i < points.size(); ++i) {
      const char keep = std::abs(res[i]) <= lim ? 1 : 0;
      changed |= keep != inlier[i];
      inlier[i] = keep;
    }
    if (!changed) {
      break;
    }
  }
  return fit;
}

namespace
{
// Points within `tol` of the best 3-D line through them (seeded RANSAC, then a PCA refit).
std::vector<Eigen::Vector3d> line_inliers(
  const std::vector<Eigen::Vector3d> & pts, double tol, std::uint32_t seed)
{
  if (pts.size() < 2) {
    return {};
  }
  std::mt19937 rng(seed);
  std::uniform_int_distribution<size_t> pick(0, pts.size() - 1);
  auto dist = [](const Eigen::Vector3d & p, const Eigen::Vector3d & a, const Eigen::Vector3d & dir) {
      const Eigen::Vector3d q = p - a;
      return (q - q.dot(dir) * dir).norm();
    };
  Eigen::Vector3d best_a = pts[0], best_d = Eigen::Vector3d::UnitY();
  size_t best_n = 0;
  for (int it = 0; it < 300; ++it) {
    const size_t i = pick(rng), j = pick(rng);
    const Eigen::Vector3d d = pts[j] - pts[i];
    if (d.norm() < 10.0 * tol) {
      continue;
    }
    const Eigen::Vector3d dir = d.normalized();
    size_t n = 0;
    for (const auto & p : pts) {
      n += dist(p, pts[i], dir) <= tol ? 1 : 0;
    }
    if (n > best_n) {
      best_n = n;
      best_a = pts[i];
      best_d = dir;
    }
  }
  for (int refit = 0; refit < 2; ++refit) {
    std::vector<Eigen::Vector3d> in;
    for (const auto & p : pts) {
      if (dist(p, best_a, best_d) <= tol) {
        in.push_back(p);
      }
    }
    if (in.size() < 2) {
      return {};
    }
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto & p : in) {mean += p;}
    mean /= static_cast<double>(in.size());
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (const auto & p : in) {cov += (p - mean) * (p - mean).transpose();}
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
    best_a = mean;
    best_d = es.eigenvectors().col(2);
  }
  std::vector<Eigen::Vector3d> out;
  for (const auto & p : pts) {
    if (dist(p, best_a, best_d) <= tol) {
      out.push_back(p);
    }
  }
  return out;
}
}  // namespace

LaserImagePoints laser_points_from_image(
  const CameraModel & camera, const cv::Mat & image, const BoardSpec & board,
  const LaserCalibrationOptions & options, int subpix_window, const cv::Mat & laser_off)
{
  LaserImagePoints out;
  if (image.cols != camera.width() || image.rows != camera.height()) {
    throw std::invalid_argument("laser calibration image size differs from the camera's");
  }
  if (!laser_off.empty() && (laser_off.size() != image.size() || laser_off.type() != image.type())) {
    throw std::invalid_argument("laser calibration: the laser-off frame differs in size or type "
            "from the laser image");
  }
  std::vector<cv::Point2f> corners;
  if (!find_board_corners(laser_off.empty() ? image : laser_off, board, corners, subpix_window)) {
    return out;
  }
  out.board_found = true;
  const CameraInfo & ci = camera.info();
  cv::Mat K, D;
  cv::eigen2cv(ci.camera_matrix, K);
  D = cv::Mat(ci.distortion, true).reshape(1, 1);
  cv::Mat rvec, tvec;
  cv::solvePnP(board.object_points(), corners, K, D, rvec, tvec);
  cv::Mat Rcv;
  cv::Rodrigues(rvec, Rcv);
  Eigen::Matrix3d R;
  Eigen::Vector3d t;
  cv::cv2eigen(Rcv, R);
  cv::cv2eigen(tvec, t);
  const Eigen::Vector3d n = R.col(2);  // board normal in the camera frame
  const double d = -n.dot(t);
  // Board polygon grown by the margin, sampled along its edges (distortion bends them).
  const double m = options.board_margin_squares * board.square_m;
  const double x0 = -m, y0 = -m;
  const double x1 = (board.cols - 1) * board.square_m + m, y1 = (board.rows - 1) * board.square_m + m;
  std::vector<cv::Point3d> edge;
  const int kSteps = 16;
  for (int i = 0; i < kSteps; ++i) {edge.emplace_back(x0 + (x1 - x0) * i / kSteps, y0, 0.0);}
  for (int i = 0; i < kSteps; ++i) {edge.emplace_back(x1, y0 + (y1 - y0) * i / kSteps, 0.0);}
  for (int i = 0; i < kSteps; ++i) {edge.emplace_back(x1 - (x1 - x0) * i / kSteps, y1, 0.0);}
  for (int i = 0; i < kSteps; ++i) {edge.emplace_back(x0, y1 - (y1 - y0) * i / kSteps, 0.0);}
  std::vector<cv::Point2d> poly_d;
  cv::projectPoints(edge, rvec, tvec, K, D, poly_d);
  std::vector<cv::Point> poly;
  for (const auto & p : poly_d) {
    poly.emplace_back(static_cast<int>(std::lround(p.x)), static_cast<int>(std::lround(p.y)));
  }
  cv::Mat mask = cv::Mat::zeros(image.size(), CV_8UC1);
  cv::fillPoly(mask, std::vector<std::vector<cv::Point>>{poly}, cv::Scalar(255));
  std::vector<ColumnRange> ranges(static_cast<size_t>(image.rows));
  for (int y = 0; y < image.rows; ++y) {
    const std::uint8_t * r = mask.ptr<std::uint8_t>(y);
    int a = 0;
    while (a < image.cols && !r[a]) {++a;}
    int b = image.cols;
    while (b > a && !r[b - 1]) {--b;}
    ranges[static_cast<size_t>(y)] = {a, b};
  }
  StripeExtractor ex(options.stripe);
  if (!laser_off.empty()) {
    ex.set_ambient(laser_off);
  }
  StripeProfile prof;
  ex.extract(image, prof, &ranges);
  for (int y = 0; y < image.rows; ++y) {
    if (!prof.found(y)) {
      continue;
    }
    const float u = prof.column[static_cast<size_t>(y)];
    // Keep samples strictly inside the polygon (not at its clipped edge).
    const int ui = static_cast<int>(std::lround(u));
    const auto & rg = ranges[static_cast<size_t>(y)];
    if (ui <= rg.begin + 1 || ui >= rg.end - 2) {
      continue;
    }
    const Eigen::Vector3d ray = camera.ray(u, y);
    const double den = n.dot(ray);
    if (std::abs(den) < 1e-9) {
      continue;
    }
    const double s = -d / den;
    if (s > 0.0) {
      out.points_camera.push_back(s * ray);
    }
  }
  out.candidates = out.points_camera.size();
  if (options.line_inlier_m > 0.0) {
    out.points_camera = line_inliers(out.points_camera, options.line_inlier_m, options.seed);
  }
  if (static_cast<int>(out.points_camera.size()) < options.min_points_per_image) {
    out.points_camera.clear();
  }
  return out;
}

LaserCalibrationResult calibrate_laser_plane(
  const CameraModel & camera, const std::vector<std::string> & files, const BoardSpec & board,
  const LaserCalibrationOptions & options, const ProgressFn & progress)
{
  board.validate();
  options.stripe.validate();
  LaserCalibrationResult res;
  std::vector<Eigen::Vector3d> all;
  for (size_t i = 0; i < files.size(); ++i) {
    const cv::Mat img = read_image(files[i], cv::IMREAD_COLOR);
    LaserImagePoints lp = laser_points_from_image(camera, img, board, options);
    lp.file = files[i];
    all.insert(all.end(), lp.points_camera.begin(), lp.points_camera.end());
    if (progress) {
      progress(i + 1, files.size(), files[i], lp.board_found ?
        std::to_string(lp.points_camera.size()) + " of " + std::to_string(lp.candidates) +
        " stripe points on the board kept" : "board NOT found");
    }
    res.images.push_back(std::move(lp));
  }
  if (all.size() < 3) {
    throw std::invalid_argument("laser calibration: only " + std::to_string(all.size()) +
            " stripe points on the board in " + std::to_string(files.size()) + " images");
  }
  res.fit = fit_plane(all, options.fit);
  return res;
}

StageModel fit_stage_model(
  const std::vector<PlaneAtAngle> & planes, double * rms_axis_m, double known_scale_rad_per_tick)
{
  if (planes.size() < 2) {
    throw std::invalid_argument("fit_stage_model: need planes at 2 or more stage angles");
  }
  if (!(known_scale_rad_per_tick >= 0.0) || !std::isfinite(known_scale_rad_per_tick)) {
    throw std::invalid_argument("fit_stage_model: known_scale_rad_per_tick must be >= 0 (0 = fit it)");
  }
  // The axis lies in every plane: its direction w is orthogonal to all normals, and a point p on
  // it satisfies n_i.p + d_i = 0 for all i.
  const size_t k = planes.size();
  Eigen::MatrixXd N(static_cast<long>(k), 3);
  Eigen::VectorXd dv(static_cast<long>(k));
  for (size_t i = 0; i < k; ++i) {
    const Plane p = planes[i].plane.normalised();
    N.row(static_cast<long>(i)) = p.normal.transpose();
    dv(static_cast<long>(i)) = p.d;
  }
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(N, Eigen::ComputeFullV);
  const Eigen::Vector3d sv = svd.singularValues();
  // Two planes 0.5 degree apart give a second singular value of about 0.006.
  if (!(sv(1) > 5e-3)) {
    throw std::invalid_argument(
            "fit_stage_model: the planes are (nearly) parallel, less than ~0.5 degree apart; the rotation "
            "axis is undefined (were the images taken at different stage positions?)");
  }
  Eigen::Vector3d w = svd.matrixV().col(2);
  // Minimum-norm point: solve in the span of the two leading right singular vectors.
  Eigen::Matrix<double, 3, 2> V2 = svd.matrixV().leftCols<2>();
  const Eigen::Vector2d c = (N * V2).colPivHouseholderQr().solve(-dv);
  const Eigen::Vector3d p0 = V2 * c;
  if (rms_axis_m != nullptr) {
    *rms_axis_m = std::sqrt((N * p0 + dv).squaredNorm() / static_cast<double>(k));
  }
  // Orient w so that angles increase with the stage angle.
  const Plane first = planes.front().plane.normalised();
  auto angle_of = [&](const Plane & p) {
      // Signed rotation about w from the first normal to this one (normals projected on w's
      // orthogonal complement).
      const Eigen::Vector3d a = (first.normal - first.normal.dot(w) * w).normalized();
      Eigen::Vector3d b = p.normal - p.normal.dot(w) * w;
      b.normalize();
      return std::atan2(a.cross(b).dot(w), a.dot(b));
    };
  std::vector<double> th(k);
  for (size_t i = 0; i < k; ++i) {
    Plane p = planes[i].plane.normalised();
    // Normals of plane fits can flip; pick the sign closest to the first normal.
    if (p.normal.dot(first.normal) < 0.0) {
      p.normal = -p.normal;
      p.d = -p.d;
    }
    th[i] = angle_of(p);
  }
  // Linear fit th = s * a + o.
  double sa = 0, st = 0, saa = 0, sat = 0;
  for (size_t i = 0; i < k; ++i) {
    const double a = planes[i].ticks;
    sa += a; st += th[i]; saa += a * a; sat += a * th[i];
  }
  const double kk = static_cast<double>(k);
  const double den = kk * saa - sa * sa;
  if (!(std::abs(den) > 1e-12)) {
    throw std::invalid_argument("fit_stage_model: the stage angles must differ");
  }
  double s = (kk * sat - sa * st) / den;
  double o = (st - s * sa) / kk;
  if (s < 0.0) {
    w = -w;
    s = -s;
    o = -o;
    for (double & t : th) {
      t = -t;
    }
  }
  if (known_scale_rad_per_tick > 0.0) {
    // Angles grow with the ticks (w oriented above); only the offset remains: mean(th - s a).
    s = known_scale_rad_per_tick;
    double so = 0.0;
    for (size_t i = 0; i < k; ++i) {
      so += th[i] - s * planes[i].ticks;
    }
    o = so / kk;
  }
  StageModel m;
  m.axis_point = p0;
  m.axis_direction = w;
  m.rotating = true;
  m.encoder_scale_rad_per_tick = s;
  m.angle_offset_rad = o;
  m.base_plane = first;
  return m;
}

}  // namespace mantis_scanner
