// mantis-sim: world generation, map export and rendering from the command line.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "mantis_sim/generator.hpp"
#include "mantis_sim/laser_scanner.hpp"
#include "mantis_sim/map_export.hpp"
#include "mantis_sim/objects.hpp"
#include "mantis_sim/renderer.hpp"
#include "mantis_sim/world_yaml.hpp"

namespace
{

mantis_sim::Pose2D parse_pose(const std::string& s)
{
  std::stringstream ss(s);
  std::string tok;
  std::vector<double> v;
  while (std::getline(ss, tok, ',')) {
    try {
      size_t used = 0;
      v.push_back(std::stod(tok, &used));
      if (used != tok.size()) {
        throw std::invalid_argument(tok);
      }
    } catch (const std::exception&) {
      throw CLI::ValidationError("--pose", "expected x,y,yaw (three numbers), got '" + s + "'");
    }
  }
  if (v.size() != 3) {
    throw CLI::ValidationError("--pose", "expected x,y,yaw (three numbers), got '" + s + "'");
  }
  return {v[0], v[1], v[2]};
}

void write_png(const std::filesystem::path& p, const cv::Mat& img)
{
  if (!cv::imwrite(p.string(), img)) {
    throw std::runtime_error("cannot write image '" + p.string() + "'");
  }
  std::fprintf(stderr, "wrote %s\n", p.string().c_str());
}

cv::Mat label_colors(const cv::Mat& labels)
{
  cv::Mat out(labels.size(), CV_8UC3, cv::Scalar(0, 0, 0));
  for (int v = 0; v < labels.rows; ++v) {
    for (int u = 0; u < labels.cols; ++u) {
      const int id = labels.type() == CV_32SC1 ? labels.at<int32_t>(v, u) : labels.at<uint8_t>(v, u);
      if (id > 0) {
        const uint32_t h = static_cast<uint32_t>(id) * 2654435761u;
        out.at<cv::Vec3b>(v, u) = cv::Vec3b(64 + (h & 0xbf), 64 + ((h >> 8) & 0xbf), 64 + ((h >> 16) & 0xbf));
      }
    }
  }
  return out;
}

cv::Mat depth_colors(const cv::Mat& depth, double max_depth)
{
  cv::Mat d8(depth.size(), CV_8UC1);
  cv::Mat valid(depth.size(), CV_8UC1);
  for (int v = 0; v < depth.rows; ++v) {
    for (int u = 0; u < depth.cols; ++u) {
      const float z = depth.at<float>(v, u);
      const bool ok = std::isfinite(z);
      valid.at<uint8_t>(v, u) = ok ? 255 : 0;
      d8.at<uint8_t>(v, u) = ok ? static_cast<uint8_t>(std::clamp(255.0 * z / max_depth, 0.0, 255.0)) : 0;
    }
  }
  cv::Mat col;
  cv::applyColorMap(d8, col, cv::COLORMAP_TURBO);
  col.setTo(cv::Scalar(0, 0, 0), valid == 0);
  return col;
}

int run_generate(uint32_t seed, int offices, int mugs, int cups, int staplers, const std::string& out)
{
  mantis_sim::GeneratorParams p;
  p.seed = seed;
  p.offices = offices;
  p.mugs = mugs;
  p.paper_cups = cups;
  p.staplers = staplers;
  const mantis_sim::World w = mantis_sim::generate_world(p);
  mantis_sim::save_world(w, out);
  std::fprintf(stderr, "wrote %s: %zu rooms, %zu doors, %zu furniture, %zu objects\n", out.c_str(), w.rooms.size(),
               w.doors.size(), w.furniture.size(), w.objects.size());
  return 0;
}

int run_export_map(const std::string& world_path, const std::string& out, double resolution)
{
  const mantis_sim::World w = mantis_sim::load_world(world_path);
  std::filesystem::create_directories(out);
  mantis_sim::MapExportParams p;
  p.resolution = resolution;
  const mantis_sim::OccupancyGrid grid = mantis_sim::make_occupancy_grid(w, p);
  mantis_sim::write_map(grid, out, "map");
  mantis_sim::write_annotations(w, (std::filesystem::path(out) / "annotations.yaml").string());
  std::fprintf(stderr, "wrote %s/map.pgm, map.yaml (%dx%d cells, %.3f m), annotations.yaml\n", out.c_str(),
               grid.width, grid.height, grid.resolution);
  return 0;
}

int run_render(const std::string& world_path, const std::string& pose_s, const std::string& out, uint32_t seed,
               int stripes, int light_samples)
{
  const mantis_sim::Pose2D pose = parse_pose(pose_s);
  const mantis_sim::World w = mantis_sim::load_world(world_path);
  std::filesystem::create_directories(out);
  const std::filesystem::path dir(out);
  mantis_sim::Renderer renderer(w);
  const mantis_sim::CameraIntrinsics K;
  const mantis_sim::CameraMount mount;
  const Eigen::Isometry3d T_world_camera =
    mantis_sim::base_pose_to_isometry(pose.x, pose.y, pose.yaw) * mount.T_base_camera();
  mantis_sim::RenderOptions opt;
  opt.effects.seed = seed;
  opt.effects.light_samples = light_samples;
  const mantis_sim::RenderResult r = renderer.render(K, T_world_camera, opt);
  cv::Mat bgr;
  cv::cvtColor(r.rgb, bgr, cv::COLOR_RGB2BGR);
  write_png(dir / "camera.png", bgr);
  write_png(dir / "depth.png", depth_colors(r.depth, 5.0));
  write_png(dir / "instances.png", label_colors(r.instance));
  write_png(dir / "classes.png", label_colors(r.class_mask));
  cv::Mat boxes = bgr.clone();
  for (const auto& b : r.boxes) {
    cv::rectangle(boxes, b.box, cv::Scalar(0, 255, 255), 1);
    char label[96];
    std::snprintf(label, sizeof(label), "%s %.0f%%", mantis_sim::class_name(b.class_id).c_str(),
                  100.0 * b.occluded_fraction);
    cv::putText(boxes, label, b.box.tl() + cv::Point(0, -2), cv::FONT_HERSHEY_SIMPLEX, 0.35, cv::Scalar(0, 255, 255), 1);
    std::printf("%-16s %-14s box %3d %3d %3d %3d visible %5d unoccluded %5d occluded %.2f%s\n", b.object_id.c_str(),
                mantis_sim::class_name(b.class_id).c_str(), b.box.x, b.box.y, b.box.width, b.box.height,
                b.visible_pixels, b.unoccluded_pixels, b.occluded_fraction, b.truncated ? " truncated" : "");
  }
  write_png(dir / "boxes.png", boxes);
  if (stripes > 0) {
    mantis_sim::LaserScannerParams lp;
    lp.seed = seed;
    mantis_sim::LaserSweep sweep(renderer, K, T_world_camera, lp);
    const int n = sweep.frame_count();
    for (int k = 0; k < stripes; ++k) {
      const int idx = stripes == 1 ? n / 2 : k * (n - 1) / (stripes - 1);
      const mantis_sim::LaserFrame f = sweep.frame(idx);
      cv::Mat fb;
      cv::cvtColor(f.image, fb, cv::COLOR_RGB2BGR);
      char name[64];
      std::snprintf(name, sizeof(name), "stripe_%03d.png", idx);
      write_png(dir / name, fb);
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv)
{
  CLI::App app{"mantis-sim: simulated office worlds (generate, export-map, render)"};
  app.require_subcommand(1);

  auto* gen = app.add_subcommand("generate", "Generate a world YAML (corridor + N offices with closed doors, desks with clutter)");
  uint32_t seed = 1;
  int offices = 4, mugs = -1, cups = -1, staplers = -1;
  std::string out;
  gen->add_option("--seed", seed, "random seed (same seed => same bytes)")->default_val(1);
  gen->add_option("--offices", offices, "number of offices (1..32)")->default_val(4)->check(CLI::Range(1, 32));
  gen->add_option("--mugs", mugs, "total mugs (-1: 25 per 4 offices)")->default_val(-1);
  gen->add_option("--cups", cups, "total disposable paper cups (-1: 10 per 4 offices)")->default_val(-1);
  gen->add_option("--staplers", staplers, "total staplers (-1: 1.5 per office)")->default_val(-1);
  gen->add_option("--out", out, "output world YAML file")->required();

  auto* exp = app.add_subcommand("export-map", "Write a ROS map_server occupancy grid (PGM + YAML) and annotations YAML");
  std::string world_path, out_dir;
  double resolution = 0.05;
  exp->add_option("--world", world_path, "world YAML file")->required()->check(CLI::ExistingFile);
  exp->add_option("--out", out_dir, "output folder")->required();
  exp->add_option("--resolution", resolution, "cell size in metres")->default_val(0.05)->check(CLI::Range(0.005, 1.0));

  auto* ren = app.add_subcommand("render", "Render camera image, depth, masks, boxes and stripe frames as PNGs");
  std::string pose;
  int stripes = 3;
  uint32_t render_seed = 0;
  ren->add_option("--world", world_path, "world YAML file")->required()->check(CLI::ExistingFile);
  ren->add_option("--pose", pose, "robot base pose x,y,yaw in the map frame (m, m, rad)")->required();
  ren->add_option("--out", out_dir, "output folder")->required();
  ren->add_option("--seed", render_seed, "noise seed")->default_val(0);
  int light_samples = 1;
  ren->add_option("--light-samples", light_samples, "shadow rays per light and pixel (1 = hard shadows, more = soft)")
    ->default_val(1)
    ->check(CLI::Range(1, 64));
  ren->add_option("--stripes", stripes, "number of laser stripe frames to write (0 = none)")->default_val(3)->check(CLI::Range(0, 600));

  CLI11_PARSE(app, argc, argv);
  try {
    if (*gen) {
      return run_generate(seed, offices, mugs, cups, staplers, out);
    }
    if (*exp) {
      return run_export_map(world_path, out_dir, resolution);
    }
    return run_render(world_path, pose, out_dir, render_seed, stripes, light_samples);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mantis-sim: error: %s\n", e.what());
    return 1;
  }
}
