#include "mantis_detection/sim_dataset.hpp"

#include <chrono>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <random>
#include <stdexcept>

#include <opencv2/imgproc.hpp>
#include <yaml-cpp/yaml.h>

#include "mantis_fusion/camera_model.hpp"
#include "mantis_fusion/mrf.hpp"
#include "mantis_fusion/normals.hpp"
#include "mantis_fusion/planes.hpp"
#include "mantis_scanner/camera_model.hpp"
#include "mantis_scanner/triangulation.hpp"
#include "mantis_sim/camera.hpp"
#include "mantis_sim/generator.hpp"
#include "mantis_sim/laser_scanner.hpp"
#include "mantis_sim/objects.hpp"
#include "mantis_sim/renderer.hpp"

namespace mantis::detection
{

void SimDatasetParams::validate() const
{
  auto fail = [](const std::string & what) {
    throw std::invalid_argument("SimDatasetParams." + what);
  };
  if (scenes < 1) {
    fail("scenes must be >= 1");
  }
  if (world_offices < 1 || world_offices > 32) {
    fail("world_offices must be in 1..32");
  }
  if (frames < 50) {
    fail("frames must be >= 50");
  }
  if (mugs_per_office < 0 || cups_per_office < 0 || staplers_per_office < 0 || distractors_per_desk < 0 ||
    distractors_per_desk > 12)
  {
    fail("object counts must be >= 0 (distractors_per_desk <= 12)");
  }
  if (!(pose_jitter_m >= 0.0) || !(yaw_jitter_rad >= 0.0)) {
    fail("pose_jitter_m / yaw_jitter_rad must be >= 0");
  }
  if (!(smoothness_weight > 0.0) || mrf_max_cg_iterations < 1 || min_plane_inliers < 10) {
    fail("smoothness_weight > 0, mrf_max_cg_iterations >= 1, min_plane_inliers >= 10 needed");
  }
  if (up_in_camera.size() != 3 || std::hypot(up_in_camera[0], up_in_camera[1], up_in_camera[2]) < 1e-6) {
    fail("up_in_camera must be a non-zero 3-vector");
  }
  if (min_box_side < 1 || !(difficult_occlusion >= 0.0 && difficult_occlusion <= 1.0)) {
    fail("min_box_side >= 1 and difficult_occlusion in [0, 1] needed");
  }
  if (threads < 1) {
    fail("threads must be >= 1");
  }
}

DatasetDefinition load_dataset_definition(const std::string & path)
{
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile &) {
    throw std::invalid_argument("cannot open dataset definition '" + path + "'");
  } catch (const YAML::Exception & e) {
    throw std::invalid_argument("dataset definition '" + path + "' is not valid YAML: " + e.what());
  }
  auto field = [&](const char * key) -> YAML::Node {
      if (!root[key]) {
        throw std::invalid_argument("dataset definition '" + path + "': missing field '" + key + "'");
      }
      return root[key];
    };
  DatasetDefinition d;
  auto & p = d.params;
  try {
    d.name = field("name").as<std::string>();
    d.generator = field("generator").as<std::string>();
    d.description = root["description"] ? root["description"].as<std::string>() : "";
    p.seed = field("seed").as<std::uint64_t>();
    p.scenes = field("scenes").as<int>();
    p.frames = field("frames").as<int>();
    p.world_offices = field("world_offices").as<int>();
    auto opt_int = [&](const char * key, int & v) {
        if (root[key]) {v = root[key].as<int>();}
      };
    auto opt_double = [&](const char * key, double & v) {
        if (root[key]) {v = root[key].as<double>();}
      };
    opt_int("mugs_per_office", p.mugs_per_office);
    opt_int("cups_per_office", p.cups_per_office);
    opt_int("staplers_per_office", p.staplers_per_office);
    opt_int("distractors_per_desk", p.distractors_per_desk);
    opt_double("pose_jitter_m", p.pose_jitter_m);
    opt_double("yaw_jitter_rad", p.yaw_jitter_rad);
    opt_int("min_box_side", p.min_box_side);
    opt_double("difficult_occlusion", p.difficult_occlusion);
  } catch (const YAML::Exception & e) {
    throw std::invalid_argument("dataset definition '" + path + "': bad value: " + e.what());
  }
  if (d.generator != kSimDeskGeneratorVersion) {
    throw std::invalid_argument("dataset definition '" + path + "': field 'generator' is '" + d.generator +
      "' but this build generates " + kSimDeskGeneratorVersion);
  }
  try {
    p.validate();
  } catch (const std::invalid_argument & e) {
    throw std::invalid_argument("dataset definition '" + path + "': " + e.what());
  }
  return d;
}

