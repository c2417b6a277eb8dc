// mantis-bench-sim: camera render time (640x480 with shadows) and a full
// 600-frame laser sweep on the default office world, on 2 threads.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <cstdio>
#include <vector>

#include "mantis_sim/generator.hpp"
#include "mantis_sim/laser_scanner.hpp"
#include "mantis_sim/renderer.hpp"
#include "mantis_sim/sim_dynamics.hpp"
#include "mantis_sim/world_yaml.hpp"

namespace
{

double seconds_since(std::chrono::steady_clock::time_point t0)
{
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

double cpu_seconds()
{
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

double median(std::vector<double> v)
{
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv)
{
  CLI::App app{"mantis-bench-sim: simulator speed (camera frame render, 600-frame stripe sweep)"};
  bool json = false;
  int threads = 2;
  int repeats = 10;
  int sweeps = 3;
  std::string world_path;
  uint32_t seed = 4;
  app.add_flag("--json", json, "print exactly one JSON object on stdout");
  app.add_option("--threads", threads, "worker threads")->default_val(2)->check(CLI::Range(1, 64));
  app.add_option("--repeats", repeats, "camera renders to time")->default_val(10)->check(CLI::Range(1, 1000));
  app.add_option("--sweeps", sweeps, "sweeps to time")->default_val(3)->check(CLI::Range(1, 100));
  bool no_shadows = false;
  app.add_flag("--no-shadows", no_shadows, "render without shadow rays (for comparison)");
  app.add_option("--world", world_path, "world YAML (default: generated office world, --seed)");
  app.add_option("--seed", seed, "generator seed when no --world is given")->default_val(4);
  std::string urdf_path = MANTIS_SIM_ROBOT_URDF;
  app.add_option("--urdf", urdf_path, "robot URDF for the dynamics step timing")->default_val(urdf_path);
  CLI11_PARSE(app, argc, argv);
  try {
    mantis_sim::World world;
    if (world_path.empty()) {
      mantis_sim::GeneratorParams gp;
      gp.seed = seed;
      world = mantis_sim::generate_world(gp);
    } else {
      world = mantis_sim::load_world(world_path);
    }
    if (world.annotations.desks.empty() || world.annotations.desks.front().scan_poses.empty()) {
      throw std::invalid_argument("world has no desk scan pose to render from");
    }
    auto t0 = std::chrono::steady_clock::now();
    mantis_sim::Renderer renderer(world, threads);
    const double build_s = seconds_since(t0);
    const mantis_sim::Pose2D pose = world.annotations.desks.front().scan_poses.front();
    const Eigen::Isometry3d T = mantis_sim::base_pose_to_isometry(pose.x, pose.y, pose.yaw) *
                                mantis_sim::CameraMount{}.T_base_camera();
    const mantis_sim::CameraIntrinsics K;
    mantis_sim::RenderOptions opt;
    opt.effects.shadows = !no_shadows;
    std::vector<double> with_boxes;
    std::vector<double> image_only;
    std::vector<double> with_boxes_cpu;
    renderer.render(K, T, opt);  // warm-up (ray table)
    for (int i = 0; i < repeats; ++i) {
      opt.effects.seed = static_cast<uint32_t>(i);
      opt.boxes = true;
      t0 = std::chrono::steady_clock::now();
      const double c0 = cpu_seconds();
      renderer.render(K, T, opt);
      with_boxes.push_back(seconds_since(t0));
      with_boxes_cpu.push_back(cpu_seconds() - c0);
      opt.boxes = false;
      t0 = std::chrono::steady_clock::now();
      renderer.render(K, T, opt);
      image_only.push_back(seconds_since(t0));
    }
    mantis_sim::LaserScannerParams lp;
    lp.threads = threads;
    std::vector<double> sweep_times;
    std::vector<double> sweep_cpu;
    size_t checksum = 0;
    for (int s = 0; s < sweeps; ++s) {
      lp.seed = static_cast<uint64_t>(s);
      t0 = std::chrono::steady_clock::now();
      const double c0 = cpu_seconds();
      mantis_sim::LaserSweep sweep(renderer, K, T, lp);
      sweep.for_each([&](const mantis_sim::LaserFrame& f) { checksum += f.image.data[f.image.total() / 2]; });
      sweep_times.push_back(seconds_since(t0));
      sweep_cpu.push_back(cpu_seconds() - c0);
    }
    // One SimDynamics step (base, doors, arm following a trajectory, contact checks) at 50 Hz.
    std::vector<double> dyn_times;
    {
      mantis_sim::World dyn_world = world;
      mantis_sim::SimDynamics dyn(dyn_world, {}, pose, mantis_sim::ArmModel::from_urdf_file(urdf_path));
      mantis_sim::ArmTrajectory tr;
      tr.joint_names = dyn.arm_model().joint_names();
      tr.points = {{{0.8, 1.0, 0.9, 0.3, -0.5, 0.4}, 4.0}, {{-0.8, 0.6, 1.4, -0.3, 0.5, -0.4}, 8.0}};
      dyn.arm().set_trajectory(tr);
      for (int k = 0; k < 500; ++k) {
        t0 = std::chrono::steady_clock::now();
        const auto r = dyn.step({0.0, 0.3}, 0.02);
        dyn_times.push_back(seconds_since(t0));
        checksum += r.contacts.size();
      }
    }
    const double dyn_us = 1e6 * median(dyn_times);
    const double frame_ms = 1e3 * median(with_boxes);
    const double image_ms = 1e3 * median(image_only);
    const double sweep_s = median(sweep_times);
    // CPU time / threads: the wall time the work would take on `threads` otherwise idle cores
    // (the wall-clock figures above depend on what else runs on the machine).
    const double frame_cpu_ms = 1e3 * median(with_boxes_cpu) / threads;
    const double sweep_cpu_s = median(sweep_cpu) / threads;
    if (json) {
      std::printf(
        "{\"threads\": %d, \"width\": %d, \"height\": %d, \"triangles\": %zu, \"scene_build_s\": %.4f, "
        "\"camera_frame_ms\": %.3f, \"camera_frame_no_boxes_ms\": %.3f, \"camera_frame_cpu_per_thread_ms\": %.3f, "
        "\"camera_frame_target_ms\": 50, \"sweep_frames\": %d, \"sweep_s\": %.4f, \"sweep_cpu_per_thread_s\": %.4f, "
        "\"sweep_target_s\": 3, \"sweep_frames_per_s\": %.1f, \"dynamics_step_us\": %.1f, \"checksum\": %zu}\n",
        threads, K.width, K.height, renderer.triangle_count(), build_s, frame_ms, image_ms, frame_cpu_ms, lp.frames,
        sweep_s, sweep_cpu_s, lp.frames / sweep_s, dyn_us, checksum);
    } else {
      std::printf("mantis_sim benchmark (%d threads, world '%s', %zu triangles, scene build %.3f s)\n", threads,
                  world.name.c_str(), renderer.triangle_count(), build_s);
      std::printf("%-44s %10s %10s\n", "measure", "median", "target");
      std::printf("%-44s %8.2f ms %7d ms\n", "camera frame 640x480, shadows + boxes", frame_ms, 50);
      std::printf("%-44s %8.2f ms %10s\n", "camera frame 640x480, shadows, no boxes", image_ms, "-");
      std::printf("%-44s %9.3f s %8d s\n", "laser sweep, 600 frames (incl. ambient)", sweep_s, 3);
      std::printf("%-44s %9.1f /s\n", "sweep frames per second", lp.frames / sweep_s);
      std::printf("%-44s %8.2f ms\n", "camera frame CPU time / threads", frame_cpu_ms);
      std::printf("%-44s %9.3f s\n", "laser sweep CPU time / threads", sweep_cpu_s);
      std::printf("%-44s %8.1f us\n", "dynamics step (base, doors, arm, contacts)", dyn_us);
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mantis-bench-sim: error: %s\n", e.what());
    return 1;
  }
}
