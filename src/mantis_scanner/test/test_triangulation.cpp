#include <mantis_scanner/calibration.hpp>
#include <mantis_scanner/triangulation.hpp>

#include "synthetic_scene.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>

using namespace mantis_scanner;
using synthetic::Renderer;
using synthetic::Scene;

namespace
{

const CameraInfo kCamera = CameraInfo::pinhole(640, 480, 600.0, 600.0, 319.5, 239.5);
const Eigen::Vector3d kLaserOrigin(0.3, 0.0, 0.0);

struct Sweep
{
  std::vector<cv::Mat> frames;
  std::vector<Plane> planes;
};

// Stage angles sweeping the stripe across the scene (plane angle a puts the stripe at depth z at
// x = 0.3 + z tan(a); at 1.2-1.5 m the image spans a from about +16 to -36 degrees).
Sweep render_sweep(const Renderer & r, int n, double a0_deg, double a1_deg)
{
  const StageModel stage = synthetic::vertical_sweep_stage(kLaserOrigin);
  Sweep s;
  for (int k = 0; k < n; ++k) {
    const double a = (a0_deg + (a1_deg - a0_deg) * k / (n - 1)) * M_PI / 180.0;
    s.planes.push_back(stage.plane_at_angle(a));
    s.frames.push_back(r.render(s.planes.back(), k));
  }
  return s;
}

ScanResult stream(const CameraModel & cam, const SweepParams & sp, const Sweep & s)
{
  SweepProcessor proc(cam, sp);
  for (size_t k = 0; k < s.frames.size(); ++k) {
    proc.add_frame(s.frames[k], s.planes[k]);
  }
  return proc.take_result();
}

bool same_float(float a, float b)
{
  return (std::isnan(a) && std::isnan(b)) || a == b;
}

}  // namespace

TEST(Triangulation, StageModelRotatesThePlaneAboutTheAxis)
{
  StageModel m = synthetic::vertical_sweep_stage(kLaserOrigin);
  const Plane p0 = m.plane_at_angle(0.0);
  EXPECT_NEAR(p0.signed_distance(kLaserOrigin), 0.0, 1e-12);
  const Plane p = m.plane_at_angle(0.3);
  EXPECT_NEAR(p.signed_distance(kLaserOrigin), 0.0, 1e-12);
  EXPECT_NEAR(p.signed_distance(kLaserOrigin + Eigen::Vector3d(0, 0.7, 0)), 0.0, 1e-12);
  EXPECT_NEAR(std::acos(std::abs(p.normal.dot(p0.normal))), 0.3, 1e-12);
  m.angle_offset_rad = 0.1;
  EXPECT_NEAR(std::acos(std::abs(m.plane_at_angle(0.2).normal.dot(p0.normal))), 0.3, 1e-12);
  EXPECT_NEAR(std::acos(std::abs(m.plane_at_ticks(2000.0).normal.dot(p0.normal))),
    0.1 + 2000.0 * m.encoder_scale_rad_per_tick, 1e-12);
}

TEST(Triangulation, RenderedStripeCentresWithinATenthPixel)
{
  Scene scene;
  scene.add_rectangle({0, 0, 1.2}, Eigen::Vector3d(1, 0, 0.3), Eigen::Vector3d::UnitY(), 1.0, 1.0);
  const Renderer r(kCamera, scene, kLaserOrigin, {});
  const StageModel stage = synthetic::vertical_sweep_stage(kLaserOrigin);
  const StripeExtractor ex;
  double ss = 0.0;
  int n = 0;
  for (double a : {-30.0, -15.0, 0.0, 10.0}) {
    const Plane pl = stage.plane_at_angle(a * M_PI / 180.0);
    const auto truth = r.true_columns(pl);
    const StripeProfile p = ex.extract(r.render(pl, 0));
    for (int v = 0; v < 480; ++v) {
      if (std::isnan(truth[static_cast<size_t>(v)])) {
        continue;
      }
      ASSERT_TRUE(p.found(v)) << "angle " << a << " row " << v;
      const double e = p.column[static_cast<size_t>(v)] - truth[static_cast<size_t>(v)];
      ss += e * e;
      ++n;
    }
  }
  ASSERT_GT(n, 1800);
  EXPECT_LT(std::sqrt(ss / n), 0.1);
}

