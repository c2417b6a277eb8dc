#include <mantis_scanner/calibration.hpp>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <random>

using namespace mantis_scanner;
namespace fs = std::filesystem;

namespace
{

const BoardSpec kBoard{8, 6, 0.04};

CameraInfo true_camera()
{
  CameraInfo c = CameraInfo::pinhole(640, 480, 610.0, 605.0, 318.0, 242.0);
  c.distortion = {0.09, -0.15, 0.0, 0.0, 0.0};
  return c;
}

// Undistorted ray at a sub-pixel position, bilinear in the camera's per-pixel ray table (exact
// undistortion per sample would be far too slow for supersampled rendering).
Eigen::Vector3d ray_at(const CameraModel & cam, double x, double y)
{
  const int u0 = std::clamp(static_cast<int>(std::floor(x)), 0, cam.width() - 2);
  const int v0 = std::clamp(static_cast<int>(std::floor(y)), 0, cam.height() - 2);
  const double a = x - u0, b = y - v0;
  const Eigen::Vector3f r = (1 - a) * (1 - b) * cam.pixel_ray(u0, v0) + a * (1 - b) * cam.pixel_ray(u0 + 1, v0) +
    (1 - a) * b * cam.pixel_ray(u0, v0 + 1) + a * b * cam.pixel_ray(u0 + 1, v0 + 1);
  return r.cast<double>();
}

// Renders the board (8x6 inner corners, 40 mm squares, white margin of 2 squares) at pose
// (R, t): board frame -> camera, 3x3 supersampling; optionally a green laser line where the
// laser plane meets the board (Gaussian, sigma 1 mm).
cv::Mat render_board(const CameraModel & cam, const Eigen::Matrix3d & R, const Eigen::Vector3d & t,
  const Plane * laser, std::uint32_t seed)
{
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.5);
  const Eigen::Vector3d n = R.col(2);
  const double d = -n.dot(t);
  cv::Mat img(cam.height(), cam.width(), CV_8UC3);
  const double sq = kBoard.square_m;
  for (int v = 0; v < cam.height(); ++v) {
    for (int u = 0; u < cam.width(); ++u) {
      double white = 0.0, las = 0.0;
      int hits = 0;
      for (int sy = -1; sy <= 1; ++sy) {
        for (int sx = -1; sx <= 1; ++sx) {
          const Eigen::Vector3d r = ray_at(cam, u + sx / 3.0, v + sy / 3.0);
          const double s = -d / n.dot(r);
          const Eigen::Vector3d X = s * r;
          const Eigen::Vector3d b = R.transpose() * (X - t);  // board frame
          // Squares: corner (i, j) at (i sq, j sq); the printed squares span -1..cols in x.
          const double bx = b.x() / sq + 1.0, by = b.y() / sq + 1.0;
          if (bx < -2 || by < -2 || bx > kBoard.cols + 3 || by > kBoard.rows + 3) {
            continue;  // off the board: dark background
          }
          ++hits;
          const bool in_squares = bx >= 0 && by >= 0 && bx < kBoard.cols + 1 && by < kBoard.rows + 1;
          const bool black = in_squares && ((static_cast<int>(std::floor(bx)) + static_cast<int>(std::floor(by))) % 2 == 0);
          white += black ? 0.1 : 0.85;
          if (laser != nullptr) {
            const double dist = laser->signed_distance(X);
            las += std::exp(-dist * dist / (2 * 0.001 * 0.001)) * (black ? 0.4 : 1.0);
          }
        }
      }
      const double base = 20.0 + 200.0 * white / 9.0;
      const double l = 150.0 * las / 9.0;
      img.at<cv::Vec3b>(v, u) = cv::Vec3b(cv::saturate_cast<std::uint8_t>(base * 0.9 + noise(rng)),
        cv::saturate_cast<std::uint8_t>(base + l + noise(rng)),
        cv::saturate_cast<std::uint8_t>(base * 0.95 + noise(rng)));
      (void)hits;
    }
  }
  return img;
}

struct Pose
{
  Eigen::Matrix3d R;
  Eigen::Vector3d t;
};

std::vector<Pose> poses()
{
  std::vector<Pose> out;
  const double ang[][3] = {{0.0, 0.0, 0.0}, {0.35, 0.0, 0.05}, {-0.3, 0.1, 0.0}, {0.0, 0.4, -0.05},
    {0.1, -0.35, 0.1}, {0.25, 0.25, 0.0}, {-0.25, -0.2, -0.1}, {0.0, 0.0, 0.3}};
  for (const auto & a : ang) {
    Pose p;
    p.R = (Eigen::AngleAxisd(a[0], Eigen::Vector3d::UnitX()) * Eigen::AngleAxisd(a[1], Eigen::Vector3d::UnitY()) *
      Eigen::AngleAxisd(a[2], Eigen::Vector3d::UnitZ())).toRotationMatrix();
    // Board centre on the optical axis ~0.75 m away.
    const Eigen::Vector3d centre_b(3.5 * kBoard.square_m, 2.5 * kBoard.square_m, 0.0);
    p.t = Eigen::Vector3d(0.0, 0.0, 0.75) - p.R * centre_b;
    out.push_back(p);
  }
  return out;
}

}  // namespace

