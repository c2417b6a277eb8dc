// Copyright 2026 Mantis developers. Apache-2.0.
#include "desk_scan.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "mantis_scanner/camera_model.hpp"
#include "mantis_scanner/triangulation.hpp"
#include "mantis_sim/camera.hpp"
#include "mantis_sim/laser_scanner.hpp"
#include "mantis_sim/objects.hpp"
#include "mantis_sim/renderer.hpp"

namespace mantis_system_tests
{
namespace
{

double seconds_since(std::chrono::steady_clock::time_point t0)
{
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

mantis_scanner::Plane to_scanner_plane(const mantis_sim::LaserPlane & p)
{
  mantis_scanner::Plane out;   // sim: n.p = offset; scanner: n.x + d = 0
  out.normal = p.normal;
  out.d = -p.offset;
  return out;
}

}  // namespace

DeskScanReport scan_desk(const mantis_sim::World & world, std::size_t desk_index,
  const DeskScanOptions & options)
{
  const auto & desks = world.annotations.desks;
  if (desk_index >= desks.size() || desks[desk_index].scan_poses.empty()) {
    throw std::invalid_argument("desk index " + std::to_string(desk_index) +
            " has no scan pose (the world annotates " + std::to_string(desks.size()) + " desks)");
  }
  DeskScanReport report;
  report.desk = desks[desk_index].desk;
  report.pose = desks[desk_index].scan_poses.front();

  const mantis_sim::Renderer renderer(world, options.threads);
  const mantis_sim::CameraIntrinsics K;
  const Eigen::Isometry3d T_world_camera =
    mantis_sim::base_pose_to_isometry(report.pose.x, report.pose.y, report.pose.yaw) *
    mantis_sim::CameraMount{}.T_base_camera();
  mantis_sim::LaserScannerParams lp;
  lp.frames = options.frames;
  lp.threads = options.threads;
  lp.seed = options.seed;

  auto t0 = std::chrono::steady_clock::now();
  const mantis_sim::LaserSweep sweep(renderer, K, T_world_camera, lp);

  mantis_scanner::CameraInfo info = mantis_scanner::CameraInfo::pinhole(K.width, K.height, K.fx,
      K.fy, K.cx, K.cy);
  info.distortion.assign(K.distortion.begin(), K.distortion.end());
  const mantis_scanner::CameraModel camera(info);
  mantis_scanner::SweepParams sp;
  sp.threads = options.threads;
  sp.roi_half_width_px = 24;
  sp.keep_samples = false;
  mantis_scanner::SweepProcessor processor(camera, sp);
  processor.extractor().set_ambient(sweep.ambient_image());
  processor.start_sweep();

  double process_s = 0;
  double last_ms = 0;
  sweep.for_each([&](const mantis_sim::LaserFrame & f) {
      const auto plane = options.planes == PlaneSource::kTrue ? f.true_plane : f.nominal_plane;
      const auto t = std::chrono::steady_clock::now();
      processor.add_frame(f.image, to_scanner_plane(plane));
      const double dt = seconds_since(t);
      process_s += dt;
      last_ms = dt * 1e3;
    });
  report.simulate_s = seconds_since(t0) - process_s;
  report.process_s = process_s;
  report.last_frame_ms = last_ms;

  const mantis_sim::RenderResult & gt = sweep.ambient_render();
  const mantis_scanner::ScanResult & scan = processor.result();
  report.rgb = gt.rgb;
  report.depth = scan.depth;
  report.gt_depth = gt.depth;
  std::vector<double> errors;
  int gt_pixels = 0, outliers = 0;
  const uint8_t mug = mantis_sim::class_id("mug");
  for (int v = 0; v < gt.depth.rows; ++v) {
    for (int u = 0; u < gt.depth.cols; ++u) {
      const float g = gt.depth.at<float>(v, u);
      const float s = scan.depth.at<float>(v, u);
      if (!std::isfinite(g)) {continue;}
      ++gt_pixels;
      if (!std::isfinite(s)) {continue;}
      const double e = std::abs(static_cast<double>(s) - g);
      if (e > 0.02) {
        ++outliers;
      } else {
        errors.push_back(e);
      }
      if (gt.class_mask.at<uint8_t>(v, u) == mug) {++report.mug_points;}
    }
  }
  for (const auto & b : gt.boxes) {
    if (b.class_id == mug && b.visible_pixels > 0) {++report.mugs_in_view;}
  }
  const std::size_t valid = errors.size() + static_cast<std::size_t>(outliers);
  report.coverage = gt_pixels > 0 ? static_cast<double>(valid) / gt_pixels : 0.0;
  report.outlier_fraction = valid > 0 ? static_cast<double>(outliers) / valid : 0.0;
  if (!errors.empty()) {
    std::sort(errors.begin(), errors.end());
    report.median_abs_error_mm = errors[errors.size() / 2] * 1e3;
    report.p90_abs_error_mm = errors[errors.size() * 9 / 10] * 1e3;
  }
  return report;
}

}  // namespace mantis_system_tests
