#include <mantis_scanner/calibration.hpp>

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <array>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

namespace mantis_scanner
{

namespace
{

// Parameter blocks: axis point [3], axis direction [3] (unit), base normal [3] (unit), base d [1],
// scale [1]; the offset is a constant.
template<typename T>
void triangulate(const T * ap, const T * ad, const T * bn, const T * bd, const T * scale, double offset,
  const RayAtTicks & o, T * p)
{
  const T angle = scale[0] * T(o.ticks) + T(offset);
  const T aa[3] = {ad[0] * angle, ad[1] * angle, ad[2] * angle};
  // Rotated plane: normal R n, passing through R (x0 - a) + a with x0 = -d n.
  T n[3];
  ceres::AngleAxisRotatePoint(aa, bn, n);
  const T x0[3] = {-bd[0] * bn[0] - ap[0], -bd[0] * bn[1] - ap[1], -bd[0] * bn[2] - ap[2]};
  T rx0[3];
  ceres::AngleAxisRotatePoint(aa, x0, rx0);
  const T q[3] = {rx0[0] + ap[0], rx0[1] + ap[1], rx0[2] + ap[2]};
  const T d = -(n[0] * q[0] + n[1] * q[1] + n[2] * q[2]);
  const T den = n[0] * T(o.ray_x) + n[1] * T(o.ray_y) + n[2];
  const T t = -d / den;
  p[0] = t * T(o.ray_x);
  p[1] = t * T(o.ray_y);
  p[2] = t;
}

struct Coplanarity
{
  Coplanarity(const RayAtTicks & o, double offset) : o_(o), offset_(offset) {}
  template<typename T>
  bool operator()(const T * ap, const T * ad, const T * bn, const T * bd, const T * scale, const T * sn,
    const T * sd, T * r) const
  {
    T p[3];
    triangulate(ap, ad, bn, bd, scale, offset_, o_, p);
    r[0] = sn[0] * p[0] + sn[1] * p[1] + sn[2] * p[2] + sd[0];
    return true;
  }
  RayAtTicks o_;
  double offset_;
};

struct MarkDistance
{
  MarkDistance(const RayAtTicks & a, const RayAtTicks & b, double metres, double offset, double w)
  : a_(a), b_(b), metres_(metres), offset_(offset), w_(w) {}
  template<typename T>
  bool operator()(const T * ap, const T * ad, const T * bn, const T * bd, const T * scale, T * r) const
  {
    T pa[3], pb[3];
    triangulate(ap, ad, bn, bd, scale, offset_, a_, pa);
    triangulate(ap, ad, bn, bd, scale, offset_, b_, pb);
    const T dx = pa[0] - pb[0], dy = pa[1] - pb[1], dz = pa[2] - pb[2];
    r[0] = T(w_) * (ceres::sqrt(dx * dx + dy * dy + dz * dz) - T(metres_));
    return true;
  }
  RayAtTicks a_, b_;
  double metres_, offset_, w_;
};

// Gauge: the axis point is the one closest to the origin (a . w = 0).
struct AxisGauge
{
  template<typename T>
  bool operator()(const T * ap, const T * ad, T * r) const
  {
    r[0] = ap[0] * ad[0] + ap[1] * ad[1] + ap[2] * ad[2];
    return true;
  }
};

Eigen::Vector3d point_of(const StageModel & m, const RayAtTicks & o)
{
  const Plane pl = m.plane_at_ticks(o.ticks);
  const Eigen::Vector3d r(o.ray_x, o.ray_y, 1.0);
  return (-pl.d / pl.normal.dot(r)) * r;
}

void evaluate(const StageModel & m, const std::vector<BoardScan> & scans, double & copl, double & dist)
{
  double ss = 0.0, sd = 0.0;
  size_t n = 0, nd = 0;
  for (const auto & s : scans) {
    std::vector<Eigen::Vector3d> pts;
    for (const auto & o : s.stripe) {
      pts.push_back(point_of(m, o));
    }
    const PlaneFit f = fit_plane(pts, PlaneFitOptions{0, 3.0});
    ss += f.rms_m * f.rms_m * static_cast<double>(pts.size());
    n += pts.size();
    for (const auto & d : s.distances) {
      const double e = (point_of(m, s.marks[static_cast<size_t>(d.a)]) -
        point_of(m, s.marks[static_cast<size_t>(d.b)])).norm() - d.metres;
      sd += e * e;
      ++nd;
    }
  }
  copl = std::sqrt(ss / static_cast<double>(std::max<size_t>(n, 1)));
  dist = std::sqrt(sd / static_cast<double>(std::max<size_t>(nd, 1)));
}

}  // namespace

StageRefinementResult refine_stage_model(
  const StageModel & initial, const std::vector<BoardScan> & scans, const StageRefinementOptions & options)
{
  if (scans.empty()) {
    throw std::invalid_argument("refine_stage_model: no board scans");
  }
  for (size_t i = 0; i < scans.size(); ++i) {
    if (scans[i].stripe.size() < 3) {
      throw std::invalid_argument("refine_stage_model: scan " + std::to_string(i) + " has fewer than 3 stripe samples");
    }
    for (const auto & d : scans[i].distances) {
      if (d.a < 0 || d.b < 0 || static_cast<size_t>(d.a) >= scans[i].marks.size() ||
        static_cast<size_t>(d.b) >= scans[i].marks.size() || !(d.metres > 0.0))
      {
        throw std::invalid_argument("refine_stage_model: scan " + std::to_string(i) +
                " has a distance with a missing mark or a non-positive length");
      }
    }
  }
  if (options.restarts < 0) {
    throw std::invalid_argument("refine_stage_model: restarts must be >= 0");
  }
  StageRefinementResult best;
  evaluate(initial, scans, best.initial_coplanarity_rms_m, best.initial_distance_rms_m);
  double best_cost = std::numeric_limits<double>::infinity();
  std::mt19937 rng(options.seed);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int restart = 0; restart <= options.restarts; ++restart) {
    StageModel m = initial;
    m.rotating = true;
    if (restart > 0) {
      m.axis_point += options.restart_axis_point_m * Eigen::Vector3d(g(rng), g(rng), g(rng));
      const double k = options.restart_axis_angle_deg * M_PI / 180.0;
      m.axis_direction = (Eigen::AngleAxisd(k * g(rng), Eigen::Vector3d::UnitX()) *
        Eigen::AngleAxisd(k * g(rng), Eigen::Vector3d::UnitY()) * m.axis_direction).normalized();
      m.encoder_scale_rad_per_tick *= 1.0 + options.restart_scale_fraction * g(rng);
    }
    double ap[3] = {m.axis_point.x(), m.axis_point.y(), m.axis_point.z()};
    Eigen::Vector3d w = m.axis_direction.normalized();
    double ad[3] = {w.x(), w.y(), w.z()};
    const Plane b = m.base_plane.normalised();
    double bn[3] = {b.normal.x(), b.normal.y(), b.normal.z()};
    double bd[1] = {b.d};
    double sc[1] = {m.encoder_scale_rad_per_tick};
    std::vector<std::array<double, 4>> planes(scans.size());
    ceres::Problem problem;
    for (size_t i = 0; i < scans.size(); ++i) {
      std::vector<Eigen::Vector3d> pts;
      for (const auto & o : scans[i].stripe) {
        pts.push_back(point_of(m, o));
      }
      const Plane sp = fit_plane(pts, PlaneFitOptions{0, 3.0}).plane;
      planes[i] = {sp.normal.x(), sp.normal.y(), sp.normal.z(), sp.d};
      for (const auto & o : scans[i].stripe) {
        problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<Coplanarity, 1, 3, 3, 3, 1, 1, 3, 1>(
            new Coplanarity(o, m.angle_offset_rad)), nullptr, ap, ad, bn, bd, sc, planes[i].data(),
          planes[i].data() + 3);
      }
      for (const auto & d : scans[i].distances) {
        problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<MarkDistance, 1, 3, 3, 3, 1, 1>(
            new MarkDistance(scans[i].marks[static_cast<size_t>(d.a)], scans[i].marks[static_cast<size_t>(d.b)],
            d.metres, m.angle_offset_rad, options.distance_weight)), nullptr, ap, ad, bn, bd, sc);
      }
      problem.SetManifold(planes[i].data(), new ceres::SphereManifold<3>());
    }
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<AxisGauge, 1, 3, 3>(new AxisGauge), nullptr, ap, ad);
    problem.SetManifold(ad, new ceres::SphereManifold<3>());
    problem.SetManifold(bn, new ceres::SphereManifold<3>());
    ceres::Solver::Options so;
    so.linear_solver_type = ceres::DENSE_QR;
    so.max_num_iterations = 200;
    so.logging_type = ceres::SILENT;
    so.function_tolerance = 1e-12;
    so.parameter_tolerance = 1e-12;
    ceres::Solver::Summary summary;
    ceres::Solve(so, &problem, &summary);
    if (!summary.IsSolutionUsable() || !(summary.final_cost < best_cost)) {
      continue;
    }
    best_cost = summary.final_cost;
    StageModel r = m;
    r.axis_point = Eigen::Vector3d(ap[0], ap[1], ap[2]);
    r.axis_direction = Eigen::Vector3d(ad[0], ad[1], ad[2]).normalized();
    r.base_plane.normal = Eigen::Vector3d(bn[0], bn[1], bn[2]).normalized();
    r.base_plane.d = bd[0];
    r.encoder_scale_rad_per_tick = sc[0];
    best.model = r;
    best.best_restart = restart;
  }
  if (!std::isfinite(best_cost)) {
    throw std::runtime_error("refine_stage_model: no restart converged to a usable solution");
  }
  evaluate(best.model, scans, best.coplanarity_rms_m, best.distance_rms_m);
  return best;
}

}  // namespace mantis_scanner
