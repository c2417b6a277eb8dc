#include "mantis_detection/features3d.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <opencv2/imgproc.hpp>
#include <yaml-cpp/yaml.h>

namespace mantis::detection
{

const std::array<const char *, kNumFeatures3d> & feature3d_names()
{
  static const std::array<const char *, kNumFeatures3d> names = {
    "height_mean", "height_std", "height_min", "height_max", "distance_mean", "distance_std",
    "surface_variation", "surface_orientation", "support_distance", "support_orientation",
    "metric_width", "metric_height", "valid_fraction"};
  return names;
}

Eigen::VectorXd compute_features3d(const cv::Mat & depth, const Box & box,
  const CameraIntrinsics & k, const std::optional<Plane> & floor, const std::optional<Plane> & support)
{
  if (depth.type() != CV_32FC1) {
    throw std::invalid_argument("compute_features3d: depth must be CV_32FC1");
  }
  if (!(k.fx > 0.0) || !(k.fy > 0.0)) {
    throw std::invalid_argument("compute_features3d: intrinsics need fx > 0 and fy > 0");
  }
  Eigen::VectorXd f = Eigen::VectorXd::Zero(kNumFeatures3d);
  const cv::Rect r = cv::Rect(static_cast<int>(std::floor(box.x)), static_cast<int>(std::floor(box.y)),
      static_cast<int>(std::lround(box.w)), static_cast<int>(std::lround(box.h))) &
    cv::Rect(0, 0, depth.cols, depth.rows);
  if (r.area() <= 0) {
    return f;
  }
  std::vector<Eigen::Vector3d> pts;
  std::vector<double> depths;
  for (int y = r.y; y < r.y + r.height; ++y) {
    const float * row = depth.ptr<float>(y);
    for (int x = r.x; x < r.x + r.width; ++x) {
      const double z = row[x];
      if (std::isfinite(z) && z > 0.0) {
        pts.emplace_back((x - k.cx) * z / k.fx, (y - k.cy) * z / k.fy, z);
        depths.push_back(z);
      }
    }
  }
  f[12] = static_cast<double>(pts.size()) / r.area();
  if (pts.size() < 3) {
    return f;
  }
  const Plane ground = floor.value_or(Plane{});
  const Eigen::Vector3d up = ground.normal.normalized();
  const double n = static_cast<double>(pts.size());
  double hs = 0.0, hs2 = 0.0, hmin = 1e300, hmax = -1e300, ds = 0.0, ds2 = 0.0;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto & p : pts) {
    const double h = ground.distance(p);
    hs += h;
    hs2 += h * h;
    hmin = std::min(hmin, h);
    hmax = std::max(hmax, h);
    const double d = p.norm();
    ds += d;
    ds2 += d * d;
    mean += p;
  }
  mean /= n;
  f[0] = hs / n;
  f[1] = std::sqrt(std::max(0.0, hs2 / n - f[0] * f[0]));
  f[2] = hmin;
  f[3] = hmax;
  f[4] = ds / n;
  f[5] = std::sqrt(std::max(0.0, ds2 / n - f[4] * f[4]));
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto & p : pts) {
    const Eigen::Vector3d q = p - mean;
    cov += q * q.transpose();
  }
  cov /= n;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  // Smallest eigenvalue = mean squared residual of the least-squares plane.
  f[6] = std::sqrt(std::max(0.0, es.eigenvalues()[0]));
  f[7] = std::abs(es.eigenvectors().col(0).dot(up));
  if (support) {
    double lowest = 1e300;
    for (const auto & p : pts) {
      lowest = std::min(lowest, support->distance(p));
    }
    f[8] = lowest;
    f[9] = std::abs(support->normal.normalized().dot(up));
  }
  std::nth_element(depths.begin(), depths.begin() + static_cast<std::ptrdiff_t>(depths.size() / 2), depths.end());
  const double med = depths[depths.size() / 2];
  f[10] = box.w * med / k.fx;
  f[11] = box.h * med / k.fy;
  return f;
}

namespace
{

/// The pixels of (x, y, w, h): from floor(x) to round(x + w) (exclusive), the same in y.
cv::Rect pixel_rect(double x, double y, double w, double h)
{
  const int x0 = static_cast<int>(std::floor(x));
  const int y0 = static_cast<int>(std::floor(y));
  return cv::Rect(x0, y0, static_cast<int>(std::lround(x + w)) - x0, static_cast<int>(std::lround(y + h)) - y0);
}

}  // namespace

