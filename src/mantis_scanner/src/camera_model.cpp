#include <mantis_scanner/camera_model.hpp>

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>

namespace mantis_scanner
{

CalibrationFileError::CalibrationFileError(
  const std::string & file, const std::string & field, const std::string & problem)
: std::runtime_error("calibration file '" + file + "', field '" + field + "': " + problem),
  file_(file), field_(field)
{
}

void CameraInfo::validate() const
{
  if (width <= 0 || height <= 0) {
    throw std::invalid_argument("CameraInfo: image_width/image_height must be positive");
  }
  if (!(fx() > 0.0) || !(fy() > 0.0)) {
    throw std::invalid_argument("CameraInfo: camera_matrix fx and fy must be positive");
  }
  if (distortion_model != "plumb_bob" && !distortion.empty()) {
    throw std::invalid_argument(
            "CameraInfo: distortion_model '" + distortion_model + "' is not supported (plumb_bob)");
  }
  if (!distortion.empty() && distortion.size() != 5 && distortion.size() != 4 &&
    distortion.size() != 8)
  {
    throw std::invalid_argument("CameraInfo: distortion_coefficients must have 4, 5 or 8 values");
  }
}

CameraInfo CameraInfo::pinhole(int w, int h, double fx, double fy, double cx, double cy)
{
  CameraInfo info;
  info.width = w;
  info.height = h;
  info.camera_matrix << fx, 0, cx, 0, fy, cy, 0, 0, 1;
  info.distortion = {0, 0, 0, 0, 0};
  info.projection.leftCols<3>() = info.camera_matrix;
  return info;
}

namespace
{

YAML::Node require(const YAML::Node & parent, const std::string & key, const std::string & file,
  const std::string & path)
{
  const YAML::Node n = parent[key];
  if (!n) {
    throw CalibrationFileError(file, path, "missing");
  }
  return n;
}

template<typename T>
T scalar(const YAML::Node & n, const std::string & file, const std::string & field,
  const char * expected)
{
  try {
    return n.as<T>();
  } catch (const YAML::Exception & e) {
    throw CalibrationFileError(file, field, std::string("expected ") + expected + " (" + e.what() + ")");
  }
}

std::vector<double> matrix_data(const YAML::Node & root, const std::string & key, int rows, int cols,
  const std::string & file, bool allow_any_cols = false)
{
  const YAML::Node m = require(root, key, file, key);
  const int r = scalar<int>(require(m, "rows", file, key + ".rows"), file, key + ".rows", "an integer");
  const int c = scalar<int>(require(m, "cols", file, key + ".cols"), file, key + ".cols", "an integer");
  if (r != rows || (!allow_any_cols && c != cols)) {
    throw CalibrationFileError(file, key, "expected a " + std::to_string(rows) + "x" +
            (allow_any_cols ? std::string("N") : std::to_string(cols)) + " matrix, got " +
            std::to_string(r) + "x" + std::to_string(c));
  }
  const YAML::Node data = require(m, "data", file, key + ".data");
  if (!data.IsSequence() || static_cast<int>(data.size()) != r * c) {
    throw CalibrationFileError(file, key + ".data", "expected a list of " + std::to_string(r * c) +
            " numbers");
  }
  std::vector<double> v;
  for (size_t i = 0; i < data.size(); ++i) {
    v.push_back(scalar<double>(data[i], file, key + ".data[" + std::to_string(i) + "]", "a number"));
  }
  return v;
}

}  // namespace

CameraInfo load_camera_info(const std::string & path)
{
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile &) {
    throw CalibrationFileError(path, "(file)", "cannot be opened");
  } catch (const YAML::Exception & e) {
    throw CalibrationFileError(path, "(file)", std::string("not valid YAML: ") + e.what());
  }
  if (!root.IsMap()) {
    throw CalibrationFileError(path, "(file)", "expected a YAML map (camera_info layout)");
  }
  CameraInfo info;
  info.width = scalar<int>(require(root, "image_width", path, "image_width"), path, "image_width", "an integer");
  info.height = scalar<int>(require(root, "image_height", path, "image_height"), path, "image_height",
      "an integer");
  if (root["camera_name"]) {
    info.camera_name = scalar<std::string>(root["camera_name"], path, "camera_name", "a string");
  }
  const auto k = matrix_data(root, "camera_matrix", 3, 3, path);
  for (int i = 0; i < 9; ++i) {
    info.camera_matrix(i / 3, i % 3) = k[static_cast<size_t>(i)];
  }
  info.distortion_model = scalar<std::string>(require(root, "distortion_model", path, "distortion_model"),
      path, "distortion_model", "a string");
  info.distortion = matrix_data(root, "distortion_coefficients", 1, 5, path, true);
  if (root["rectification_matrix"]) {
    const auto r = matrix_data(root, "rectification_matrix", 3, 3, path);
    for (int i = 0; i < 9; ++i) {
      info.rectification(i / 3, i % 3) = r[static_cast<size_t>(i)];
    }
  }
  if (root["projection_matrix"]) {
    const auto p = matrix_data(root, "projection_matrix", 3, 4, path);
    for (int i = 0; i < 12; ++i) {
      info.projection(i / 4, i % 4) = p[static_cast<size_t>(i)];
    }
  } else {
    info.projection.leftCols<3>() = info.camera_matrix;
  }
  try {
    info.validate();
  } catch (const std::invalid_argument & e) {
    throw CalibrationFileError(path, "camera_info", e.what());
  }
  return info;
}

