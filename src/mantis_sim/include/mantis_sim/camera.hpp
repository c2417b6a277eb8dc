// Pinhole camera with plumb_bob (OpenCV / ROS camera_info) distortion and the
// camera mount on the robot. Camera frame: REP-103 optical (z forward, x right,
// y down). Pixel coordinates follow OpenCV: the centre of pixel (u, v) is at
// integer (u, v).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>

namespace mantis_sim
{

struct CameraIntrinsics
{
  int width = 640;
  int height = 480;
  double fx = 525.0;
  double fy = 525.0;
  double cx = 319.5;
  double cy = 239.5;
  /// plumb_bob: k1, k2, p1, p2, k3 (as in sensor_msgs/CameraInfo D).
  std::array<double, 5> distortion{-0.04, 0.02, 0.0, 0.0, 0.0};

  /// Throws std::invalid_argument naming the bad field.
  void validate() const;
  /// Distorted pixel of a camera-frame point (z > 0 required; returns NaN otherwise).
  Eigen::Vector2d project(const Eigen::Vector3d& p_camera) const;
  /// Ray direction (x, y, 1) through distorted pixel (u, v); a point at depth z along
  /// optical z is z * ray(u, v). Undistortion is iterative (converges to < 1e-9 px
  /// for the mild distortions used here).
  Eigen::Vector3d ray(double u, double v) const;
  /// 3x3 camera matrix K.
  Eigen::Matrix3d K() const;
};

/// Image formation effects. All random parts are seeded: the same seed gives the same bytes.
struct CameraEffects
{
  double exposure = 1.0;     ///< linear gain before tone mapping
  double noise_sigma = 1.5;  ///< Gaussian sensor noise, 8-bit units (0 = none)
  double vignetting = 0.2;   ///< relative darkening at the image corner (0 = none)
  bool shadows = true;       ///< cast shadow rays towards lights
  int light_samples = 1;     ///< shadow rays per light and pixel: 1 = towards the light centre (hard
                             ///< shadows), more = stratified over the area / sphere (soft shadows)
  uint32_t seed = 0;
  void validate() const;
};

/// Where the camera sits on the robot: T_base_camera maps camera optical frame
/// points into base_link (x forward, y left, z up).
struct CameraMount
{
  double x = 0.12;           ///< forward of the base centre [m]
  double y = 0.0;
  double z = 1.3;            ///< height above the floor [m]
  double tilt = 0.55;        ///< downward pitch of the optical axis [rad]
  double pan = 0.0;          ///< yaw of the optical axis relative to base x [rad]
  Eigen::Isometry3d T_base_camera() const;
};

/// Base pose on the floor (x, y, yaw) as an isometry base_link -> map.
Eigen::Isometry3d base_pose_to_isometry(double x, double y, double yaw);

}  // namespace mantis_sim