const std::array<const char *, kNumReturnFeatures> & return_feature_names()
{
  static const std::array<const char *, kNumReturnFeatures> names = {
    "no_return_window", "no_return_centre", "no_return_left", "no_return_right", "no_return_above",
    "no_return_below"};
  return names;
}

Eigen::VectorXd compute_return_features(const cv::Mat & scanner_depth, const Box & box)
{
  if (scanner_depth.type() != CV_32FC1) {
    throw std::invalid_argument("compute_return_features: scanner depth must be CV_32FC1");
  }
  const cv::Rect image(0, 0, scanner_depth.cols, scanner_depth.rows);
  // Fraction without a return in the part of (x, y, w, h) inside the image; -1 when none is.
  const auto missing = [&](double x, double y, double w, double h) {
      const cv::Rect r = pixel_rect(x, y, w, h) & image;
      if (r.area() <= 0) {
        return -1.0;
      }
      int none = 0;
      for (int v = r.y; v < r.y + r.height; ++v) {
        const float * row = scanner_depth.ptr<float>(v);
        for (int u = r.x; u < r.x + r.width; ++u) {
          none += !(row[u] > 0.0f);  // NaN compares false
        }
      }
      return static_cast<double>(none) / r.area();
    };
  Eigen::VectorXd f = Eigen::VectorXd::Zero(kNumReturnFeatures);
  const double inside = missing(box.x, box.y, box.w, box.h);
  if (inside < 0.0) {
    return f;
  }
  const double side = box.w / 2.0;
  const double band = box.h / 2.0;
  const double around[] = {
    missing(box.x + box.w / 4.0, box.y + box.h / 4.0, box.w / 2.0, box.h / 2.0),
    missing(box.x - side, box.y, side, box.h), missing(box.x + box.w, box.y, side, box.h),
    missing(box.x, box.y - band, box.w, band), missing(box.x, box.y + box.h, box.w, band)};
  f[0] = inside;
  for (int i = 0; i < kNumReturnFeatures - 1; ++i) {
    f[i + 1] = around[i] < 0.0 ? inside : around[i];
  }
  return f;
}

Box refine_box_from_returns(const cv::Mat & scanner_depth, const Box & box)
{
  if (scanner_depth.type() != CV_32FC1) {
    throw std::invalid_argument("refine_box_from_returns: scanner depth must be CV_32FC1");
  }
  constexpr double kGrow = 0.35;
  constexpr double kMinArea = 0.2;
  constexpr double kMinIou = 0.3;
  const cv::Rect image(0, 0, scanner_depth.cols, scanner_depth.rows);
  const cv::Rect around = pixel_rect(box.x - kGrow * box.w, box.y - kGrow * box.h, (1 + 2 * kGrow) * box.w,
      (1 + 2 * kGrow) * box.h) & image;
  const cv::Rect inside = pixel_rect(box.x, box.y, box.w, box.h) & around;
  if (inside.area() <= 0) {
    return box;
  }
  cv::Mat none(around.size(), CV_8UC1);
  for (int v = 0; v < around.height; ++v) {
    const float * row = scanner_depth.ptr<float>(around.y + v) + around.x;
    auto * o = none.ptr<std::uint8_t>(v);
    for (int u = 0; u < around.width; ++u) {
      o[u] = row[u] > 0.0f ? 0 : 1;  // NaN compares false
    }
  }
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(none, labels, stats, centroids, 4, CV_32S);
  // The region with the most pixels inside the box.
  std::vector<int> count(static_cast<std::size_t>(n), 0);
  const cv::Rect local = inside - around.tl();
  for (int v = local.y; v < local.y + local.height; ++v) {
    const int * row = labels.ptr<int>(v);
    for (int u = local.x; u < local.x + local.width; ++u) {
      ++count[static_cast<std::size_t>(row[u])];
    }
  }
  int best = -1;  // label 0: the pixels with a return
  for (int k = 1; k < n; ++k) {
    const int c = count[static_cast<std::size_t>(k)];
    if (c > 0 && (best < 0 || c > count[static_cast<std::size_t>(best)])) {
      best = k;
    }
  }
  if (best < 0 || stats.at<int>(best, cv::CC_STAT_AREA) <= kMinArea * box.w * box.h) {
    return box;
  }
  const Box region{static_cast<double>(around.x + stats.at<int>(best, cv::CC_STAT_LEFT)),
    static_cast<double>(around.y + stats.at<int>(best, cv::CC_STAT_TOP)),
    static_cast<double>(stats.at<int>(best, cv::CC_STAT_WIDTH)),
    static_cast<double>(stats.at<int>(best, cv::CC_STAT_HEIGHT))};
  if (!(iou(region, box) > kMinIou)) {
    return box;
  }
  return Box{(box.x + region.x) / 2.0, (box.y + region.y) / 2.0, (box.w + region.w) / 2.0, (box.h + region.h) / 2.0};
}

