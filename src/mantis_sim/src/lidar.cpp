#include "mantis_sim/lidar.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "parallel.hpp"

namespace mantis_sim
{

void LidarParams::validate() const
{
  auto bad = [](const std::string& f, const std::string& what) {
    throw std::invalid_argument("LidarParams." + f + ": " + what);
  };
  if (!(angle_max > angle_min) || angle_max - angle_min > 2 * M_PI + 1e-9) {
    bad("angle_max", "expected angle_min < angle_max <= angle_min + 2 pi");
  }
  if (!(angle_increment > 1e-4 && angle_increment < 1.0)) {
    bad("angle_increment", "expected (1e-4, 1) rad");
  }
  if (!(range_min >= 0 && range_max > range_min && range_max < 1000)) {
    bad("range_max", "expected 0 <= range_min < range_max < 1000 m");
  }
  if (!(range_sigma >= 0 && range_sigma < 1)) {
    bad("range_sigma", "expected [0, 1) m");
  }
  if (!(z > 0 && z < 5)) {
    bad("z", "expected (0, 5) m");
  }
}

int LidarParams::beam_count() const
{
  return static_cast<int>(std::floor((angle_max - angle_min) / angle_increment + 1e-9)) + 1;
}

LaserScan2D simulate_lidar(const Renderer& renderer, const Pose2D& base, const LidarParams& p, uint64_t scan_index)
{
  p.validate();
  LaserScan2D s;
  s.angle_min = p.angle_min;
  s.angle_increment = p.angle_increment;
  const int n = p.beam_count();
  s.angle_max = p.angle_min + (n - 1) * p.angle_increment;
  s.range_min = p.range_min;
  s.range_max = p.range_max;
  s.ranges.assign(n, std::numeric_limits<float>::infinity());
  s.intensities.assign(n, 0.0f);
  const double c = std::cos(base.yaw);
  const double sn = std::sin(base.yaw);
  const Eigen::Vector3d origin(base.x + c * p.x - sn * p.y, base.y + sn * p.x + c * p.y, p.z);
  const uint64_t seed = detail::hash64(p.seed * 0x2545F4914F6CDD1Dull + scan_index);
  for (int i = 0; i < n; ++i) {
    const double a = base.yaw + p.angle_min + i * p.angle_increment;
    const SurfaceHit h = renderer.cast_ray(origin, {std::cos(a), std::sin(a), 0.0}, p.range_min, p.range_max);
    if (!h.hit) {
      continue;
    }
    const double refl = h.material.laser_reflectance * (1.0 - h.material.specular);
    if (refl < p.min_reflectance) {
      continue;
    }
    const double r = h.distance + p.range_sigma * detail::hash_gauss(detail::hash64(seed + static_cast<uint64_t>(i)));
    if (r < p.range_min || r > p.range_max) {
      continue;
    }
    s.ranges[i] = static_cast<float>(r);
    s.intensities[i] = static_cast<float>(refl);
  }
  return s;
}

}  // namespace mantis_sim
