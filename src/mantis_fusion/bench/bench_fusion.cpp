// mantis-bench-fusion: timings of the fusion hot paths on a synthetic 640x480 scene.
//
// Scene (seeded): floor, back wall and two boxes seen by a pinhole camera (fx = fy = 525), each
// surface with its own flat colour in the guide image. MRF input at scanner density: one depth
// measurement per camera pixel (scale 1), 10 % of pixels missing (NaN, uniformly at random) and
// Gaussian noise of 3 mm. Reported:
//  - MRF anytime curve: energy and RMSE against ground truth vs solver time, one point per IRLS
//    reweighting (10 CG iterations), and the time to get within 1 % of the converged energy
//    (converged = a separate run to relative tolerance 1e-7);
//  - plane extraction (normals + region growing) on the MRF result: median of repeated runs.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <random>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <opencv2/imgproc.hpp>

#include "mantis_fusion/camera_model.hpp"
#include "mantis_fusion/mrf.hpp"
#include "mantis_fusion/normals.hpp"
#include "mantis_fusion/planes.hpp"

namespace mf = mantis_fusion;
using Clock = std::chrono::steady_clock;

namespace {

struct Scene {
  cv::Mat depth, guide, noisy;
  mf::PinholeCamera camera{525.0, 525.0, 319.5, 239.5};
};

Scene make_scene(unsigned seed) {
  Scene s;
  const int w = 640, h = 480;
  s.depth.create(h, w, CV_32FC1);
  s.guide.create(h, w, CV_8UC3);
  // Camera 1.3 m above the floor, pitched down 25 degrees.
  const double pitch = 25.0 * M_PI / 180.0;
  const Eigen::Vector3d up(0.0, -std::cos(pitch), -std::sin(pitch));
  const Eigen::Vector3d fwd(0.0, -std::sin(pitch), std::cos(pitch));
  const Eigen::Vector3d right(1.0, 0.0, 0.0);
  struct Box {
    double x0, x1, f0, f1, top;
    cv::Vec3b colour_top, colour_front;
  };
  const Box boxes[2] = {{-0.9, -0.1, 1.8, 2.4, 0.7, {60, 160, 200}, {40, 100, 150}},
                        {0.2, 0.8, 2.2, 2.6, 0.45, {200, 80, 80}, {150, 50, 60}}};
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const Eigen::Vector3d ray((u - s.camera.cx) / s.camera.fx, (v - s.camera.cy) / s.camera.fy, 1.0);
      double best = 1e9;
      cv::Vec3b colour(0, 0, 0);
      auto hit_plane = [&](const Eigen::Vector3d& n, double off, const cv::Vec3b& c, auto inside) {
        const double den = n.dot(ray);
        if (std::abs(den) < 1e-9) return;
        const double t = (off) / den;  // n . (t ray) = off
        if (t <= 0.05 || t >= best) return;
        const Eigen::Vector3d p = t * ray;
        if (!inside(p)) return;
        best = t;
        colour = c;
      };
      hit_plane(up, -1.3, cv::Vec3b(120, 120, 110), [](const Eigen::Vector3d&) { return true; });     // floor
      hit_plane(fwd, 3.5, cv::Vec3b(200, 210, 220), [](const Eigen::Vector3d&) { return true; });     // wall
      for (const Box& b : boxes) {
        auto in_box = [&](const Eigen::Vector3d& p, int skip) {
          const double x = right.dot(p), f = fwd.dot(p), z = up.dot(p) + 1.3;
          return (skip == 0 || (x >= b.x0 && x <= b.x1)) && (skip == 1 || (f >= b.f0 && f <= b.f1)) &&
                 (skip == 2 || (z >= 0.0 && z <= b.top));
        };
        hit_plane(up, b.top - 1.3, b.colour_top, [&](const Eigen::Vector3d& p) { return in_box(p, 2); });
        hit_plane(fwd, b.f0, b.colour_front, [&](const Eigen::Vector3d& p) { return in_box(p, 1); });
        hit_plane(right, b.x0, b.colour_front, [&](const Eigen::Vector3d& p) { return in_box(p, 0); });
        hit_plane(right, b.x1, b.colour_front, [&](const Eigen::Vector3d& p) { return in_box(p, 0); });
      }
      s.depth.at<float>(v, u) = static_cast<float>(best);  // ray has z = 1: t is the depth
      s.guide.at<cv::Vec3b>(v, u) = colour;
    }
  }
  std::mt19937 rng(seed);
  std::normal_distribution<float> noise(0.0f, 0.003f);
  std::uniform_real_distribution<float> uni(0.0f, 1.0f);
  s.noisy = s.depth.clone();
  for (auto it = s.noisy.begin<float>(); it != s.noisy.end<float>(); ++it) {
    *it = uni(rng) < 0.1f ? std::numeric_limits<float>::quiet_NaN() : *it + noise(rng);
  }
  return s;
}