TEST(Calibration, BoardSpecParsing)
{
  const BoardSpec b = BoardSpec::parse("8x6", 0.04);
  EXPECT_EQ(b.cols, 8);
  EXPECT_EQ(b.rows, 6);
  EXPECT_EQ(b.object_points().size(), 48u);
  EXPECT_FLOAT_EQ(b.object_points()[9].x, 0.04f);
  EXPECT_FLOAT_EQ(b.object_points()[9].y, 0.04f);
  EXPECT_THROW(BoardSpec::parse("8by6", 0.04), std::invalid_argument);
  EXPECT_THROW(BoardSpec::parse("8x", 0.04), std::invalid_argument);
  EXPECT_THROW(BoardSpec::parse("8x6", 0.0), std::invalid_argument);
}

TEST(Calibration, PlaneFitIsRobustToOutliers)
{
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> uni(-0.2, 0.2);
  std::normal_distribution<double> noise(0.0, 0.0003);
  const Eigen::Vector3d n = Eigen::Vector3d(0.3, -0.2, 0.93).normalized();
  const double d = 0.8;
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < 2000; ++i) {
    Eigen::Vector3d p(uni(rng), uni(rng), 0.0);
    p.z() = (-d - n.x() * p.x() - n.y() * p.y()) / n.z();
    pts.push_back(p + noise(rng) * n);
  }
  for (int i = 0; i < 100; ++i) {
    pts.push_back(pts[static_cast<size_t>(i)] + 0.02 * n);  // 5 % outliers 2 cm off
  }
  const PlaneFit fit = fit_plane(pts);
  EXPECT_GT(std::abs(fit.plane.normal.dot(n)), std::cos(0.05 * M_PI / 180.0));
  EXPECT_NEAR(fit.plane.d, d, 2e-4);
  EXPECT_NEAR(fit.rms_m, 0.0003, 0.00005);
  EXPECT_LE(fit.inliers, 2000u);
  EXPECT_GE(fit.inliers, 1950u);
  EXPECT_THROW(fit_plane({Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(), 2.0 * Eigen::Vector3d::UnitX()}),
    std::invalid_argument);
}

TEST(Calibration, SyntheticCameraAndLaserPlaneAreRecovered)
{
  const CameraInfo truth = true_camera();
  const CameraModel cam(truth);
  // Laser plane at an angle, crossing the boards (like a line laser 0.25 m right of the camera).
  Plane laser;
  laser.normal = Eigen::Vector3d(0.95, 0.05, 0.3).normalized();
  laser.d = -laser.normal.dot(Eigen::Vector3d(0.02, 0.0, 0.75));
  const fs::path dir = fs::path(MANTIS_TEST_BINARY_DIR) / "synthetic_boards";
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::vector<std::string> plain, lasered;
  int k = 0;
  for (const Pose & p : poses()) {
    const std::string a = (dir / ("board" + std::to_string(k) + ".png")).string();
    const std::string b = (dir / ("laser" + std::to_string(k) + ".png")).string();
    cv::imwrite(a, render_board(cam, p.R, p.t, nullptr, static_cast<std::uint32_t>(k)));
    cv::imwrite(b, render_board(cam, p.R, p.t, &laser, static_cast<std::uint32_t>(100 + k)));
    plain.push_back(a);
    lasered.push_back(b);
    ++k;
  }
  const CameraCalibrationResult cr = calibrate_camera(plain, kBoard);
  ASSERT_EQ(cr.used_images.size(), plain.size());
  EXPECT_NEAR(cr.info.fx(), truth.fx(), 0.005 * truth.fx());
  EXPECT_NEAR(cr.info.fy(), truth.fy(), 0.005 * truth.fy());
  EXPECT_NEAR(cr.info.cx(), truth.cx(), 3.0);
  EXPECT_NEAR(cr.info.cy(), truth.cy(), 3.0);
  EXPECT_LT(cr.rms_px, 0.2);
  // The laser plane, with the calibrated camera.
  const CameraModel calibrated(cr.info);
  const LaserCalibrationResult lr = calibrate_laser_plane(calibrated, lasered, kBoard);
  EXPECT_GT(lr.fit.inliers, 1000u);
  const Plane got = lr.fit.plane.normalised();
  const Plane want = laser.normalised();
  EXPECT_GT(got.normal.dot(want.normal), std::cos(0.3 * M_PI / 180.0));
  EXPECT_NEAR(got.d, want.d, 0.002);
  EXPECT_LT(lr.fit.rms_m, 0.0006);
  EXPECT_THROW(calibrate_camera({(dir / "missing.png").string()}, kBoard), std::invalid_argument);
}

