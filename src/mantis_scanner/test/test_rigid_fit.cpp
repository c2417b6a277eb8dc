#include <mantis_scanner/calibration.hpp>

#include <gtest/gtest.h>

#include <random>

using namespace mantis_scanner;

namespace
{
Eigen::Isometry3d truth()
{
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.2, -1.0, 0.4).normalized())).toRotationMatrix();
  T.translation() = Eigen::Vector3d(0.45, -0.12, 0.83);
  return T;
}

double rotation_error_deg(const Eigen::Isometry3d & a, const Eigen::Isometry3d & b)
{
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle() * 180.0 / M_PI;
}
}  // namespace

TEST(RigidFit, RecoversScannerToArmTransformFromNoisyPairs)
{
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> box(-0.3, 0.3);
  std::normal_distribution<double> noise(0.0, 0.001);
  const Eigen::Isometry3d T = truth();
  std::vector<Eigen::Vector3d> cam, arm;
  for (int i = 0; i < 30; ++i) {
    const Eigen::Vector3d p(box(rng), box(rng), 1.0 + box(rng));
    cam.push_back(p);
    arm.push_back(T * p + Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
  }
  const RigidFit fit = fit_rigid_transform(cam, arm);
  EXPECT_LT(rotation_error_deg(fit.T_target_source, T), 0.3);
  EXPECT_LT((fit.T_target_source.translation() - T.translation()).norm(), 0.002);
  EXPECT_LT(fit.rms_m, 0.0025);
  EXPECT_GT(fit.rms_m, 0.001);
  EXPECT_LE(fit.rms_m, fit.closed_form_rms_m + 1e-12);
}

TEST(RigidFit, HuberRefinementResistsAnOutlier)
{
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> box(-0.3, 0.3);
  std::normal_distribution<double> noise(0.0, 0.0005);
  const Eigen::Isometry3d T = truth();
  std::vector<Eigen::Vector3d> cam, arm;
  for (int i = 0; i < 25; ++i) {
    const Eigen::Vector3d p(box(rng), box(rng), 1.0 + box(rng));
    cam.push_back(p);
    arm.push_back(T * p + Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
  }
  arm[3] += Eigen::Vector3d(0.08, -0.05, 0.1);  // a mislabelled pair
  RigidFitOptions plain;
  RigidFitOptions huber;
  huber.huber_loss_m = 0.002;
  const RigidFit a = fit_rigid_transform(cam, arm, plain);
  const RigidFit b = fit_rigid_transform(cam, arm, huber);
  const double ea = (a.T_target_source.translation() - T.translation()).norm();
  const double eb = (b.T_target_source.translation() - T.translation()).norm();
  EXPECT_LT(eb, 0.5 * ea);
  EXPECT_LT(eb, 0.002);
}

TEST(RigidFit, BadInputThrows)
{
  std::vector<Eigen::Vector3d> a(2, Eigen::Vector3d::Zero()), b(2, Eigen::Vector3d::Zero());
  EXPECT_THROW(fit_rigid_transform(a, b), std::invalid_argument);
  a.resize(4, Eigen::Vector3d::Ones());
  EXPECT_THROW(fit_rigid_transform(a, b), std::invalid_argument);
}