TEST(Triangulation, FlatBoardAt1200mmIsFlatAndAccurate)
{
  // A 1.2 m board, tilted 15 degrees about the vertical, filling the view.
  Scene scene;
  const double t = 15.0 * M_PI / 180.0;
  scene.add_rectangle({0, 0, 1.2}, Eigen::Vector3d(std::cos(t), 0, std::sin(t)), Eigen::Vector3d::UnitY(), 1.0, 1.0);
  const Renderer r(kCamera, scene, kLaserOrigin, {});
  const Sweep s = render_sweep(r, 400, 16.0, -36.0);
  SweepParams sp;
  const CameraModel cam(kCamera);
  const ScanResult res = stream(cam, sp, s);
  std::vector<Eigen::Vector3d> pts;
  double max_err = 0.0;
  for (int v = 48; v < 432; ++v) {
    for (int u = 64; u < 576; ++u) {
      const float z = res.depth.at<float>(v, u);
      if (std::isnan(z)) {
        continue;
      }
      const cv::Vec4f c = res.cloud.at<cv::Vec4f>(v, u);
      pts.emplace_back(c[0], c[1], c[2]);
      max_err = std::max(max_err, static_cast<double>(std::abs(z - r.depth().at<float>(v, u))));
    }
  }
  // Nearly every interior pixel is measured.
  EXPECT_GT(pts.size(), static_cast<size_t>(0.95 * 384 * 512));
  const PlaneFit fit = fit_plane(pts, PlaneFitOptions{0, 3.0});
  EXPECT_LE(fit.rms_m, 1e-3);
  EXPECT_LE(max_err, 2e-3);
  // The plane itself: normal and distance of the true board.
  const Eigen::Vector3d n_true = Eigen::Vector3d(std::cos(t), 0, std::sin(t)).cross(Eigen::Vector3d::UnitY()).normalized();
  EXPECT_GT(std::abs(fit.plane.normal.dot(n_true)), std::cos(0.1 * M_PI / 180.0));
  EXPECT_NEAR(std::abs(fit.plane.d), std::abs(n_true.dot(Eigen::Vector3d(0, 0, 1.2))), 1e-3);
}

TEST(Triangulation, MugSizedCylinderAt1200mmGivesOver1000Points)
{
  Scene scene;
  scene.add_rectangle({0, 0, 1.6}, Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), 2.0, 2.0, 0.7);
  scene.add_cylinder({0.0, 0.0, 1.2}, 0.04, 0.10);
  const Renderer r(kCamera, scene, kLaserOrigin, {});
  const Sweep s = render_sweep(r, 600, 16.0, -36.0);
  const CameraModel cam(kCamera);
  const ScanResult res = stream(cam, SweepParams{}, s);
  int mug = 0;
  double ss = 0.0;
  for (int v = 0; v < 480; ++v) {
    for (int u = 0; u < 640; ++u) {
      const float z = res.depth.at<float>(v, u);
      if (!std::isnan(z) && r.primitive_ids().at<int>(v, u) == 1) {
        ++mug;
        const double e = z - r.depth().at<float>(v, u);
        ss += e * e;
      }
    }
  }
  std::printf("mug points: %d, depth RMS %.3f mm\n", mug, 1e3 * std::sqrt(ss / std::max(mug, 1)));
  EXPECT_GE(mug, 1000);
  EXPECT_LT(std::sqrt(ss / std::max(mug, 1)), 2e-3);
}

