#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "mantis_sim/laser_scanner.hpp"
#include "test_worlds.hpp"

namespace
{

using mantis_sim::CameraIntrinsics;
using mantis_sim::LaserScannerParams;
using mantis_sim::LaserSweep;
using mantis_sim::Renderer;

Eigen::Isometry3d camera_pose()
{
  mantis_sim::CameraMount m;
  m.x = 0.0;
  m.z = 1.0;
  m.tilt = 0.0;
  return mantis_sim::base_pose_to_isometry(1.0, 2.0, 0.0) * m.T_base_camera();
}

LaserScannerParams quiet_params()
{
  LaserScannerParams p;
  p.frames = 60;
  p.effects.noise_sigma = 0.0;
  return p;
}

/// Green-channel excess of a frame over the ambient image.
double excess(const mantis_sim::LaserFrame& f, const cv::Mat& ambient, int u, int v)
{
  return static_cast<double>(f.image.at<cv::Vec3b>(v, u)[1]) - ambient.at<cv::Vec3b>(v, u)[1];
}

/// Column where the camera ray of row v meets the plane on the surface z = depth (bisection).
double analytic_column(const CameraIntrinsics& K, const mantis_sim::LaserPlane& plane, int v, double depth)
{
  double lo = 0.0;
  double hi = K.width - 1.0;
  auto s = [&](double u) { return plane.signed_distance(K.ray(u, v) * depth); };
  if (s(lo) * s(hi) > 0) {
    return -1.0;
  }
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    (s(lo) * s(mid) <= 0 ? hi : lo) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace

TEST(LaserScanner, StripeCentroidMatchesAnalyticPlaneIntersection)
{
  const mantis_sim::World w = mantis_sim::test::box_room(3.0, 4.0);
  const Renderer r(w);
  const CameraIntrinsics K;
  const LaserSweep sweep(r, K, camera_pose(), quiet_params());
  const cv::Mat& ambient = sweep.ambient_image();
  int rows = 0;
  double worst = 0.0;
  for (int idx : {10, 30, 45}) {
    const mantis_sim::LaserFrame f = sweep.frame(idx);
    for (int v = 150; v < 330; v += 3) {
      const double u_star = analytic_column(K, f.true_plane, v, 1.94);  // east wall inner face
      if (u_star < 10 || u_star > K.width - 11) {
        continue;
      }
      double sw = 0.0;
      double su = 0.0;
      const int c = static_cast<int>(std::lround(u_star));
      for (int u = c - 6; u <= c + 6; ++u) {
        const double e = excess(f, ambient, u, v);
        sw += e;
        su += e * u;
      }
      ASSERT_GT(sw, 20.0) << "no stripe in row " << v << " of frame " << idx;
      worst = std::max(worst, std::abs(su / sw - u_star));
      ++rows;
    }
  }
  EXPECT_GT(rows, 100);
  EXPECT_LT(worst, 0.1) << "stripe centroid vs analytic intersection [px]";
  std::printf("stripe centroid error: worst %.4f px over %d rows\n", worst, rows);
}

TEST(LaserScanner, NoStripeWhereTheLaserCannotReach)
{
  mantis_sim::World w = mantis_sim::test::box_room(3.0, 4.0);
  // A pole between the laser (right of the camera, at world y = 1.7) and the east wall.
  mantis_sim::Furniture pole;
  pole.id = "pole";
  pole.type = "cabinet";
  pole.pose = {2.2, 1.45, 0.0};
  pole.size = {0.12, 0.12, 2.0};
  pole.material = "wood";
  w.furniture.push_back(pole);
  const Renderer r(w);
  const CameraIntrinsics K;
  const LaserSweep sweep(r, K, camera_pose(), quiet_params());
  const cv::Mat& ambient = sweep.ambient_image();
  const Eigen::Isometry3d T = camera_pose();
  const Eigen::Vector3d laser_world = T * sweep.true_geometry().origin;
  int shadowed = 0;
  int lit = 0;
  for (int idx = 0; idx < sweep.frame_count(); ++idx) {
    const mantis_sim::LaserFrame f = sweep.frame(idx);
    const int v = 240;
    const double u_star = analytic_column(K, f.true_plane, v, 1.94);
    if (u_star < 5 || u_star > K.width - 6) {
      continue;
    }
    const int c = static_cast<int>(std::lround(u_star));
    bool wall = true;
    for (int u = c - 3; u <= c + 3; ++u) {
      wall = wall && std::abs(sweep.ambient_render().depth.at<float>(v, u) - 1.94f) < 1e-3f;
    }
    if (!wall) {
      continue;  // the camera sees the pole (or its edge) here, not the wall
    }
    const Eigen::Vector3d p_world = T * (K.ray(u_star, v) * 1.94);
    double peak = 0.0;
    for (int u = c - 2; u <= c + 2; ++u) {
      peak = std::max(peak, excess(f, ambient, u, v));
    }
    if (r.occluded(p_world + Eigen::Vector3d(-1e-3, 0, 0), laser_world, 1e-3)) {
      EXPECT_LE(peak, 0.0) << "stripe in the laser shadow, frame " << idx;
      ++shadowed;
    } else {
      EXPECT_GT(peak, 10.0) << "missing stripe, frame " << idx;
      ++lit;
    }
  }
  EXPECT_GE(shadowed, 2);
  EXPECT_GE(lit, 10);
}

TEST(LaserScanner, FramesAreDeterministic)
{
  const mantis_sim::World w = mantis_sim::test::box_room(3.0, 4.0);
  const Renderer r(w);
  const CameraIntrinsics K;
  LaserScannerParams p;
  p.frames = 20;
  p.seed = 9;
  const LaserSweep a(r, K, camera_pose(), p);
  const LaserSweep b(r, K, camera_pose(), p);
  EXPECT_EQ(cv::norm(a.frame(7).image, b.frame(7).image, cv::NORM_INF), 0.0);
  p.seed = 10;
  const LaserSweep c(r, K, camera_pose(), p);
  EXPECT_GT(cv::norm(a.frame(7).image, c.frame(7).image, cv::NORM_L1), 0.0);
  // for_each delivers the same frames, in order.
  int expected = 0;
  a.for_each([&](const mantis_sim::LaserFrame& f) {
    EXPECT_EQ(f.index, expected++);
    if (f.index == 7) {
      EXPECT_EQ(cv::norm(f.image, b.frame(7).image, cv::NORM_INF), 0.0);
    }
  });
  EXPECT_EQ(expected, 20);
  int iterated = 0;
  for (const mantis_sim::LaserFrame& f : a) {
    EXPECT_EQ(f.index, iterated++);
  }
  EXPECT_EQ(iterated, 20);
}

TEST(LaserScanner, EncoderQuantisesAndCalibrationErrorMatters)
{
  const mantis_sim::World w = mantis_sim::test::box_room(3.0, 4.0);
  const Renderer r(w);
  LaserScannerParams p = quiet_params();
  const LaserSweep s(r, CameraIntrinsics{}, camera_pose(), p);
  const double q = 2 * M_PI / p.encoder_ticks;
  EXPECT_NEAR(s.stage_angle(0), p.sweep_center - p.sweep_range / 2, 1e-12);
  EXPECT_NEAR(s.stage_angle(p.frames - 1), p.sweep_center + p.sweep_range / 2, 1e-12);
  for (int i = 0; i < p.frames; ++i) {
    const double e = s.encoder_angle(i);
    EXPECT_NEAR(std::remainder(e, q), 0.0, 1e-12);
    EXPECT_LE(std::abs(e - s.stage_angle(i)), q / 2 + 1e-12);
  }
  // Nominal and true planes differ by the calibration error: ~ centimetres at 2 m.
  const auto t = s.true_plane(30);
  const auto n = s.nominal_plane(30);
  const Eigen::Vector3d x(0.0, 0.3, 2.0);
  const Eigen::Vector3d p_on_true = x - t.normal * t.signed_distance(x);
  EXPECT_NEAR(t.signed_distance(p_on_true), 0.0, 1e-12);
  EXPECT_GT(std::abs(n.signed_distance(p_on_true)), 0.003);
  // Without calibration error the nominal plane is the true one up to encoder quantisation.
  p.calibration_error = mantis_sim::LaserCalibrationError{Eigen::Vector3d::Zero(), 0, 0, 0, 0};
  const LaserSweep exact(r, CameraIntrinsics{}, camera_pose(), p);
  EXPECT_LT(std::abs(exact.nominal_plane(30).signed_distance(p_on_true) -
                     exact.true_plane(30).signed_distance(p_on_true)),
            2.0 * q * 2.5);
}

TEST(LaserScanner, DarkAndSpecularSurfacesReturnLittle)
{
  mantis_sim::World w = mantis_sim::test::box_room(3.0, 4.0);
  w.materials["paint"].laser_reflectance = 0.05;
  w.materials["paint"].specular = 0.8;
  const Renderer dark(w);
  const mantis_sim::World bright_world = mantis_sim::test::box_room(3.0, 4.0);
  const Renderer bright(bright_world);
  const CameraIntrinsics K;
  const LaserSweep a(dark, K, camera_pose(), quiet_params());
  const LaserSweep b(bright, K, camera_pose(), quiet_params());
  const auto fa = a.frame(30);
  const auto fb = b.frame(30);
  const int v = 240;
  const int c = static_cast<int>(std::lround(analytic_column(K, fb.true_plane, v, 1.94)));
  double ea = 0.0, eb = 0.0;
  for (int u = c - 3; u <= c + 3; ++u) {
    ea = std::max(ea, excess(fa, a.ambient_image(), u, v));
    eb = std::max(eb, excess(fb, b.ambient_image(), u, v));
  }
  EXPECT_GT(eb, 30.0);
  EXPECT_LT(ea, 0.1 * eb);
}

TEST(LaserScanner, InvalidParamsAreRejected)
{
  const mantis_sim::World w = mantis_sim::test::box_room();
  const Renderer r(w);
  LaserScannerParams p;
  p.frames = 0;
  EXPECT_THROW(LaserSweep(r, CameraIntrinsics{}, camera_pose(), p), std::invalid_argument);
  p = LaserScannerParams{};
  EXPECT_THROW(LaserSweep(r, CameraIntrinsics{}, camera_pose(), p).frame(600), std::out_of_range);
}
