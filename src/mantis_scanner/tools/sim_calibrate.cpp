// Copyright 2026 Mantis developers. Apache-2.0.
//
// mantis-scanner-sim-calibrate: calibration files of the simulated scanner.
//
// --method checkerboard (default): as on the real scanner, from a printed checkerboard rendered
// at many poses (see sim_checkerboard.hpp): camera intrinsics from board images (or --camera
// FILE), the laser stage from sweeps over the board.
//
// --method depth: Camera: the simulator's default CameraIntrinsics (the simulated lens is known
// exactly). Laser stage: measured, not read from the simulator. Sweeps are rendered at desk scan poses of a
// world; in every `--every`-th frame the stripe is extracted (the scanner library's extractor,
// ambient subtracted) and each stripe pixel is lifted to 3-D with the renderer's ground-truth
// depth (a scene of known geometry, the role a calibration target plays on a real scanner). A
// plane is fitted to each frame's points (robust fit_plane) and paired with the frame's encoder
// ticks; fit_stage_model then gives the rotation axis, base plane and encoder scale. The true
// laser planes of the simulator are never used.
#include <CLI/CLI.hpp>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "mantis_scanner/calibration.hpp"
#include "mantis_scanner/camera_model.hpp"
#include "mantis_scanner/stripe.hpp"
#include "mantis_scanner/triangulation.hpp"
#include "mantis_sim/camera.hpp"
#include "mantis_sim/laser_scanner.hpp"
#include "mantis_sim/renderer.hpp"
#include "mantis_sim/world_yaml.hpp"
#include "sim_checkerboard.hpp"

