#include <mantis_scanner/calibration.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace mantis_scanner;

namespace
{

StageModel true_stage()
{
  StageModel m;
  m.axis_direction = Eigen::Vector3d(0.02, 1.0, 0.01).normalized();
  const Eigen::Vector3d a(0.3, 0.0, 0.0);
  m.axis_point = a - a.dot(m.axis_direction) * m.axis_direction;  // closest to the origin
  m.base_plane.normal = m.axis_direction.cross(Eigen::Vector3d::UnitZ()).normalized();
  m.base_plane.d = -m.base_plane.normal.dot(m.axis_point);
  m.encoder_scale_rad_per_tick = 1e-4;
  m.rotating = true;
  return m;
}

// Stage reading at which the laser plane passes through X (bisection on the rotation angle).
double ticks_through(const StageModel & m, const Eigen::Vector3d & X)
{
  double lo = -0.9, hi = 0.5;
  auto f = [&](double a) {return m.plane_at_angle(a).signed_distance(X);};
  const double flo = f(lo);
  for (int i = 0; i < 100; ++i) {
    const double mid = 0.5 * (lo + hi);
    ((f(mid) > 0) == (flo > 0) ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi) / m.encoder_scale_rad_per_tick;
}

RayAtTicks observe(const Eigen::Vector3d & X, double ticks, std::mt19937 & rng)
{
  std::normal_distribution<double> noise(0.0, 0.02 / 600.0);  // 0.02 px at f = 600
  return {X.x() / X.z() + noise(rng), X.y() / X.z() + noise(rng), ticks};
}

// A 0.5 m board at centre c with normal n; stripes at 25 stage positions, 12 samples each, and
// the four corners of a 0.3 m square as marks.
BoardScan scan_board(const StageModel & m, const Eigen::Vector3d & c, const Eigen::Vector3d & n, std::mt19937 & rng)
{
  BoardScan s;
  const Eigen::Vector3d eu = Eigen::Vector3d::UnitY().cross(n).normalized();
  const Eigen::Vector3d ev = n.cross(eu).normalized();
  const double t0 = ticks_through(m, c - 0.2 * eu), t1 = ticks_through(m, c + 0.2 * eu);
  for (int k = 0; k < 25; ++k) {
    const double t = t0 + (t1 - t0) * k / 24.0;
    const Plane L = m.plane_at_ticks(t);
    // Line of the laser on the board: points c + x eu + y ev with L(x, y) = 0, solved for x.
    for (int j = 0; j < 12; ++j) {
      const double y = -0.2 + 0.4 * j / 11.0;
      const Eigen::Vector3d p0 = c + y * ev;
      const double x = -L.signed_distance(p0) / L.normal.dot(eu);
      s.stripe.push_back(observe(p0 + x * eu, t, rng));
    }
  }
  const double h = 0.15;
  const Eigen::Vector3d corners[4] = {c - h * eu - h * ev, c + h * eu - h * ev, c + h * eu + h * ev, c - h * eu + h * ev};
  for (const auto & X : corners) {
    s.marks.push_back(observe(X, ticks_through(m, X), rng));
  }
  s.distances = {{0, 1, 0.3}, {1, 2, 0.3}, {2, 3, 0.3}, {3, 0, 0.3}, {0, 2, 0.3 * std::sqrt(2.0)},
    {1, 3, 0.3 * std::sqrt(2.0)}};
  return s;
}

}  // namespace

TEST(StageRefinement, RecoversStageFromFlatBoardScansWithKnownDistances)
{
  const StageModel truth = true_stage();
  std::mt19937 rng(9);
  std::vector<BoardScan> scans;
  scans.push_back(scan_board(truth, {0.0, 0.0, 1.2}, Eigen::Vector3d(0.2, 0.0, -1.0).normalized(), rng));
  scans.push_back(scan_board(truth, {-0.1, 0.05, 1.0}, Eigen::Vector3d(-0.3, 0.2, -1.0).normalized(), rng));
  scans.push_back(scan_board(truth, {0.1, -0.05, 1.4}, Eigen::Vector3d(0.1, -0.3, -1.0).normalized(), rng));
  scans.push_back(scan_board(truth, {0.05, 0.1, 1.1}, Eigen::Vector3d(0.35, 0.25, -1.0).normalized(), rng));
  scans.push_back(scan_board(truth, {-0.05, -0.1, 1.3}, Eigen::Vector3d(-0.2, -0.35, -1.0).normalized(), rng));
  StageModel init = truth;
  init.axis_point += Eigen::Vector3d(0.005, 0.0, -0.008);
  init.axis_direction = (Eigen::AngleAxisd(0.7 * M_PI / 180.0, Eigen::Vector3d::UnitZ()) * truth.axis_direction).normalized();
  init.encoder_scale_rad_per_tick *= 1.015;
  init.base_plane.normal = Eigen::AngleAxisd(0.3 * M_PI / 180.0, Eigen::Vector3d::UnitY()) * truth.base_plane.normal;
  StageRefinementOptions opt;
  opt.restarts = 3;
  const StageRefinementResult r = refine_stage_model(init, scans, opt);
  std::printf("coplanarity %.4f mm (initial %.3f), distances %.4f mm (initial %.3f), restart %d\n",
    1e3 * r.coplanarity_rms_m, 1e3 * r.initial_coplanarity_rms_m, 1e3 * r.distance_rms_m,
    1e3 * r.initial_distance_rms_m, r.best_restart);
  EXPECT_GT(r.initial_distance_rms_m, 0.002);  // the perturbed start is visibly wrong
  // Noise floor: 0.02 px is ~0.15 mm in depth at 1.2 m with this 0.3 m baseline.
  EXPECT_LT(r.coplanarity_rms_m, 0.25e-3);
  EXPECT_LT(r.distance_rms_m, 0.25e-3);
  EXPECT_LT(r.coplanarity_rms_m, r.initial_coplanarity_rms_m);
  EXPECT_NEAR(r.model.encoder_scale_rad_per_tick, truth.encoder_scale_rad_per_tick, 0.002e-4);
  EXPECT_GT(std::abs(r.model.axis_direction.dot(truth.axis_direction)), std::cos(0.25 * M_PI / 180.0));
  const Eigen::Vector3d q = r.model.axis_point - truth.axis_point;
  EXPECT_LT((q - q.dot(truth.axis_direction) * truth.axis_direction).norm(), 0.002);
  // The refined model predicts the laser planes.
  for (double t : {-4000.0, -1000.0, 2000.0}) {
    const Plane a = r.model.plane_at_ticks(t).normalised(), b = truth.plane_at_ticks(t).normalised();
    EXPECT_GT(a.normal.dot(b.normal), std::cos(0.05 * M_PI / 180.0)) << t;
    EXPECT_NEAR(a.d, b.d, 0.001) << t;
  }
}

TEST(StageRefinement, InvalidInputThrows)
{
  EXPECT_THROW(refine_stage_model(true_stage(), {}), std::invalid_argument);
  BoardScan s;
  s.stripe.resize(5);
  s.marks.resize(1);
  s.distances = {{0, 3, 0.1}};
  EXPECT_THROW(refine_stage_model(true_stage(), {s}), std::invalid_argument);
}
