// mantis-bench-scanner: time to turn a 600-frame 640x480 sweep into an organised cloud and a depth
// image (the STAIR paper needed 4 s), against a straightforward per-pixel reference implementation
// run in the same process on the same frames.
#include <mantis_scanner/camera_model.hpp>
#include <mantis_scanner/stripe.hpp>
#include <mantis_scanner/triangulation.hpp>

#include "synthetic_scene.hpp"

#include <CLI/CLI.hpp>
#include <opencv2/core.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

using namespace mantis_scanner;

namespace
{

// The reference: every pixel through cv::Mat::at, double arithmetic, whole rows searched, one
// ray computed per sample, the same peak rules and raster interpolation rules.
cv::Mat reference_sweep(const CameraInfo & ci, const std::vector<cv::Mat> & frames,
  const std::vector<Plane> & planes, const StripeParams & sp, const TriangulationParams & tp)
{
  const int w = ci.width, h = ci.height;
  cv::Mat depth(h, w, CV_32FC1, cv::Scalar(std::numeric_limits<float>::quiet_NaN()));
  std::vector<double> prev_u(static_cast<size_t>(h), NAN), prev_z(static_cast<size_t>(h), NAN);
  cv::Mat g(h, w, CV_8UC1);
  for (size_t k = 0; k < frames.size(); ++k) {
    for (int v = 0; v < h; ++v) {
      for (int u = 0; u < w; ++u) {
        g.at<std::uint8_t>(v, u) = frames[k].at<cv::Vec3b>(v, u)[1];
      }
    }
    for (int v = 0; v < h; ++v) {
      int best = 0, bu = 0;
      for (int u = 0; u < w; ++u) {
        if (g.at<std::uint8_t>(v, u) > best) {
          best = g.at<std::uint8_t>(v, u);
          bu = u;
        }
      }
      double cu = NAN, z = NAN;
      const double bg = 0.5 * (g.at<std::uint8_t>(v, std::max(0, bu - sp.background_offset_px)) +
        g.at<std::uint8_t>(v, std::min(w - 1, bu + sp.background_offset_px)));
      const double contrast = best - bg;
      if (contrast >= sp.min_contrast) {
        int second = 0;
        for (int u = 0; u < w; ++u) {
          if (std::abs(u - bu) > sp.competing_exclusion_px) {
            second = std::max<int>(second, g.at<std::uint8_t>(v, u));
          }
        }
        if (second - bg < sp.competing_peak_ratio * contrast) {
          const double thr = bg + sp.centroid_threshold * contrast;
          double sw = 0, swx = 0;
          for (int u = std::max(0, bu - sp.window_half_width); u <= std::min(w - 1, bu + sp.window_half_width); ++u) {
            const double wt = g.at<std::uint8_t>(v, u) - thr;
            if (wt > 0) {
              sw += wt;
              swx += wt * u;
            }
          }
          cu = swx / sw;
          const Eigen::Vector3d r((cu - ci.cx()) / ci.fx(), (v - ci.cy()) / ci.fy(), 1.0);
          const double t = -planes[k].d / planes[k].normal.dot(r);
          z = t;
          const int un = static_cast<int>(std::lround(cu));
          float & d = depth.at<float>(v, un);
          if (std::isnan(d) || z < d) {
            d = static_cast<float>(z);
          }
          const double pu = prev_u[static_cast<size_t>(v)], pz = prev_z[static_cast<size_t>(v)];
          if (!std::isnan(pu) && std::abs(z - pz) <= tp.gap_threshold_m && std::abs(cu - pu) <= tp.max_column_gap_px) {
            for (int u = static_cast<int>(std::ceil(std::min(pu, cu))); u <= static_cast<int>(std::floor(std::max(pu, cu))); ++u) {
              const double a = cu != pu ? (u - pu) / (cu - pu) : 0.0;
              const double zi = pz + a * (z - pz);
              float & di = depth.at<float>(v, u);
              if (std::isnan(di) || zi < di) {
                di = static_cast<float>(zi);
              }
            }
          }
        }
      }
      prev_u[static_cast<size_t>(v)] = cu;
      prev_z[static_cast<size_t>(v)] = z;
    }
  }
  return depth;
}

double ms_since(std::chrono::steady_clock::time_point t0)
{
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

int main(int argc, char ** argv)
{
  CLI::App app{"mantis-bench-scanner: 600 synthetic 640x480 BGR frames (a box, a mug-sized cylinder and\n"
    "a wall, green laser sweeping across) into organised cloud + depth, timed against a per-pixel\n"
    "reference implementation. Frames are rendered before timing."};
  int frames_n = 600, threads = 2, roi = 24, repeats = 3;
  unsigned long seed = 7;
  bool json = false;
  app.add_option("--frames", frames_n, "frames in the sweep")->check(CLI::Range(2, 5000));
  app.add_option("--threads", threads, "worker threads for the per-row work")->check(CLI::Range(1, 64));
  app.add_option("--roi", roi, "ROI half width around the previous stripe, px (0 = whole rows)");
  app.add_option("--repeats", repeats, "timed repetitions (best is reported)")->check(CLI::Range(1, 100));
  app.add_option("--seed", seed, "noise seed");
  app.add_flag("--json", json, "print one JSON object");
  CLI11_PARSE(app, argc, argv);

  const CameraInfo ci = CameraInfo::pinhole(640, 480, 600.0, 600.0, 319.5, 239.5);
  const CameraModel camera(ci);
  synthetic::Scene scene;
  scene.add_rectangle({0, 0, 1.6}, Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), 2.0, 2.0, 0.8);
  scene.add_box({-0.15, 0.05, 1.2}, {0.1, 0.1, 0.1}, 0.9);
  scene.add_cylinder({0.15, 0.05, 1.2}, 0.04, 0.1, 1.0);
  const Eigen::Vector3d origin(0.3, 0.0, 0.0);
  synthetic::RenderOptions ro;
  ro.seed = seed;
  const synthetic::Renderer renderer(ci, scene, origin, ro);
  const StageModel stage = synthetic::vertical_sweep_stage(origin);
  std::vector<cv::Mat> frames;
  std::vector<Plane> planes;
  std::fprintf(stderr, "rendering %d frames...\n", frames_n);
  for (int k = 0; k < frames_n; ++k) {
    // Sweep the stripe from the right to the left edge of the image on the wall (the plane at
    // angle a meets depth z at x = 0.3 + z tan a).
    const double a = (16.0 - 52.0 * k / (frames_n - 1)) * M_PI / 180.0;
    planes.push_back(stage.plane_at_angle(a));
    frames.push_back(renderer.render(planes.back(), k));
  }

  SweepParams sp;
  sp.threads = threads;
  sp.roi_half_width_px = roi;
  sp.keep_samples = false;
  SweepProcessor proc(camera, sp);
  double best = 1e30;
  size_t valid = 0;
  for (int r = 0; r < repeats; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    proc.start_sweep();
    for (int k = 0; k < frames_n; ++k) {
      proc.add_frame(frames[static_cast<size_t>(k)], planes[static_cast<size_t>(k)]);
    }
    const double ms = ms_since(t0);
    best = std::min(best, ms);
    valid = proc.result().valid_pixels();
  }
  const auto t1 = std::chrono::steady_clock::now();
  const cv::Mat ref = reference_sweep(ci, frames, planes, sp.stripe, sp.triangulation);
  const double ref_ms = ms_since(t1);
  size_t ref_valid = 0, both = 0;
  double max_diff = 0.0;
  for (int v = 0; v < ref.rows; ++v) {
    for (int u = 0; u < ref.cols; ++u) {
      const float a = ref.at<float>(v, u), b = proc.result().depth.at<float>(v, u);
      ref_valid += std::isnan(a) ? 0 : 1;
      if (!std::isnan(a) && !std::isnan(b)) {
        ++both;
        max_diff = std::max(max_diff, static_cast<double>(std::abs(a - b)));
      }
    }
  }
  const double fps = 1000.0 * frames_n / best;
  if (json) {
    std::printf("{\"frames\": %d, \"width\": 640, \"height\": 480, \"threads\": %d, \"roi_half_width_px\": %d, "
      "\"total_ms\": %.3f, \"per_frame_ms\": %.4f, \"frames_per_s\": %.1f, \"reference_total_ms\": %.3f, "
      "\"speedup\": %.2f, \"valid_pixels\": %zu, \"reference_valid_pixels\": %zu}\n",
      frames_n, threads, roi, best, best / frames_n, fps, ref_ms, ref_ms / best, valid, ref_valid);
  } else {
    std::printf("%-28s %10s %12s %10s\n", "implementation", "total ms", "per frame ms", "frames/s");
    std::printf("%-28s %10.2f %12.4f %10.0f\n", "SweepProcessor", best, best / frames_n, fps);
    std::printf("%-28s %10.2f %12.4f %10.0f\n", "per-pixel reference", ref_ms, ref_ms / frames_n, 1000.0 * frames_n / ref_ms);
    std::printf("speedup %.1fx; valid depth pixels %zu (reference %zu, %zu in both, max |dz| %.4f m)\n",
      ref_ms / best, valid, ref_valid, both, max_diff);
    std::printf("paper: 4000 ms for ~600 frames; target <= 150 ms on 2 cores\n");
  }
  return 0;
}