TEST(Triangulation, LaserShadowStaysNaNAndDepthStepsAreNotBridged)
{
  // A box in front of a wall: the laser (0.3 m right of the camera) leaves a shadow on the wall to
  // the box's left that the camera sees.
  Scene scene;
  scene.add_rectangle({0, 0, 1.5}, Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), 2.0, 2.0, 0.8);
  scene.add_box({0.0, 0.0, 1.1}, {0.08, 0.12, 0.08});
  const Renderer r(kCamera, scene, kLaserOrigin, {});
  const Sweep s = render_sweep(r, 600, 16.0, -36.0);
  const CameraModel cam(kCamera);
  const ScanResult res = stream(cam, SweepParams{}, s);
  int shadow = 0, shadow_filled = 0, lit_wall = 0, lit_wall_filled = 0;
  for (int v = 0; v < 480; ++v) {
    for (int u = 2; u < 638; ++u) {
      if (r.primitive_ids().at<int>(v, u) < 0) {
        continue;
      }
      const bool dark = !r.lit(u, v) && !r.lit(u - 1, v) && !r.lit(u + 1, v) && !r.lit(u - 2, v) && !r.lit(u + 2, v);
      const bool filled = !std::isnan(res.depth.at<float>(v, u));
      if (dark) {
        ++shadow;
        shadow_filled += filled ? 1 : 0;
      } else if (r.lit(u, v) && r.primitive_ids().at<int>(v, u) == 0 && u > 40 && u < 600) {
        ++lit_wall;
        lit_wall_filled += filled ? 1 : 0;
      }
    }
  }
  ASSERT_GT(shadow, 1000);  // the scene does cast a visible shadow
  EXPECT_EQ(shadow_filled, 0);
  EXPECT_GT(lit_wall_filled, static_cast<int>(0.95 * lit_wall));
  // No interpolated surface between box (z ~ 1.02) and wall (1.5); samples cut by the box's
  // silhouette may be biased by a pixel (~1 cm at the wall), so the band starts 4 cm off each.
  int bridged = 0;
  for (int v = 0; v < 480; ++v) {
    for (int u = 0; u < 640; ++u) {
      const float z = res.depth.at<float>(v, u);
      if (!std::isnan(z) && z > 1.06f && z < 1.46f) {
        ++bridged;
      }
    }
  }
  EXPECT_EQ(bridged, 0);
}

TEST(Triangulation, StreamingResultIdenticalToBatch)
{
  Scene scene;
  scene.add_rectangle({0, 0, 1.5}, Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), 2.0, 2.0, 0.8);
  scene.add_box({-0.1, 0.0, 1.1}, {0.08, 0.12, 0.08});
  scene.add_cylinder({0.15, 0.05, 1.2}, 0.04, 0.1);
  const Renderer r(kCamera, scene, kLaserOrigin, {});
  const Sweep s = render_sweep(r, 150, 16.0, -36.0);
  const CameraModel cam(kCamera);
  for (int roi : {0, 30}) {
    SweepParams sp;
    sp.roi_half_width_px = roi;
    sp.threads = 2;
    const ScanResult a = stream(cam, sp, s);
    const ScanResult b = process_sweep(cam, sp, s.frames, s.planes);
    ASSERT_EQ(a.frames, b.frames);
    ASSERT_EQ(a.samples.size(), b.samples.size());
    ASSERT_GT(a.valid_pixels(), 50000u);
    int diff = 0;
    for (int v = 0; v < 480; ++v) {
      for (int u = 0; u < 640; ++u) {
        const cv::Vec4f ca = a.cloud.at<cv::Vec4f>(v, u), cb = b.cloud.at<cv::Vec4f>(v, u);
        const bool same = same_float(a.depth.at<float>(v, u), b.depth.at<float>(v, u)) &&
          same_float(ca[0], cb[0]) && same_float(ca[1], cb[1]) && same_float(ca[2], cb[2]) &&
          same_float(ca[3], cb[3]) && same_float(a.contrast.at<float>(v, u), b.contrast.at<float>(v, u)) &&
          same_float(a.width.at<float>(v, u), b.width.at<float>(v, u));
        diff += same ? 0 : 1;
      }
    }
    EXPECT_EQ(diff, 0) << "roi " << roi;
  }
}

