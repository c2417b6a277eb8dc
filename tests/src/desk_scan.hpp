// Copyright 2026 Mantis developers. Apache-2.0.
#ifndef DESK_SCAN_HPP_
#define DESK_SCAN_HPP_

// One desk scan: the simulated line-laser sweep (mantis_sim) processed frame by frame by
// the scanner library (mantis_scanner), compared with the renderer's ground-truth depth.

#include <opencv2/core.hpp>

#include <string>

#include "mantis_sim/world.hpp"

namespace mantis_system_tests
{

enum class PlaneSource { kTrue, kNominal };

struct DeskScanOptions
{
  int frames = 600;
  PlaneSource planes = PlaneSource::kTrue;   ///< kNominal: uncalibrated stage geometry
  int threads = 2;
  uint64_t seed = 0;
};

struct DeskScanReport
{
  std::string desk;
  mantis_sim::Pose2D pose;
  double coverage = 0;           ///< valid scan pixels / pixels with a ground-truth surface
  double median_abs_error_mm = 0;
  double p90_abs_error_mm = 0;
  double outlier_fraction = 0;   ///< valid pixels more than 2 cm off the ground truth
  int mug_points = 0;            ///< valid pixels on mugs
  int mugs_in_view = 0;
  double simulate_s = 0;         ///< rendering the sweep's frames
  double process_s = 0;          ///< scanner processing of all frames
  double last_frame_ms = 0;      ///< processing of the final frame (result ready after it)
  cv::Mat rgb, depth, gt_depth;
};

/// Scans desk `desk_index`'s first scan pose of `world`.
DeskScanReport scan_desk(const mantis_sim::World & world, std::size_t desk_index,
  const DeskScanOptions & options);

}  // namespace mantis_system_tests

#endif  // DESK_SCAN_HPP_
