// Copyright 2026 Mantis developers. Apache-2.0.
// mantis scan-demo: the interim main job. The robot's scanner sweeps desks of the simulated
// office; each sweep's stripe frames go frame by frame through the scanner library, and the
// resulting depth is compared with the simulator's ground truth.
#include <CLI/CLI.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <string>

#include "desk_scan.hpp"
#include "mantis_sim/world_yaml.hpp"

namespace
{

cv::Mat colour_depth(const cv::Mat & depth, double near, double far)
{
  cv::Mat scaled(depth.size(), CV_8UC1, cv::Scalar(0));
  for (int v = 0; v < depth.rows; ++v) {
    for (int u = 0; u < depth.cols; ++u) {
      const float d = depth.at<float>(v, u);
      if (std::isfinite(d)) {
        scaled.at<uint8_t>(v, u) = static_cast<uint8_t>(
          std::clamp(255.0 * (far - d) / (far - near), 1.0, 255.0));
      }
    }
  }
  cv::Mat out;
  cv::applyColorMap(scaled, out, cv::COLORMAP_TURBO);
  out.setTo(cv::Scalar(0, 0, 0), scaled == 0);
  return out;
}

}  // namespace

int main(int argc, char ** argv)
{
  CLI::App app{
    "Scan desks of the simulated office with the line-laser scanner and report the depth\n"
    "quality against the simulator's ground truth (the interim main job of run.sh)."};
  std::string world_path = "config/worlds/office4.yaml";
  std::string out_dir = "output/scan_demo";
  int desks = 2;
  bool nominal = false, json = false;
  mantis_system_tests::DeskScanOptions opts;
  app.add_option("--world", world_path, "world YAML")->default_val(world_path);
  app.add_option("--desks", desks, "number of desks to scan (from the first)")->default_val(2);
  app.add_option("--frames", opts.frames, "stripe frames per sweep")->default_val(600);
  app.add_flag("--nominal", nominal, "use the nominal (uncalibrated) laser geometry");
  app.add_option("--out", out_dir, "folder for the PNGs")->default_val(out_dir);
  app.add_flag("--json", json, "print one JSON object instead of the table");
  CLI11_PARSE(app, argc, argv);
  opts.planes = nominal ? mantis_system_tests::PlaneSource::kNominal :
    mantis_system_tests::PlaneSource::kTrue;

  mantis_sim::World world;
  try {
    world = mantis_sim::load_world(world_path);
  } catch (const std::exception & e) {
    std::cerr << "mantis scan-demo: " << e.what() << "\n";
    return 2;
  }
  std::filesystem::create_directories(out_dir);
  const int n = std::min<int>(desks, static_cast<int>(world.annotations.desks.size()));
  if (!json) {
    std::printf("%-14s %9s %10s %9s %8s %6s %9s %9s %9s\n", "desk", "coverage", "median_mm",
      "p90_mm", "outlier", "mugs", "mug_pts", "sim_s", "proc_ms");
  }
  std::string js = "{\"planes\":\"" + std::string(nominal ? "nominal" : "calibrated") +
    "\",\"desks\":[";
  for (int i = 0; i < n; ++i) {
    std::cerr << "[scan-demo] sweeping desk " << (i + 1) << "/" << n << " ("
              << opts.frames << " frames)...\n";
    const auto r = mantis_system_tests::scan_desk(world, static_cast<std::size_t>(i), opts);
    cv::Mat bgr;
    cv::cvtColor(r.rgb, bgr, cv::COLOR_RGB2BGR);
    const std::string base = out_dir + "/" + r.desk;
    cv::imwrite(base + "_camera.png", bgr);
    cv::imwrite(base + "_scan_depth.png", colour_depth(r.depth, 0.6, 2.5));
    cv::imwrite(base + "_true_depth.png", colour_depth(r.gt_depth, 0.6, 2.5));
    if (json) {
      char buf[512];
      std::snprintf(buf, sizeof(buf), "%s{\"desk\":\"%s\",\"coverage\":%.4f,\"median_abs_error_mm\":%.4f,"
        "\"p90_abs_error_mm\":%.4f,\"outlier_fraction\":%.4f,\"mugs_in_view\":%d,\"mug_points\":%d,"
        "\"simulate_s\":%.3f,\"process_ms\":%.1f,\"last_frame_ms\":%.3f}", i ? "," : "",
        r.desk.c_str(), r.coverage, r.median_abs_error_mm, r.p90_abs_error_mm, r.outlier_fraction,
        r.mugs_in_view, r.mug_points, r.simulate_s, r.process_s * 1e3, r.last_frame_ms);
      js += buf;
    } else {
      std::printf("%-14s %8.1f%% %10.3f %9.3f %7.2f%% %6d %9d %9.2f %9.1f\n", r.desk.c_str(),
        100 * r.coverage, r.median_abs_error_mm, r.p90_abs_error_mm, 100 * r.outlier_fraction,
        r.mugs_in_view, r.mug_points, r.simulate_s, r.process_s * 1e3);
    }
  }
  if (json) {
    std::cout << js << "]}\n";
  } else {
    std::cout << "PNGs (camera, scanned depth, true depth) in " << out_dir << "\n";
  }
  return 0;
}