namespace
{

/// Weights of a logistic model on `inputs` inputs: one per input, one per squared input.
Eigen::Index weight_count(Eigen::Index inputs, int squared_from)
{
  return inputs + (squared_from >= 0 ? inputs - squared_from : 0);
}

}  // namespace

void validate(const LogisticParams & params)
{
  if (!(params.l2 >= 0.0) || params.max_iterations < 1 || !(params.tolerance > 0.0) || params.squared_from < -1) {
    throw std::invalid_argument("LogisticParams: need l2 >= 0, max_iterations >= 1, tolerance > 0, "
      "squared_from >= -1");
  }
}

void LogisticRegression::fit(const Eigen::MatrixXd & x, const std::vector<int> & labels,
  const LogisticParams & params)
{
  validate(params);
  const Eigen::Index n = x.rows();
  const Eigen::Index d = x.cols();
  if (n < 2 || d < 1 || labels.size() != static_cast<std::size_t>(n)) {
    throw std::invalid_argument("LogisticRegression::fit: need >= 2 samples and one label per row");
  }
  if (params.squared_from >= d) {
    throw std::invalid_argument("LogisticRegression::fit: squared_from " + std::to_string(params.squared_from) +
      " is not below the number of inputs (" + std::to_string(d) + ")");
  }
  Eigen::VectorXd y(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const int l = labels[static_cast<std::size_t>(i)];
    if (l != 0 && l != 1) {
      throw std::invalid_argument("LogisticRegression::fit: labels must be 0 or 1");
    }
    y[i] = l;
  }
  mean_ = x.colwise().mean().transpose();
  scale_.resize(d);
  for (Eigen::Index j = 0; j < d; ++j) {
    const double sd = std::sqrt((x.col(j).array() - mean_[j]).square().mean());
    scale_[j] = sd > 1e-12 ? sd : 1.0;
  }
  // Design matrix [z, z_s^2, 1]. (Every input is checked by now: a throw above leaves the model
  // as it was.)
  squared_from_ = params.squared_from;
  const Eigen::Index m = weight_count(d, squared_from_);
  Eigen::MatrixXd a(n, m + 1);
  for (Eigen::Index j = 0; j < d; ++j) {
    a.col(j) = (x.col(j).array() - mean_[j]) / scale_[j];
  }
  for (Eigen::Index j = d; j < m; ++j) {
    a.col(j) = a.col(j - d + squared_from_).array().square();
  }
  a.col(m).setOnes();
  Eigen::VectorXd beta = Eigen::VectorXd::Zero(m + 1);
  Eigen::MatrixXd reg = Eigen::MatrixXd::Identity(m + 1, m + 1) * params.l2;
  reg(m, m) = 0.0;
  iterations_ = 0;
  for (int it = 0; it < params.max_iterations; ++it) {
    const Eigen::VectorXd eta = a * beta;
    const Eigen::VectorXd p = (1.0 / (1.0 + (-eta.array()).exp())).matrix();
    const Eigen::VectorXd wts = (p.array() * (1.0 - p.array())).max(1e-10).matrix();
    const Eigen::VectorXd grad = a.transpose() * (y - p) - reg * beta;
    const Eigen::MatrixXd hess = a.transpose() * wts.asDiagonal() * a + reg;
    const Eigen::VectorXd step = hess.ldlt().solve(grad);
    beta += step;
    iterations_ = it + 1;
    if (step.cwiseAbs().maxCoeff() < params.tolerance) {
      break;
    }
  }
  w_ = beta.head(m);
  b_ = beta[m];
}