namespace
{
void write_matrix(std::ostream & os, const char * key, int rows, int cols, const double * row_major)
{
  os << key << ":\n  rows: " << rows << "\n  cols: " << cols << "\n  data: [";
  for (int i = 0; i < rows * cols; ++i) {
    os << (i ? ", " : "") << row_major[i];
  }
  os << "]\n";
}
}  // namespace

void save_camera_info(const CameraInfo & info, const std::string & path)
{
  info.validate();
  std::ofstream os(path);
  if (!os) {
    throw std::runtime_error("cannot write camera_info file '" + path + "'");
  }
  os << std::setprecision(12);
  os << "image_width: " << info.width << "\nimage_height: " << info.height << "\n";
  os << "camera_name: " << info.camera_name << "\n";
  Eigen::Matrix<double, 3, 3, Eigen::RowMajor> k = info.camera_matrix;
  write_matrix(os, "camera_matrix", 3, 3, k.data());
  os << "distortion_model: " << info.distortion_model << "\n";
  write_matrix(os, "distortion_coefficients", 1, static_cast<int>(info.distortion.size()),
      info.distortion.data());
  Eigen::Matrix<double, 3, 3, Eigen::RowMajor> r = info.rectification;
  write_matrix(os, "rectification_matrix", 3, 3, r.data());
  Eigen::Matrix<double, 3, 4, Eigen::RowMajor> p = info.projection;
  if (info.projection.isZero()) {
    p.leftCols<3>() = info.camera_matrix;
  }
  write_matrix(os, "projection_matrix", 3, 4, p.data());
  if (!os) {
    throw std::runtime_error("error while writing camera_info file '" + path + "'");
  }
}

namespace
{
cv::Mat cv_k(const CameraInfo & info)
{
  cv::Mat k;
  cv::eigen2cv(info.camera_matrix, k);
  return k;
}
cv::Mat cv_d(const CameraInfo & info)
{
  return cv::Mat(info.distortion, true).reshape(1, 1);
}
}  // namespace

CameraModel::CameraModel(const CameraInfo & info)
: info_(info)
{
  info_.validate();
  const size_t n = static_cast<size_t>(info_.width) * static_cast<size_t>(info_.height);
  std::vector<cv::Point2f> px(n);
  for (int v = 0; v < info_.height; ++v) {
    for (int u = 0; u < info_.width; ++u) {
      px[static_cast<size_t>(v) * static_cast<size_t>(info_.width) + static_cast<size_t>(u)] =
        cv::Point2f(static_cast<float>(u), static_cast<float>(v));
    }
  }
  std::vector<cv::Point2f> und;
  if (info_.distortion.empty()) {
    und.resize(n);
    for (size_t i = 0; i < n; ++i) {
      und[i] = cv::Point2f(
        static_cast<float>((px[i].x - info_.cx()) / info_.fx()),
        static_cast<float>((px[i].y - info_.cy()) / info_.fy()));
    }
  } else {
    cv::undistortPoints(px, und, cv_k(info_), cv_d(info_), cv::noArray(), cv::noArray(),
      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 20, 1e-9));
  }
  rays_x_.resize(n);
  rays_y_.resize(n);
  for (size_t i = 0; i < n; ++i) {
    rays_x_[i] = und[i].x;
    rays_y_[i] = und[i].y;
  }
}

Eigen::Vector3d CameraModel::ray(double u, double v) const
{
  if (info_.distortion.empty()) {
    return {(u - info_.cx()) / info_.fx(), (v - info_.cy()) / info_.fy(), 1.0};
  }
  std::vector<cv::Point2d> px{cv::Point2d(u, v)}, und;
  cv::undistortPoints(px, und, cv_k(info_), cv_d(info_), cv::noArray(), cv::noArray(),
    cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 20, 1e-12));
  return {und[0].x, und[0].y, 1.0};
}

Eigen::Vector3f CameraModel::ray_fast(float u, int v) const
{
  const int w = info_.width;
  float uc = std::min(std::max(u, 0.0f), static_cast<float>(w - 1));
  int u0 = static_cast<int>(uc);
  if (u0 >= w - 1) {
    u0 = w - 2;
  }
  const float a = uc - static_cast<float>(u0);
  const size_t i = static_cast<size_t>(v) * static_cast<size_t>(w) + static_cast<size_t>(u0);
  return {rays_x_[i] + a * (rays_x_[i + 1] - rays_x_[i]), rays_y_[i] + a * (rays_y_[i + 1] - rays_y_[i]),
    1.0f};
}

Eigen::Vector2d CameraModel::project(const Eigen::Vector3d & p) const
{
  std::vector<cv::Point3d> obj{cv::Point3d(p.x(), p.y(), p.z())};
  std::vector<cv::Point2d> img;
  cv::projectPoints(obj, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), cv_k(info_),
    info_.distortion.empty() ? cv::Mat() : cv_d(info_), img);
  return {img[0].x, img[0].y};
}

}  // namespace mantis_scanner