double rmse(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat d = a - b;
  return std::sqrt(cv::mean(d.mul(d))[0]);
}

struct CurvePoint {
  double ms, cpu_ms, energy, rmse;  // wall and process CPU time (all threads) of the solver calls
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"mantis-bench-fusion: MRF anytime curve and plane-extraction time on a synthetic 640x480 scene"};
  bool json = false;
  int threads = 2;
  int repeats = 15;
  unsigned seed = 1;
  app.add_flag("--json", json, "print exactly one JSON object");
  app.add_option("--threads", threads, "solver threads")->capture_default_str();
  app.add_option("--repeats", repeats, "repetitions of the plane extraction")->capture_default_str();
  app.add_option("--seed", seed, "scene noise seed")->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  const Scene scene = make_scene(seed);
  mf::MrfParams params;
  params.threads = threads;

  // Reference: converged energy.
  mf::MrfParams tight = params;
  tight.convergence_tolerance = 1e-7;
  mf::MrfSolver reference(scene.noisy, scene.guide, 1, tight);
  const auto ref = reference.solve(mf::MrfBudget::unlimited());
  const double e_star = ref.energy;

  // Timed anytime run: resume in steps of one reweighting; RMSE computed outside the timed calls.
  std::vector<CurvePoint> curve;
  mf::MrfSolver solver(scene.noisy, scene.guide, 1, tight);
  double solver_ms = 0.0, solver_cpu_ms = 0.0;
  auto t0 = Clock::now();
  std::clock_t c0 = std::clock();
  auto st = solver.solve(mf::MrfBudget::iterations(0));
  solver_ms += std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  solver_cpu_ms += 1e3 * static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
  curve.push_back({solver_ms, solver_cpu_ms, st.energy, rmse(solver.depth(), scene.depth)});
  double ms_to_1pct = -1.0, cpu_ms_to_1pct = -1.0;
  if ((st.energy - e_star) <= 0.01 * e_star) {
    ms_to_1pct = solver_ms;
    cpu_ms_to_1pct = solver_cpu_ms;
  }
  while (!st.converged && solver_ms < 3000.0) {
    t0 = Clock::now();
    c0 = std::clock();
    st = solver.resume(mf::MrfBudget::iterations(params.cg_iterations_per_reweight));
    solver_ms += std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    solver_cpu_ms += 1e3 * static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
    curve.push_back({solver_ms, solver_cpu_ms, st.energy, rmse(solver.depth(), scene.depth)});
    if (ms_to_1pct < 0.0 && (st.energy - e_star) <= 0.01 * e_star) {
      ms_to_1pct = solver_ms;
      cpu_ms_to_1pct = solver_cpu_ms;
    }
  }
  const double input_rmse = [&] {
    double s = 0.0;
    long n = 0;
    for (int v = 0; v < scene.depth.rows; ++v) {
      for (int u = 0; u < scene.depth.cols; ++u) {
        const float z = scene.noisy.at<float>(v, u);
        if (z == z) {
          s += (z - scene.depth.at<float>(v, u)) * (z - scene.depth.at<float>(v, u));
          ++n;
        }
      }
    }
    return std::sqrt(s / static_cast<double>(n));
  }();

  // Plane extraction on the MRF result.
  const cv::Mat points = mf::depth_to_points(solver.depth(), scene.camera);
  std::vector<double> t_normals, t_planes, c_total;
  size_t n_planes = 0;
  for (int r = 0; r < repeats; ++r) {
    auto a = Clock::now();
    const std::clock_t ca = std::clock();
    const auto nm = mf::compute_normals(points);
    auto b = Clock::now();
    const auto planes = mf::extract_planes(points, nm);
    auto c = Clock::now();
    c_total.push_back(1e3 * static_cast<double>(std::clock() - ca) / CLOCKS_PER_SEC);
    n_planes = planes.size();
    t_normals.push_back(std::chrono::duration<double, std::milli>(b - a).count());
    t_planes.push_back(std::chrono::duration<double, std::milli>(c - b).count());
  }
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  const double ms_normals = median(t_normals), ms_planes = median(t_planes), cpu_ms_extraction = median(c_total);
  const double pixels = 640.0 * 480.0;

  if (json) {
    std::printf("{\"image\": \"640x480\", \"input\": \"dense, 10%% NaN, sigma 3 mm\", \"threads\": %d, ", threads);
    std::printf("\"input_rmse_m\": %.6f, \"converged_energy\": %.6g, \"converged_rmse_m\": %.6f, ", input_rmse, e_star,
                rmse(reference.depth(), scene.depth));
    std::printf("\"reference_solve_ms\": %.2f, \"ms_to_within_1pct_energy\": %.2f, \"cpu_ms_to_within_1pct_energy\": %.2f, "
                "\"curve\": [", ref.seconds * 1e3, ms_to_1pct, cpu_ms_to_1pct);
    for (size_t i = 0; i < curve.size(); ++i) {
      std::printf("%s{\"ms\": %.2f, \"cpu_ms\": %.2f, \"energy\": %.6g, \"rmse_m\": %.6f}", i ? ", " : "", curve[i].ms,
                  curve[i].cpu_ms, curve[i].energy, curve[i].rmse);
    }
    std::printf("], \"normals_ms\": %.2f, \"planes_ms\": %.2f, \"normals_plus_planes_ms\": %.2f, "
                "\"normals_plus_planes_cpu_ms\": %.2f, \"planes_found\": %zu, \"mrf_pixels_per_s_to_1pct\": %.4g}\n",
                ms_normals, ms_planes, ms_normals + ms_planes, cpu_ms_extraction, n_planes, ms_to_1pct > 0 ? pixels / (ms_to_1pct * 1e-3) : 0.0);
    return 0;
  }
  std::printf("MRF on 640x480, dense input with 10%% NaN and 3 mm noise, %d thread(s)\n", threads);
  std::printf("  input RMSE %.2f mm; converged energy %.6g (RMSE %.2f mm, %.1f ms to tolerance 1e-7)\n",
              input_rmse * 1e3, e_star, rmse(reference.depth(), scene.depth) * 1e3, ref.seconds * 1e3);
  std::printf("  time to within 1%% of converged energy: %.1f ms wall, %.1f ms CPU (target <= 100 ms)\n", ms_to_1pct,
              cpu_ms_to_1pct);
  std::printf("  anytime curve (until relative excess < 1e-4):\n  %10s %10s %14s %12s %10s\n", "wall ms", "CPU ms", "energy",
              "rel. excess", "RMSE mm");
  for (const auto& p : curve) {
    const double excess = (p.energy - e_star) / e_star;
    std::printf("  %10.1f %10.1f %14.6g %12.4g %10.3f\n", p.ms, p.cpu_ms, p.energy, excess, p.rmse * 1e3);
    if (excess < 1e-4) break;
  }
  std::printf("plane extraction on the MRF result (median of %d): normals %.1f ms + region growing %.1f ms = %.1f ms "
              "wall, %.1f ms CPU (target <= 30 ms), %zu planes\n",
              repeats, ms_normals, ms_planes, ms_normals + ms_planes, cpu_ms_extraction, n_planes);
  return 0;
}