namespace
{

std::string label_class(std::uint8_t id)
{
  if (id == mantis_sim::kClassMug) {
    return "mug";
  }
  if (id == mantis_sim::kClassPaperCup) {
    return "cup";
  }
  if (id == mantis_sim::kClassStapler) {
    return "stapler";
  }
  return "";
}

mantis_sim::World make_world(const SimDatasetParams & p, std::uint64_t seed)
{
  // A world whose objects do not fit the desks for this seed is retried with derived seeds.
  for (int attempt = 0; attempt < 20; ++attempt) {
    mantis_sim::GeneratorParams g;
    g.seed = static_cast<std::uint32_t>((seed * 2654435761ull + static_cast<std::uint64_t>(attempt) * 97u) &
      0x7fffffffu);
    g.offices = p.world_offices;
    g.mugs = p.mugs_per_office * p.world_offices;
    g.paper_cups = p.cups_per_office * p.world_offices;
    g.staplers = p.staplers_per_office * p.world_offices;
    g.distractors_per_desk = p.distractors_per_desk;
    try {
      return mantis_sim::generate_world(g);
    } catch (const std::runtime_error &) {
      continue;
    }
  }
  throw std::runtime_error("scene seed " + std::to_string(seed) + ": no world fits its objects in 20 attempts");
}

}  // namespace

SceneRecord generate_sim_scene(const SimDatasetParams & p, int index)
{
  p.validate();
  const std::uint64_t seed = p.seed + static_cast<std::uint64_t>(index);
  std::mt19937_64 rng(seed * 0x9E3779B97F4A7C15ull + 17u);
  auto uni = [&rng](double lo, double hi) {return std::uniform_real_distribution<double>(lo, hi)(rng);};

  mantis_sim::World world = make_world(p, seed);
  // Lighting of this scene.
  const double light_scale = uni(0.7, 1.3);
  for (auto & l : world.lights) {
    l.intensity *= light_scale;
  }
  world.ambient.intensity *= uni(0.7, 1.4);

  const auto & desks = world.annotations.desks;
  std::vector<std::pair<std::size_t, std::size_t>> poses;
  for (std::size_t d = 0; d < desks.size(); ++d) {
    for (std::size_t k = 0; k < desks[d].scan_poses.size(); ++k) {
      poses.emplace_back(d, k);
    }
  }
  if (poses.empty()) {
    throw std::runtime_error("scene seed " + std::to_string(seed) + ": the world has no desk scan pose");
  }
  const auto [di, ki] = poses[static_cast<std::size_t>(uni(0.0, static_cast<double>(poses.size()) - 1e-9))];
  mantis_sim::Pose2D pose = desks[di].scan_poses[ki];
  pose.x += uni(-p.pose_jitter_m, p.pose_jitter_m);
  pose.y += uni(-p.pose_jitter_m, p.pose_jitter_m);
  pose.yaw += uni(-p.yaw_jitter_rad, p.yaw_jitter_rad);

  const mantis_sim::Renderer renderer(world, p.threads);
  const mantis_sim::CameraIntrinsics K;
  const Eigen::Isometry3d T_world_camera = mantis_sim::base_pose_to_isometry(pose.x, pose.y, pose.yaw) *
    mantis_sim::CameraMount{}.T_base_camera();
  mantis_sim::LaserScannerParams lp;
  lp.frames = p.frames;
  lp.threads = p.threads;
  lp.seed = seed;
  lp.effects.seed = static_cast<std::uint32_t>(seed & 0xffffffffu);
  lp.effects.exposure = uni(0.85, 1.15);
  const mantis_sim::LaserSweep sweep(renderer, K, T_world_camera, lp);

  // Scanner processing exactly as the ScannerDriver does it (sim device).
  const std::string cam_file = p.camera_info_file.empty() ?
    std::string(MANTIS_DETECTION_SCANNER_CONFIG_DIR "/sim_camera.yaml") : p.camera_info_file;
  const std::string laser_file = p.laser_file.empty() ?
    std::string(MANTIS_DETECTION_SCANNER_CONFIG_DIR "/sim_laser.yaml") : p.laser_file;
  const mantis_scanner::CameraInfo info = mantis_scanner::load_camera_info(cam_file);
  const mantis_scanner::StageModel stage = mantis_scanner::load_laser_calibration(laser_file);
  const mantis_scanner::CameraModel camera(info);
  mantis_scanner::SweepParams sp;
  sp.roi_half_width_px = 24;
  sp.threads = p.threads;
  sp.keep_samples = false;
  sp.validate();
  mantis_scanner::SweepProcessor processor(camera, sp);
  processor.extractor().set_ambient(sweep.ambient_image());
  processor.start_sweep();
  const double tick_rad = 2.0 * M_PI / lp.encoder_ticks;
  const bool by_ticks = stage.rotating && stage.encoder_scale_rad_per_tick != 0.0;
  sweep.for_each([&](const mantis_sim::LaserFrame & f) {
      const double ticks = static_cast<double>(std::llround(f.encoder_angle / tick_rad));
      processor.add_frame(f.image, by_ticks ? stage.plane_at_ticks(ticks) : stage.plane_at_angle(f.encoder_angle));
    });
  const cv::Mat scan_depth = processor.result().depth.clone();
  const cv::Mat scan_contrast = processor.result().contrast.clone();

  // Fusion exactly as FusionNode does it (guide BGR).
  cv::Mat guide;
  cv::cvtColor(sweep.ambient_image(), guide, cv::COLOR_RGB2BGR);
  mantis_fusion::MrfParams mp;
  mp.smoothness_weight = p.smoothness_weight;
  mp.threads = 1;
  mantis_fusion::MrfSolver solver(scan_depth, guide, 1, mp);
  solver.solve(mantis_fusion::MrfBudget::iterations(p.mrf_max_cg_iterations));
  const cv::Mat dense = solver.depth();
  mantis_fusion::PinholeCamera pc;
  pc.fx = info.fx();
  pc.fy = info.fy();
  pc.cx = info.cx();
  pc.cy = info.cy();
  const cv::Mat points = mantis_fusion::depth_to_points(dense, pc);
  const mantis_fusion::NormalMap normals = mantis_fusion::compute_normals(points);
  mantis_fusion::PlaneParams pp;
  pp.min_region_points = p.min_plane_inliers;
  const std::vector<mantis_fusion::Plane> planes = mantis_fusion::extract_planes(points, normals, pp);
  mantis_fusion::SupportParams sup;
  sup.up = Eigen::Vector3f(static_cast<float>(p.up_in_camera[0]), static_cast<float>(p.up_in_camera[1]),
    static_cast<float>(p.up_in_camera[2])).normalized();
  const mantis_fusion::SupportSurfaces support = mantis_fusion::find_support_surfaces(planes, sup);

  SceneRecord s;
  s.id = index;
  s.seed = seed;
  s.image = sweep.ambient_image().clone();
  s.depth = dense;
  s.scanner_depth = scan_depth;
  s.reflectance = scan_contrast;
  s.normals = normals.normals;
  s.intrinsics = CameraIntrinsics{pc.fx, pc.fy, pc.cx, pc.cy};
  s.plane_labels = cv::Mat(points.size(), CV_16UC1, cv::Scalar(0));
  for (std::size_t i = 0; i < planes.size(); ++i) {
    ScenePlane q;
    q.plane.normal = planes[i].normal.cast<double>().normalized();
    q.plane.offset = planes[i].d;
    q.is_floor = support.floor && *support.floor == i;
    q.horizontal = std::find(support.horizontal.begin(), support.horizontal.end(), i) != support.horizontal.end();
    q.inliers = planes[i].inlier_count;
    s.planes.push_back(q);
    s.plane_labels.setTo(cv::Scalar(static_cast<double>(i + 1)), planes[i].inliers);
  }
  for (const auto & b : sweep.ambient_render().boxes) {
    const std::string cls = label_class(b.class_id);
    if (cls.empty() || b.visible_pixels <= 0) {
      continue;
    }
    SceneLabel l;
    l.class_name = cls;
    l.box = Box{static_cast<double>(b.box.x), static_cast<double>(b.box.y), static_cast<double>(b.box.width),
      static_cast<double>(b.box.height)};
    l.occlusion = std::clamp(b.occluded_fraction, 0.0, 1.0);
    l.truncated = b.truncated;
    l.difficult = b.box.width < p.min_box_side || b.box.height < p.min_box_side || l.occlusion > p.difficult_occlusion;
    s.labels.push_back(l);
  }
  return s;
}

