// Pinhole camera with plumb_bob (OpenCV k1 k2 p1 p2 k3) distortion, loaded from and saved to
// ROS camera_info YAML, and the undistorted viewing ray of any (sub-)pixel.
//
// Pixel convention: OpenCV's — the centre of pixel (u, v) is at integer coordinates.
// Rays are in the camera optical frame (z forward, x right, y down) and normalised to z = 1.
#pragma once

#include <Eigen/Core>
#include <stdexcept>
#include <string>
#include <vector>

namespace mantis_scanner
{

/// Thrown when a calibration file is missing, unreadable or lacks / mistypes a field.
/// what() names the file and the field; file() and field() give them separately.
class CalibrationFileError : public std::runtime_error
{
public:
  CalibrationFileError(const std::string & file, const std::string & field, const std::string & problem);
  const std::string & file() const {return file_;}
  const std::string & field() const {return field_;}

private:
  std::string file_;
  std::string field_;
};

/// The content of a ROS sensor_msgs/CameraInfo YAML file (camera_calibration_parsers layout).
struct CameraInfo
{
  int width = 0;
  int height = 0;
  std::string camera_name = "camera";
  Eigen::Matrix3d camera_matrix = Eigen::Matrix3d::Identity();  ///< K
  std::string distortion_model = "plumb_bob";
  std::vector<double> distortion;  ///< k1 k2 p1 p2 k3 (plumb_bob); empty = none
  Eigen::Matrix3d rectification = Eigen::Matrix3d::Identity();  ///< R
  Eigen::Matrix<double, 3, 4> projection = Eigen::Matrix<double, 3, 4>::Zero();  ///< P

  double fx() const {return camera_matrix(0, 0);}
  double fy() const {return camera_matrix(1, 1);}
  double cx() const {return camera_matrix(0, 2);}
  double cy() const {return camera_matrix(1, 2);}

  /// Throws std::invalid_argument naming the bad member (size, focal length, model).
  void validate() const;
  /// An ideal pinhole camera (no distortion) with P = [K | 0].
  static CameraInfo pinhole(int width, int height, double fx, double fy, double cx, double cy);
};

/// Loads a camera_info YAML file; throws CalibrationFileError naming the file and field.
CameraInfo load_camera_info(const std::string & path);
/// Writes a camera_info YAML file (P = [K | 0] when projection is all zero).
void save_camera_info(const CameraInfo & info, const std::string & path);

/// Camera model with a per-pixel ray table, built once, for fast sub-pixel ray look-up.
class CameraModel
{
public:
  explicit CameraModel(const CameraInfo & info);

  const CameraInfo & info() const {return info_;}
  int width() const {return info_.width;}
  int height() const {return info_.height;}

  /// Exact undistorted ray (x, y, 1) through pixel (u, v) (iterative undistortion).
  Eigen::Vector3d ray(double u, double v) const;
  /// Ray through (u, v) with integer row v, linearly interpolated between the two table
  /// entries of the neighbouring columns (error far below 1e-3 px for real lenses).
  Eigen::Vector3f ray_fast(float u, int v) const;
  /// Ray of the pixel centre (u, v) from the table.
  Eigen::Vector3f pixel_ray(int u, int v) const
  {
    const size_t i = static_cast<size_t>(v) * static_cast<size_t>(info_.width) + static_cast<size_t>(u);
    return {rays_x_[i], rays_y_[i], 1.0f};
  }
  /// Projects a camera-frame point (z > 0) to distorted pixel coordinates.
  Eigen::Vector2d project(const Eigen::Vector3d & p_camera) const;

private:
  CameraInfo info_;
  std::vector<float> rays_x_;
  std::vector<float> rays_y_;
};

}  // namespace mantis_scanner