TEST(Triangulation, GrazingAndWeakSamplesAreFiltered)
{
  Scene scene;
  scene.add_rectangle({0, 0, 1.2}, Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), 1.0, 1.0);
  const Renderer r(kCamera, scene, kLaserOrigin, {});
  const StageModel stage = synthetic::vertical_sweep_stage(kLaserOrigin);
  const Plane pl = stage.plane_at_angle(10.0 * M_PI / 180.0);
  const StripeProfile p = StripeExtractor().extract(r.render(pl, 0));
  const CameraModel cam(kCamera);
  std::vector<ScanPoint> pts;
  TriangulationParams tp;
  EXPECT_EQ(triangulate_profile(cam, pl, p, tp, 0, pts), static_cast<size_t>(p.found_count()));
  // The ray meets this plane at ~10-20 degrees: a 30 degree minimum rejects all.
  tp.min_ray_plane_angle_deg = 30.0;
  EXPECT_EQ(triangulate_profile(cam, pl, p, tp, 0, pts), 0u);
  tp = TriangulationParams{};
  tp.min_contrast = 250.0;
  EXPECT_EQ(triangulate_profile(cam, pl, p, tp, 0, pts), 0u);
  tp = TriangulationParams{};
  tp.max_width_px = 1.0;
  EXPECT_EQ(triangulate_profile(cam, pl, p, tp, 0, pts), 0u);
  // Each accepted point carries its contrast and width and lies on the plane.
  for (const auto & q : pts) {
    EXPECT_NEAR(pl.signed_distance(Eigen::Vector3d(q.x, q.y, q.z)), 0.0, 1e-5);
    EXPECT_GT(q.contrast, 20.0f);
    EXPECT_GT(q.width, 1.0f);
  }
}

TEST(Triangulation, LaserCalibrationFileRoundTripAndErrors)
{
  const std::string dir = MANTIS_TEST_BINARY_DIR;
  StageModel m = synthetic::vertical_sweep_stage(kLaserOrigin);
  m.angle_offset_rad = 0.01;
  save_laser_calibration(m, dir + "/laser_rt.yaml", 0.4, 1234);
  const StageModel l = load_laser_calibration(dir + "/laser_rt.yaml");
  EXPECT_TRUE(l.rotating);
  EXPECT_NEAR((l.base_plane.normal - m.base_plane.normal).norm(), 0.0, 1e-9);
  EXPECT_NEAR(l.base_plane.d, m.base_plane.d, 1e-9);
  EXPECT_NEAR(l.encoder_scale_rad_per_tick, m.encoder_scale_rad_per_tick, 1e-15);
  EXPECT_NEAR(l.angle_offset_rad, 0.01, 1e-12);
  {
    std::ofstream os(dir + "/laser_bad.yaml");
    os << "plane:\n  normal: [0, 0, 1]\n";
  }
  try {
    load_laser_calibration(dir + "/laser_bad.yaml");
    FAIL() << "no exception";
  } catch (const CalibrationFileError & e) {
    EXPECT_EQ(e.field(), "plane.d");
    EXPECT_NE(std::string(e.what()).find("laser_bad.yaml"), std::string::npos);
  }
  {
    std::ofstream os(dir + "/laser_bad2.yaml");
    os << "plane:\n  normal: [0, zero, 1]\n  d: 1\n";
  }
  try {
    load_laser_calibration(dir + "/laser_bad2.yaml");
    FAIL() << "no exception";
  } catch (const CalibrationFileError & e) {
    EXPECT_EQ(e.field(), "plane.normal[1]");
  }
  EXPECT_THROW(load_laser_calibration(dir + "/does_not_exist.yaml"), CalibrationFileError);
}