double LogisticRegression::decision(const Eigen::VectorXd & x) const
{
  const Eigen::Index d = mean_.size();
  if (x.size() != d) {
    throw std::invalid_argument("LogisticRegression: expected " + std::to_string(d) +
      " features, got " + std::to_string(x.size()));
  }
  const Eigen::VectorXd z = ((x - mean_).array() / scale_.array()).matrix();
  double v = z.dot(w_.head(d)) + b_;
  if (squared_from_ >= 0) {
    const Eigen::Index k = d - squared_from_;
    v += z.tail(k).array().square().matrix().dot(w_.tail(k));
  }
  return v;
}

double LogisticRegression::probability(const Eigen::VectorXd & x) const
{
  return 1.0 / (1.0 + std::exp(-decision(x)));
}

std::string LogisticRegression::to_yaml() const
{
  YAML::Emitter o;
  o.SetDoublePrecision(17);
  auto seq = [&o](const Eigen::VectorXd & v) {
      o << YAML::Flow << YAML::BeginSeq;
      for (Eigen::Index i = 0; i < v.size(); ++i) {
        o << v[i];
      }
      o << YAML::EndSeq;
    };
  o << YAML::BeginMap;
  o << YAML::Key << "format" << YAML::Value << "mantis_logistic/1";
  o << YAML::Key << "mean" << YAML::Value;
  seq(mean_);
  o << YAML::Key << "scale" << YAML::Value;
  seq(scale_);
  o << YAML::Key << "weights" << YAML::Value;
  seq(w_);
  o << YAML::Key << "bias" << YAML::Value << b_;
  if (squared_from_ >= 0) {
    o << YAML::Key << "squared_from" << YAML::Value << squared_from_;
  }
  o << YAML::EndMap;
  return std::string(o.c_str()) + "\n";
}

LogisticRegression LogisticRegression::from_yaml(const std::string & text)
{
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception & e) {
    throw std::invalid_argument(std::string("logistic model: not valid YAML: ") + e.what());
  }
  if (!root["format"] || root["format"].as<std::string>() != "mantis_logistic/1") {
    throw std::invalid_argument("logistic model: 'format' must be mantis_logistic/1");
  }
  auto vec = [&root](const char * key) {
      if (!root[key] || !root[key].IsSequence()) {
        throw std::invalid_argument(std::string("logistic model: missing list '") + key + "'");
      }
      Eigen::VectorXd v(static_cast<Eigen::Index>(root[key].size()));
      try {
        for (std::size_t i = 0; i < root[key].size(); ++i) {
          v[static_cast<Eigen::Index>(i)] = root[key][i].as<double>();
        }
      } catch (const YAML::Exception &) {
        throw std::invalid_argument(std::string("logistic model: '") + key + "' must hold numbers");
      }
      return v;
    };
  LogisticRegression m;
  m.mean_ = vec("mean");
  m.scale_ = vec("scale");
  m.w_ = vec("weights");
  if (root["squared_from"]) {
    try {
      m.squared_from_ = root["squared_from"].as<int>();
    } catch (const YAML::Exception &) {
      throw std::invalid_argument("logistic model: 'squared_from' must be an integer");
    }
    if (m.squared_from_ < 0 || m.squared_from_ >= m.mean_.size()) {
      throw std::invalid_argument("logistic model: 'squared_from' must index one of the " +
        std::to_string(m.mean_.size()) + " inputs");
    }
  }
  const Eigen::Index want = weight_count(m.mean_.size(), m.squared_from_);
  if (m.scale_.size() != m.mean_.size() || m.w_.size() != want || m.mean_.size() == 0) {
    throw std::invalid_argument("logistic model: 'mean' and 'scale' must have the same non-zero length, and "
      "'weights' one per input plus one per squared input (" + std::to_string(want) + ")");
  }
  if ((m.scale_.array() <= 0.0).any()) {
    throw std::invalid_argument("logistic model: 'scale' entries must be > 0");
  }
  if (!root["bias"]) {
    throw std::invalid_argument("logistic model: missing field 'bias'");
  }
  try {
    m.b_ = root["bias"].as<double>();
  } catch (const YAML::Exception &) {
    throw std::invalid_argument("logistic model: 'bias' must be a number");
  }
  return m;
}

Eigen::VectorXd combine_features(double score_2d, const Eigen::VectorXd & features_3d)
{
  Eigen::VectorXd v(features_3d.size() + 1);
  v[0] = score_2d;
  v.tail(features_3d.size()) = features_3d;
  return v;
}

}  // namespace mantis::detection