int main(int argc, char ** argv)
{
  CLI::App app{"Calibrate the simulated laser-line scanner (camera_info + laser/stage YAML)"};
  std::string world_file;
  std::string camera_out = "sim_camera.yaml";
  std::string laser_out = "sim_laser.yaml";
  int desks = 3;
  int every = 10;
  double min_spread = 0.03;
  std::string method = "checkerboard";
  std::string camera_in;
  std::string work_dir = "sim_calibration_images";
  std::uint64_t seed = 1;
  int camera_views = mantis_scanner::sim::CheckerboardCalibrationOptions{}.camera_views;
  int supersample = mantis_scanner::sim::CheckerboardCalibrationOptions{}.supersample;
  bool tangential = false;
  bool no_laser_off = false;
  bool fit_encoder_scale = false;
  app.add_option("--method", method, "checkerboard: rendered calibration board (as on the real "
    "scanner); depth: desk sweeps with the renderer's depth as the target")
    ->check(CLI::IsMember({"checkerboard", "depth"}))->capture_default_str();
  app.add_option("--camera", camera_in, "checkerboard: use these intrinsics (camera_info YAML) "
    "instead of calibrating the camera")->check(CLI::ExistingFile);
  app.add_option("--work-dir", work_dir, "checkerboard: folder for the rendered board images")
    ->capture_default_str();
  app.add_option("--seed", seed, "checkerboard: board poses and sensor noise")->capture_default_str();
  app.add_option("--camera-views", camera_views, "checkerboard: board images for the intrinsics")
    ->check(CLI::Range(4, 200))->capture_default_str();
  app.add_option("--supersample", supersample, "checkerboard: render the intrinsics' board images "
    "at N x the resolution and average N x N blocks (pixel-area integration; 1 = one ray per pixel)")
    ->check(CLI::Range(1, 8))->capture_default_str();
  app.add_flag("--tangential", tangential, "checkerboard: also estimate tangential distortion "
    "(p1, p2; by default they are fixed at 0)");
  app.add_flag("--fit-encoder-scale", fit_encoder_scale, "checkerboard: fit the encoder scale "
    "(rad per count) instead of taking it from the encoder's counts per revolution");
  app.add_flag("--no-laser-off-frames", no_laser_off, "checkerboard: find the board corners in the "
    "laser frames and extract the stripe with a top-hat, without the laser-off frame of each pose");
  app.add_option("--world", world_file, "depth: world YAML")->check(CLI::ExistingFile);
  app.add_option("--camera-out", camera_out, "camera_info YAML to write");
  app.add_option("--laser-out", laser_out, "laser/stage YAML to write");
  app.add_option("--desks", desks, "desks whose first scan pose is used")->check(CLI::PositiveNumber);
  app.add_option("--every", every, "use every N-th frame of each sweep")->check(CLI::PositiveNumber);
  app.add_option("--min-spread", min_spread,
    "least rms distance of a frame's stripe points from their principal line, m")->check(CLI::PositiveNumber);
  CLI11_PARSE(app, argc, argv);
  try {
    if (method == "checkerboard") {
      mantis_scanner::sim::CheckerboardCalibrationOptions o;
      o.work_dir = work_dir;
      o.seed = seed;
      o.camera_views = camera_views;
      o.supersample = supersample;
      o.zero_tangent_dist = !tangential;
      o.laser_off_frames = !no_laser_off;
      o.known_encoder_scale = !fit_encoder_scale;
      if (!camera_in.empty()) {o.camera = mantis_scanner::load_camera_info(camera_in);}
      o.progress = [](const std::string & m) {std::fprintf(stderr, "%s\n", m.c_str());};
      const auto cal = mantis_scanner::sim::calibrate_from_checkerboards(o);
      mantis_scanner::save_camera_info(cal.camera, camera_out);
      mantis_scanner::save_laser_calibration(cal.stage, laser_out, cal.plane_rms_mm, cal.points);
      const auto check = mantis_scanner::sim::check_flat_board(cal.camera, cal.stage, 1.2);
      std::printf("camera fx %.3f fy %.3f cx %.3f cy %.3f (RMS %.3f px); laser %d planes, plane RMS "
        "%.3f mm, axis RMS %.3f mm\nflat board at 1.2 m: plane RMS %.3f mm, mean |error| %.3f mm\n"
        "wrote %s and %s\n", cal.camera.fx(), cal.camera.fy(), cal.camera.cx(), cal.camera.cy(),
        cal.camera_rms_px, cal.planes, cal.plane_rms_mm, cal.axis_rms_mm, check.plane_rms_mm,
        check.mean_abs_error_mm, camera_out.c_str(), laser_out.c_str());
      return 0;
    }
    if (world_file.empty()) {throw std::invalid_argument("--method depth needs --world");}
    const mantis_sim::World world = mantis_sim::load_world(world_file);
    const mantis_sim::Renderer renderer(world, 2);
    const mantis_sim::CameraIntrinsics K;
    mantis_scanner::CameraInfo info = mantis_scanner::CameraInfo::pinhole(K.width, K.height, K.fx, K.fy,
        K.cx, K.cy);
    info.camera_name = "mantis_sim_camera";
    info.distortion.assign(K.distortion.begin(), K.distortion.end());
    const mantis_scanner::CameraModel camera(info);
    const mantis_sim::LaserScannerParams lp;
    const double tick_rad = 2.0 * M_PI / lp.encoder_ticks;

    std::vector<mantis_scanner::PlaneAtAngle> planes;
    double plane_rms_sum = 0.0;
    long points_total = 0;
    int used = 0;
    for (const auto & desk : world.annotations.desks) {
      if (used >= desks) {break;}
      if (desk.scan_poses.empty()) {continue;}
      ++used;
      const auto & p = desk.scan_poses.front();
      const Eigen::Isometry3d T_world_camera = mantis_sim::base_pose_to_isometry(p.x, p.y, p.yaw) *
        mantis_sim::CameraMount{}.T_base_camera();
      const mantis_sim::LaserSweep sweep(renderer, K, T_world_camera, lp);
      mantis_scanner::StripeExtractor extractor;
      extractor.set_ambient(sweep.ambient_image());
      const cv::Mat & depth = sweep.ambient_render().depth;
      for (int i = 0; i < sweep.frame_count(); i += every) {
        const mantis_sim::LaserFrame f = sweep.frame(i);
        const mantis_scanner::StripeProfile prof = extractor.extract(f.image);
        std::vector<Eigen::Vector3d> pts;
        for (int v = 0; v < prof.rows(); ++v) {
          if (!prof.found(v)) {continue;}
          const double u = prof.column[static_cast<size_t>(v)];
          const int u0 = static_cast<int>(std::floor(u));
          if (u0 < 0 || u0 + 1 >= depth.cols) {continue;}
          const float d0 = depth.at<float>(v, u0);
          const float d1 = depth.at<float>(v, u0 + 1);
          if (!std::isfinite(d0) || !std::isfinite(d1) || std::abs(d0 - d1) > 0.01f) {continue;}
          const double z = d0 + (u - u0) * (d1 - d0);
          pts.push_back(camera.ray(u, v) * z);
        }
        if (pts.size() < 50) {continue;}
        // A stripe on one flat surface is a straight 3-D line and does not fix the laser plane:
        // keep frames whose points spread at least `min_spread` off their principal line.
        Eigen::Vector3d mean = Eigen::Vector3d::Zero();
        for (const auto & q : pts) {mean += q;}
        mean /= static_cast<double>(pts.size());
        Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
        for (const auto & q : pts) {C += (q - mean) * (q - mean).transpose();}
        C /= static_cast<double>(pts.size());
        const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(C);
        if (std::sqrt(std::max(0.0, eig.eigenvalues()(1))) < min_spread) {continue;}
        const mantis_scanner::PlaneFit fit = mantis_scanner::fit_plane(pts);
        mantis_scanner::PlaneAtAngle pa;
        pa.plane = fit.plane.normalised();
        pa.ticks = std::round(f.encoder_angle / tick_rad);
        planes.push_back(pa);
        plane_rms_sum += fit.rms_m;
        points_total += static_cast<long>(fit.inliers);
      }
      std::fprintf(stderr, "desk %s: %zu planes so far\n", desk.desk.c_str(), planes.size());
    }
    if (planes.size() < 3) {
      throw std::runtime_error("only " + std::to_string(planes.size()) + " frames gave a plane");
    }
    double axis_rms = 0.0;
    const mantis_scanner::StageModel model = mantis_scanner::fit_stage_model(planes, &axis_rms);
    const double plane_rms = plane_rms_sum / static_cast<double>(planes.size());
    mantis_scanner::save_camera_info(info, camera_out);
    mantis_scanner::save_laser_calibration(model, laser_out, plane_rms * 1e3, points_total);
    std::printf("planes %zu, mean plane-fit rms %.3f mm, axis rms %.3f mm, encoder scale %.9g rad/tick "
      "(nominal %.9g)\nwrote %s and %s\n", planes.size(), plane_rms * 1e3, axis_rms * 1e3,
      model.encoder_scale_rad_per_tick, tick_rad, camera_out.c_str(), laser_out.c_str());
  } catch (const std::exception & e) {
    std::cerr << "mantis-scanner-sim-calibrate: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