void generate_sim_dataset(const SimDatasetParams & params, const std::string & folder,
  const SceneDatasetInfo & info, const std::function<void(int, int, double)> & progress)
{
  params.validate();
  std::filesystem::create_directories(folder);
  std::vector<SceneRecord> meta;
  for (int i = 0; i < params.scenes; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    SceneRecord s = generate_sim_scene(params, i);
    save_scene_images(folder, s);
    // Keep only what dataset.json needs (sizes, planes, labels) in memory.
    SceneRecord m;
    m.id = s.id;
    m.file_name = s.file_name;
    m.seed = s.seed;
    m.intrinsics = s.intrinsics;
    m.planes = s.planes;
    m.labels = s.labels;
    m.image = cv::Mat(s.image.size(), CV_8UC1);
    m.depth = cv::Mat(1, 1, CV_32FC1);
    m.scanner_depth = m.depth;
    m.reflectance = m.depth;
    m.normals = m.depth;
    m.plane_labels = m.depth;
    meta.push_back(std::move(m));
    // dataset.json is rewritten after every scene, so an interrupted run keeps what it made.
    save_scene_dataset_json(folder, info, {"mug", "cup", "stapler"}, meta);
    if (progress) {
      progress(i + 1, params.scenes,
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
  }
}

}  // namespace mantis::detection
