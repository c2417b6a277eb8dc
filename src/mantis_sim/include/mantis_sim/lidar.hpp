// 2-D scanning LIDAR like a SICK LMS-200: a horizontal fan of beams (180 deg,
// 0.5 deg steps by default) at a fixed height on the base, with Gaussian range
// noise and no return from very dark or mirror-like surfaces. The scan follows
// sensor_msgs/LaserScan: angles counter-clockwise from the sensor's x axis
// (base forward), ranges in metres, +inf where there is no return.
#pragma once

#include <cstdint>
#include <vector>

#include "mantis_sim/renderer.hpp"
#include "mantis_sim/world.hpp"

namespace mantis_sim
{

struct LidarParams
{
  double angle_min = -M_PI / 2;
  double angle_max = M_PI / 2;
  double angle_increment = M_PI / 360.0;  ///< 0.5 deg
  double range_min = 0.05;
  double range_max = 8.0;       ///< LMS-200 "8 m" mode
  double range_sigma = 0.01;    ///< [m]
  double min_reflectance = 0.02;///< returns below this (reflectance * (1 - specular)) are lost
  double x = 0.2;               ///< mount position on the base [m]
  double y = 0.0;
  double z = 0.3;               ///< scan plane height [m]
  uint32_t seed = 0;
  void validate() const;        ///< throws std::invalid_argument naming the field
  int beam_count() const;
};

struct LaserScan2D
{
  double angle_min = 0;
  double angle_max = 0;
  double angle_increment = 0;
  double range_min = 0;
  double range_max = 0;
  std::vector<float> ranges;
  std::vector<float> intensities;  ///< diffuse reflectance of the surface hit (0 when none)
};

/// Simulate one scan from base pose `base` (map frame). `scan_index` selects the
/// noise draw so consecutive scans differ while staying reproducible.
LaserScan2D simulate_lidar(const Renderer& renderer, const Pose2D& base, const LidarParams& params,
                           uint64_t scan_index = 0);

}  // namespace mantis_sim
