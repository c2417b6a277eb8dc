#include <mantis_scanner/calibration.hpp>

#include <ceres/ceres.h>
#include <ceres/rotation.h>
#include <Eigen/Geometry>

#include <cmath>
#include <stdexcept>

namespace mantis_scanner
{

namespace
{

struct PointResidual
{
  PointResidual(const Eigen::Vector3d & src, const Eigen::Vector3d & dst)
  : src_(src), dst_(dst) {}

  template<typename T>
  bool operator()(const T * aa, const T * t, T * r) const
  {
    const T p[3] = {T(src_.x()), T(src_.y()), T(src_.z())};
    T q[3];
    ceres::AngleAxisRotatePoint(aa, p, q);
    r[0] = q[0] + t[0] - T(dst_.x());
    r[1] = q[1] + t[1] - T(dst_.y());
    r[2] = q[2] + t[2] - T(dst_.z());
    return true;
  }

  Eigen::Vector3d src_, dst_;
};

double rms(const Eigen::Isometry3d & T, const std::vector<Eigen::Vector3d> & src,
  const std::vector<Eigen::Vector3d> & dst)
{
  double ss = 0.0;
  for (size_t i = 0; i < src.size(); ++i) {
    ss += (T * src[i] - dst[i]).squaredNorm();
  }
  return std::sqrt(ss / static_cast<double>(src.size()));
}

}  // namespace

RigidFit fit_rigid_transform(
  const std::vector<Eigen::Vector3d> & src, const std::vector<Eigen::Vector3d> & dst,
  const RigidFitOptions & options)
{
  if (src.size() != dst.size()) {
    throw std::invalid_argument("fit_rigid_transform: " + std::to_string(src.size()) + " source and " +
            std::to_string(dst.size()) + " target points");
  }
  if (src.size() < 3) {
    throw std::invalid_argument("fit_rigid_transform: need at least 3 correspondences");
  }
  if (options.huber_loss_m < 0.0) {
    throw std::invalid_argument("fit_rigid_transform: huber_loss_m must be >= 0");
  }
  Eigen::Matrix3Xd A(3, static_cast<long>(src.size())), B(3, static_cast<long>(src.size()));
  for (size_t i = 0; i < src.size(); ++i) {
    A.col(static_cast<long>(i)) = src[i];
    B.col(static_cast<long>(i)) = dst[i];
  }
  const Eigen::Matrix4d M = Eigen::umeyama(A, B, false);
  if (!M.allFinite()) {
    throw std::invalid_argument("fit_rigid_transform: degenerate point configuration");
  }
  RigidFit fit;
  fit.T_target_source.matrix() = M;
  fit.closed_form_rms_m = rms(fit.T_target_source, src, dst);
  fit.rms_m = fit.closed_form_rms_m;
  if (!options.refine) {
    return fit;
  }
  double aa[3], t[3];
  const Eigen::AngleAxisd ax(Eigen::Matrix3d(M.topLeftCorner<3, 3>()));
  const Eigen::Vector3d aav = ax.angle() * ax.axis();
  for (int i = 0; i < 3; ++i) {
    aa[i] = aav[i];
    t[i] = M(i, 3);
  }
  ceres::Problem problem;
  for (size_t i = 0; i < src.size(); ++i) {
    auto * cost = new ceres::AutoDiffCostFunction<PointResidual, 3, 3, 3>(new PointResidual(src[i], dst[i]));
    problem.AddResidualBlock(cost,
      options.huber_loss_m > 0.0 ? new ceres::HuberLoss(options.huber_loss_m) : nullptr, aa, t);
  }
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = 100;
  so.function_tolerance = 1e-14;
  so.parameter_tolerance = 1e-14;
  so.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  const Eigen::Vector3d aar(aa[0], aa[1], aa[2]);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  const double ang = aar.norm();
  if (ang > 0.0) {
    T.linear() = Eigen::AngleAxisd(ang, aar / ang).toRotationMatrix();
  }
  T.translation() = Eigen::Vector3d(t[0], t[1], t[2]);
  const double r = rms(T, src, dst);
  // Keep the closed form if the refinement did not improve the (unweighted) residual.
  if (summary.IsSolutionUsable() && (options.huber_loss_m > 0.0 || r <= fit.closed_form_rms_m)) {
    fit.T_target_source = T;
    fit.rms_m = r;
  }
  return fit;
}

}  // namespace mantis_scanner
