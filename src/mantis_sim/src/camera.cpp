#include "mantis_sim/camera.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace mantis_sim
{

void CameraIntrinsics::validate() const
{
  auto bad = [](const std::string& field, const std::string& what) {
    throw std::invalid_argument("CameraIntrinsics." + field + ": " + what);
  };
  if (width < 8 || width > 16384) {
    bad("width", "expected 8..16384, got " + std::to_string(width));
  }
  if (height < 8 || height > 16384) {
    bad("height", "expected 8..16384, got " + std::to_string(height));
  }
  if (!(fx > 0 && std::isfinite(fx))) {
    bad("fx", "expected > 0");
  }
  if (!(fy > 0 && std::isfinite(fy))) {
    bad("fy", "expected > 0");
  }
  if (!std::isfinite(cx) || !std::isfinite(cy)) {
    bad("cx/cy", "expected finite numbers");
  }
  for (size_t i = 0; i < distortion.size(); ++i) {
    if (!(std::abs(distortion[i]) < 1.0)) {
      bad("distortion[" + std::to_string(i) + "]", "expected |value| < 1 (mild plumb_bob distortion)");
    }
  }
}

Eigen::Vector2d CameraIntrinsics::project(const Eigen::Vector3d& p) const
{
  if (!(p.z() > 0)) {
    return Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
  }
  const double x = p.x() / p.z();
  const double y = p.y() / p.z();
  const double k1 = distortion[0], k2 = distortion[1], p1 = distortion[2], p2 = distortion[3], k3 = distortion[4];
  const double r2 = x * x + y * y;
  const double radial = 1 + k1 * r2 + k2 * r2 * r2 + k3 * r2 * r2 * r2;
  const double xd = x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x);
  const double yd = y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y;
  return {fx * xd + cx, fy * yd + cy};
}

Eigen::Vector3d CameraIntrinsics::ray(double u, double v) const
{
  const double xd = (u - cx) / fx;
  const double yd = (v - cy) / fy;
  const double k1 = distortion[0], k2 = distortion[1], p1 = distortion[2], p2 = distortion[3], k3 = distortion[4];
  double x = xd;
  double y = yd;
  for (int i = 0; i < 50; ++i) {
    const double r2 = x * x + y * y;
    const double radial = 1 + k1 * r2 + k2 * r2 * r2 + k3 * r2 * r2 * r2;
    const double dx = 2 * p1 * x * y + p2 * (r2 + 2 * x * x);
    const double dy = p1 * (r2 + 2 * y * y) + 2 * p2 * x * y;
    const double nx = (xd - dx) / radial;
    const double ny = (yd - dy) / radial;
    const bool done = std::abs(nx - x) < 1e-14 && std::abs(ny - y) < 1e-14;
    x = nx;
    y = ny;
    if (done) {
      break;
    }
  }
  return {x, y, 1.0};
}

Eigen::Matrix3d CameraIntrinsics::K() const
{
  Eigen::Matrix3d k;
  k << fx, 0, cx, 0, fy, cy, 0, 0, 1;
  return k;
}

void CameraEffects::validate() const
{
  if (!(exposure > 0 && exposure < 1000)) {
    throw std::invalid_argument("CameraEffects.exposure: expected (0, 1000)");
  }
  if (!(noise_sigma >= 0 && noise_sigma < 100)) {
    throw std::invalid_argument("CameraEffects.noise_sigma: expected [0, 100) (8-bit units)");
  }
  if (!(vignetting >= 0 && vignetting <= 1)) {
    throw std::invalid_argument("CameraEffects.vignetting: expected [0, 1]");
  }
  if (light_samples < 1 || light_samples > 64) {
    throw std::invalid_argument("CameraEffects.light_samples: expected 1..64");
  }
}

Eigen::Isometry3d CameraMount::T_base_camera() const
{
  Eigen::Matrix3d R0;
  // Columns: optical x (right) = -y_base, optical y (down) = -z_base, optical z (forward) = +x_base.
  R0 << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(pan, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
                            Eigen::AngleAxisd(tilt, Eigen::Vector3d::UnitY()).toRotationMatrix() * R0;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  T.translation() = Eigen::Vector3d(x, y, z);
  return T;
}

Eigen::Isometry3d base_pose_to_isometry(double x, double y, double yaw)
{
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(x, y, 0.0);
  return T;
}

}  // namespace mantis_sim