// With a laser-off frame of the same pose, the corners come from it and the stripe is extracted
// against it: the points lie on the true laser plane as with the top-hat.
TEST(Calibration, LaserPointsWithALaserOffFrameLieOnTheLaserPlane)
{
  const CameraModel cam(true_camera());
  Plane laser;
  laser.normal = Eigen::Vector3d(0.95, 0.05, 0.3).normalized();
  laser.d = -laser.normal.dot(Eigen::Vector3d(0.02, 0.0, 0.75));
  const Pose p = poses()[1];
  const cv::Mat off = render_board(cam, p.R, p.t, nullptr, 7);
  const cv::Mat on = render_board(cam, p.R, p.t, &laser, 107);
  const LaserCalibrationOptions lo;
  for (const bool with_off : {false, true}) {
    const LaserImagePoints pts = laser_points_from_image(cam, on, kBoard, lo, 11, with_off ? off : cv::Mat());
    ASSERT_TRUE(pts.board_found);
    ASSERT_GT(pts.points_camera.size(), 150u) << "laser-off frame " << with_off;
    double ss = 0.0;
    for (const Eigen::Vector3d & x : pts.points_camera) {
      const double e = laser.normalised().normal.dot(x) + laser.normalised().d;
      ss += e * e;
    }
    EXPECT_LT(std::sqrt(ss / static_cast<double>(pts.points_camera.size())), 0.0006) << "laser-off frame " << with_off;
  }
  EXPECT_THROW(laser_points_from_image(cam, on, kBoard, lo, 11, cv::Mat(10, 10, CV_8UC3)), std::invalid_argument);
}

TEST(Calibration, StageAxisFittedThroughPlanesAtSeveralAngles)
{
  StageModel truth;
  truth.axis_point = Eigen::Vector3d(0.25, -0.05, 0.02);
  truth.axis_direction = Eigen::Vector3d(0.02, 1.0, -0.03).normalized();
  truth.base_plane.normal = truth.axis_direction.cross(Eigen::Vector3d::UnitZ()).normalized();
  truth.base_plane.d = -truth.base_plane.normal.dot(truth.axis_point);
  truth.angle_offset_rad = 0.05;
  truth.encoder_scale_rad_per_tick = 1e-4;
  truth.rotating = true;
  std::mt19937 rng(5);
  std::normal_distribution<double> tilt(0.0, 1e-4);
  std::vector<PlaneAtAngle> planes;
  for (double ticks : {-2000.0, -800.0, 300.0, 1500.0, 2600.0}) {
    Plane p = truth.plane_at_ticks(ticks);
    p.normal = (p.normal + Eigen::Vector3d(tilt(rng), tilt(rng), tilt(rng))).normalized();
    planes.push_back({p, ticks});
  }
  double axis_rms = 0.0;
  const StageModel m = fit_stage_model(planes, &axis_rms);
  EXPECT_GT(std::abs(m.axis_direction.dot(truth.axis_direction)), std::cos(0.1 * M_PI / 180.0));
  // Distance of the fitted axis point from the true axis line.
  const Eigen::Vector3d q = m.axis_point - truth.axis_point;
  EXPECT_LT((q - q.dot(truth.axis_direction) * truth.axis_direction).norm(), 0.001);
  EXPECT_NEAR(m.encoder_scale_rad_per_tick, truth.encoder_scale_rad_per_tick, 0.005e-4);
  EXPECT_LT(axis_rms, 0.001);
  // The model reproduces the planes at new encoder positions.
  for (double ticks : {-1500.0, 0.0, 2000.0}) {
    const Plane a = m.plane_at_ticks(ticks).normalised(), b = truth.plane_at_ticks(ticks).normalised();
    EXPECT_GT(std::abs(a.normal.dot(b.normal)), std::cos(0.1 * M_PI / 180.0)) << ticks;
    EXPECT_NEAR(std::abs(a.d), std::abs(b.d), 0.001) << ticks;
  }
  EXPECT_THROW(fit_stage_model({planes[0]}), std::invalid_argument);
  EXPECT_THROW(fit_stage_model({planes[0], planes[0]}), std::invalid_argument);
  // The encoder's resolution given as known: the scale is taken as is, and a model from two
  // readings reproduces the planes far outside them.
  const std::vector<PlaneAtAngle> narrow(planes.begin() + 1, planes.begin() + 3);
  const StageModel k = fit_stage_model(narrow, nullptr, truth.encoder_scale_rad_per_tick);
  EXPECT_DOUBLE_EQ(k.encoder_scale_rad_per_tick, truth.encoder_scale_rad_per_tick);
  for (double ticks : {-3000.0, 4000.0}) {
    const Plane a = k.plane_at_ticks(ticks).normalised(), b = truth.plane_at_ticks(ticks).normalised();
    EXPECT_GT(std::abs(a.normal.dot(b.normal)), std::cos(0.1 * M_PI / 180.0)) << ticks;
    EXPECT_NEAR(std::abs(a.d), std::abs(b.d), 0.001) << ticks;
  }
  EXPECT_THROW(fit_stage_model(planes, nullptr, -1e-4), std::invalid_argument);
}
