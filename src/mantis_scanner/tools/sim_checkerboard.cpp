// Copyright 2026 Mantis developers. Apache-2.0.
#include "sim_checkerboard.hpp"

#include <Eigen/Geometry>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <random>
#include <stdexcept>
#include <vector>

#include "mantis_sim/camera.hpp"
#include "mantis_sim/laser_scanner.hpp"
#include "mantis_sim/objects.hpp"
#include "mantis_sim/renderer.hpp"

namespace mantis_scanner::sim
{
namespace
{

/// Where the board sits, in the camera optical frame: centre at distance * (ox, oy, 1) and
/// tilted about the camera's x and y axes.
struct BoardPose
{
  double distance = 1.2;
  double ox = 0.0;
  double oy = 0.0;
  double tilt_x = 0.0;
  double tilt_y = 0.0;
};

const Eigen::Isometry3d & camera_in_world()
{
  static const Eigen::Isometry3d T = mantis_sim::base_pose_to_isometry(0.0, 0.0, 0.0) *
    mantis_sim::CameraMount{}.T_base_camera();
  return T;
}

/// A world holding only one board (and lights): the renderer sees nothing else.
mantis_sim::World board_world(const BoardSpec & board, bool printed, double width_m,
  double height_m, const BoardPose & pose)
{
  mantis_sim::World w;
  w.name = "checkerboard_calibration";
  w.ambient.intensity = 0.35;
  mantis_sim::Light light;
  light.id = "lamp";
  light.kind = "point";
  light.position = camera_in_world().translation() + Eigen::Vector3d(0.0, 0.2, 0.4);
  light.intensity = 1.2;
  w.lights.push_back(light);

  mantis_sim::SceneObject o;
  o.id = "board";
  o.object_class = "checkerboard";
  double height = height_m;
  if (printed) {
    o.params = {{"cols", board.cols}, {"rows", board.rows}, {"square", board.square_m},
      {"margin", 1.0}, {"pattern", 1.0}};
    height = (board.rows + 3) * board.square_m;
  } else {
    o.params = {{"pattern", 0.0}, {"width", width_m}, {"height", height_m}};
  }
  // Board axes in the camera frame: front (+x of the object) towards the camera, up (+z of the
  // object) along the camera's -y, both tilted.
  const Eigen::Matrix3d tilt = (Eigen::AngleAxisd(pose.tilt_x, Eigen::Vector3d::UnitX()) *
    Eigen::AngleAxisd(pose.tilt_y, Eigen::Vector3d::UnitY())).toRotationMatrix();
  Eigen::Matrix3d R_co;
  R_co.col(0) = tilt * Eigen::Vector3d(0, 0, -1);
  R_co.col(2) = tilt * Eigen::Vector3d(0, -1, 0);
  R_co.col(1) = R_co.col(2).cross(R_co.col(0));
  const Eigen::Matrix3d R = camera_in_world().linear() * R_co;
  const Eigen::Vector3d centre = camera_in_world() *
    Eigen::Vector3d(pose.distance * pose.ox, pose.distance * pose.oy, pose.distance);
  o.pose.position = centre - 0.5 * height * R.col(2);
  o.pose.yaw = std::atan2(R(1, 0), R(0, 0));
  o.pose.pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  o.pose.roll = std::atan2(R(2, 1), R(2, 2));
  w.objects.push_back(o);
  return w;
}

mantis_sim::LaserScannerParams sweep_params(int frames, std::uint64_t seed)
{
  mantis_sim::LaserScannerParams lp;
  lp.frames = frames;
  lp.seed = seed;
  lp.threads = 2;
  return lp;
}

cv::Mat to_bgr(const cv::Mat & rgb)
{
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  return bgr;
}

}  // namespace

CheckerboardCalibration calibrate_from_checkerboards(const CheckerboardCalibrationOptions & o)
{
  o.board.validate();
  if (o.work_dir.empty()) {throw std::invalid_argument("work_dir: a folder for the board images is required");}
  if (o.camera_views < 4 || o.laser_poses == 1 || o.laser_poses < 0 || o.frames < 10 || o.every < 1 ||
    o.supersample < 1 || o.supersample > 8)
  {
    throw std::invalid_argument("camera_views >= 4, laser_poses 0 (camera only) or >= 2, "
            "frames >= 10, every >= 1 and supersample 1..8 are required");
  }
  std::filesystem::create_directories(o.work_dir);
  const auto say = [&](const std::string & m) {if (o.progress) {o.progress(m);}};
  std::mt19937_64 rng(o.seed);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  const mantis_sim::CameraIntrinsics K;   // the camera that renders; never read as a result
  // The same camera at supersample x the resolution: pixel u of K covers the fine pixels
  // n*u .. n*u + n-1, whose centres average to n*u + (n-1)/2.
  mantis_sim::CameraIntrinsics K_fine = K;
  const int n_ss = o.supersample;
  K_fine.width = K.width * n_ss;
  K_fine.height = K.height * n_ss;
  K_fine.fx = K.fx * n_ss;
  K_fine.fy = K.fy * n_ss;
  K_fine.cx = K.cx * n_ss + 0.5 * (n_ss - 1);
  K_fine.cy = K.cy * n_ss + 0.5 * (n_ss - 1);
  mantis_sim::RenderOptions ro;
  ro.boxes = false;
  // Per-pixel sensor noise as at 1x: the mean of n*n fine pixels has 1/n of their noise.
  ro.effects.noise_sigma *= n_ss;

  // 1. Intrinsics: boards on a 3 x 3 grid of image positions at 0.9-1.2 m, each view tilted by
  // ~34 degrees up, down, left or right in turn (the other axis within +-14 degrees), so that
  // every part of the image sees boards tilted both ways. Purely random poses (tilts uniform in
  // +-34 degrees, positions to the image edges) left a third of the boards partly outside the
  // image and doubled the spread of fx (0.8 px instead of 0.33 px at 0.1 px corner noise).
  CheckerboardCalibration out;
  std::vector<std::string> files;
  for (int i = 0; i < (o.camera ? 0 : o.camera_views); ++i) {
    BoardPose p;
    const int cell = i % 9;
    const int turn = (i / 9 + i) % 4;
    p.distance = 1.05 + 0.15 * U(rng);
    p.ox = 0.2 * (cell % 3 - 1) + 0.04 * U(rng);
    p.oy = 0.15 * (cell / 3 - 1) + 0.04 * U(rng);
    const double a = 0.6;
    p.tilt_x = turn == 0 ? a : (turn == 1 ? -a : 0.25 * U(rng));
    p.tilt_y = turn == 2 ? a : (turn == 3 ? -a : 0.25 * U(rng));
    const mantis_sim::World w = board_world(o.board, true, 0, 0, p);
    const mantis_sim::Renderer renderer(w, 2);
    ro.effects.seed = static_cast<std::uint32_t>(o.seed * 1000 + static_cast<std::uint64_t>(i));
    const mantis_sim::RenderResult r = renderer.render(K_fine, camera_in_world(), ro);
    cv::Mat rgb = r.rgb;
    if (n_ss > 1) {
      cv::resize(r.rgb, rgb, cv::Size(K.width, K.height), 0.0, 0.0, cv::INTER_AREA);  // block means
    }
    const std::string f = (std::filesystem::path(o.work_dir) /
      ("camera_" + std::to_string(100 + i).substr(1) + ".png")).string();
    cv::imwrite(f, to_bgr(rgb));
    files.push_back(f);
  }
  if (o.camera) {
    out.camera = *o.camera;
  } else {
    say("rendered " + std::to_string(files.size()) + " board images for the intrinsics");
    CameraCalibrationOptions co;
    co.subpix_window = 3;   // squares are 20-40 px here: a small window stays inside one square
    co.zero_tangent_dist = o.zero_tangent_dist;
    const CameraCalibrationResult cam = calibrate_camera(files, o.board, co);
    out.camera = cam.info;
    out.camera.camera_name = "mantis_sim_camera";
    out.camera_rms_px = cam.rms_px;
    out.camera_images_used = static_cast<int>(cam.used_images.size());
    say("camera: fx " + std::to_string(cam.info.fx()) + ", fy " + std::to_string(cam.info.fy()) +
      ", RMS " + std::to_string(cam.rms_px) + " px from " + std::to_string(out.camera_images_used) +
      " images");
  }

  // 2. Laser stage: sweeps over boards near the middle of the image at several depths and tilts;
  // the stripe points of every board at one encoder reading lie on that reading's laser plane.
  if (o.laser_poses == 0) {return out;}
  const CameraModel camera(out.camera);
  const double tick_rad = 2.0 * M_PI / mantis_sim::LaserScannerParams{}.encoder_ticks;
  LaserCalibrationOptions lo;
  std::map<long, std::vector<Eigen::Vector3d>> by_ticks;
  std::map<long, int> boards_at;
  for (int k = 0; k < o.laser_poses; ++k) {
    BoardPose p;
    // Three positions across the image (so planes cover the sweep), each at several depths
    // (so every encoder reading sees the stripe on two or more boards).
    const int depths = (o.laser_poses + 2) / 3;
    p.distance = 0.9 + 0.6 * (k / 3) / std::max(1, depths - 1);
    p.ox = 0.25 * (k % 3 - 1) + 0.03 * U(rng);
    p.oy = 0.05 * U(rng);
    p.tilt_x = 0.35 * U(rng);
    p.tilt_y = 0.35 * U(rng);
    const mantis_sim::World w = board_world(o.board, true, 0, 0, p);
    const mantis_sim::Renderer renderer(w, 2);
    const mantis_sim::LaserSweep sweep(renderer, K, camera_in_world(),
      sweep_params(o.frames, o.seed * 100 + static_cast<std::uint64_t>(k)));
    int used = 0;
    const cv::Mat laser_off = o.laser_off_frames ? to_bgr(sweep.ambient_image()) : cv::Mat();
    for (int i = 0; i < sweep.frame_count(); i += o.every) {
      const mantis_sim::LaserFrame f = sweep.frame(i);
      const LaserImagePoints pts = laser_points_from_image(camera, to_bgr(f.image), o.board, lo, 5,
        laser_off);
      if (pts.points_camera.size() < static_cast<size_t>(lo.min_points_per_image)) {continue;}
      const long ticks = std::lround(f.encoder_angle / tick_rad);
      auto & bucket = by_ticks[ticks];
      bucket.insert(bucket.end(), pts.points_camera.begin(), pts.points_camera.end());
      ++boards_at[ticks];
      ++used;
    }
    say("laser board " + std::to_string(k + 1) + "/" + std::to_string(o.laser_poses) + " at " +
      std::to_string(p.distance) + " m: stripe on the board in " + std::to_string(used) + " frames");
  }
  std::vector<PlaneAtAngle> planes;
  double rms_sum = 0.0;
  for (const auto & [ticks, pts] : by_ticks) {
    if (boards_at[ticks] < 2) {continue;}   // one board gives a line, not a plane
    const PlaneFit fit = fit_plane(pts);
    PlaneAtAngle pa;
    pa.plane = fit.plane.normalised();
    pa.ticks = static_cast<double>(ticks);
    planes.push_back(pa);
    rms_sum += fit.rms_m;
    out.points += static_cast<long>(fit.inliers);
  }
  if (planes.size() < 3) {
    throw std::runtime_error("only " + std::to_string(planes.size()) + " encoder readings saw the "
            "stripe on two or more boards; use more laser poses or frames");
  }
  out.stage = fit_stage_model(planes, &out.axis_rms_mm, o.known_encoder_scale ? tick_rad : 0.0);
  out.axis_rms_mm *= 1e3;
  out.planes = static_cast<int>(planes.size());
  out.plane_rms_mm = rms_sum / static_cast<double>(planes.size()) * 1e3;
  say("stage: " + std::to_string(out.planes) + " planes, mean plane RMS " +
    std::to_string(out.plane_rms_mm) + " mm, axis RMS " + std::to_string(out.axis_rms_mm) + " mm");
  return out;
}

FlatBoardCheck check_flat_board(const CameraInfo & info, const StageModel & stage,
  double distance_m, int frames, std::uint64_t seed)
{
  BoardPose p;
  p.distance = distance_m;
  const mantis_sim::World w = board_world(BoardSpec{2, 2, 0.1}, false, 0.8, 0.6, p);
  const mantis_sim::Renderer renderer(w, 2);
  const mantis_sim::CameraIntrinsics K;
  const mantis_sim::LaserSweep sweep(renderer, K, camera_in_world(), sweep_params(frames, seed));
  const CameraModel camera(info);
  SweepParams sp;
  sp.threads = 2;
  sp.keep_samples = false;
  SweepProcessor processor(camera, sp);
  processor.extractor().set_ambient(sweep.ambient_image());
  processor.start_sweep();
  const double tick_rad = 2.0 * M_PI / mantis_sim::LaserScannerParams{}.encoder_ticks;
  const bool by_ticks = stage.rotating && stage.encoder_scale_rad_per_tick != 0.0;
  sweep.for_each([&](const mantis_sim::LaserFrame & f) {
      processor.add_frame(f.image, by_ticks ?
      stage.plane_at_ticks(std::round(f.encoder_angle / tick_rad)) :
      stage.plane_at_angle(f.encoder_angle));
    });
  const cv::Mat & depth = processor.result().depth;
  const mantis_sim::RenderResult & truth = sweep.ambient_render();

  // The board's pixels, shrunk to their central 60 % in both directions.
  cv::Mat board_mask = truth.class_mask == mantis_sim::kClassCheckerboard;
  const cv::Rect box = cv::boundingRect(board_mask);
  const cv::Rect centre(box.x + box.width / 5, box.y + box.height / 5, box.width * 3 / 5,
    box.height * 3 / 5);
  std::vector<Eigen::Vector3d> pts;
  std::vector<double> errors;
  for (int v = centre.y; v < centre.y + centre.height; ++v) {
    for (int u = centre.x; u < centre.x + centre.width; ++u) {
      const float z = depth.at<float>(v, u);
      const float t = truth.depth.at<float>(v, u);
      if (!std::isfinite(z) || !std::isfinite(t) || !board_mask.at<uint8_t>(v, u)) {continue;}
      pts.push_back(camera.ray(u, v) * static_cast<double>(z));
      errors.push_back(std::abs(static_cast<double>(z) - t));
    }
  }
  FlatBoardCheck out;
  out.points = static_cast<long>(pts.size());
  if (pts.size() < 3) {return out;}
  PlaneFitOptions plain;
  plain.robust_iterations = 0;
  out.plane_rms_mm = fit_plane(pts, plain).rms_m * 1e3;
  double sum = 0.0;
  for (double e : errors) {sum += e;}
  out.mean_abs_error_mm = sum / static_cast<double>(errors.size()) * 1e3;
  std::sort(errors.begin(), errors.end());
  out.p95_abs_error_mm = errors[errors.size() * 95 / 100] * 1e3;
  return out;
}

}  // namespace mantis_scanner::sim
