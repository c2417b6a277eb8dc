#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>

#include "mantis_fusion/middlebury.hpp"

namespace mf = mantis_fusion;

namespace {
// Bounds of the shared-data guards below, a little above what the tuned per-factor sets measured
// (384x384 crops, one thread: ratios to the guided filter dolls/laundry/reindeer x2 0.701/0.739/0.412,
// x16 0.774/0.543/0.706, geometric mean 0.631; TGV over IRLS-only with the x2 set's fields and budget
// at x2 on 256x256 crops: 0.557). The factor-independent base set measured x2 0.800/0.868/0.508, x16
// 0.750/0.621/0.834, geometric mean 0.718, TGV over IRLS-only 0.823.
constexpr double kX2Bound = 0.78;
constexpr double kX16Bound = 0.82;
constexpr double kGeomeanBound = 0.67;
constexpr double kTgvOverIrlsBound = 0.62;

/// Options with the tuned per-factor sets, solved on one thread (reproducible figures).
mf::MiddleburyOptions one_thread_options() {
  mf::MiddleburyOptions opt;
  opt.mrf_params = [](int factor) {
    mf::MrfParams p = mf::middlebury_mrf_params(factor);
    p.threads = 1;
    return p;
  };
  return opt;
}
}  // namespace

TEST(Middlebury, CropOfDollsX4MrfBeatsBicubicAndBilinear) {
  const std::string dir = std::string(MANTIS_SHARED_DATA_DIR) + "/middlebury_upsampling";
  if (!std::filesystem::exists(dir + "/dolls/gt.png")) GTEST_SKIP() << "real data folder " << dir << " absent";
  mf::MiddleburyOptions opt = one_thread_options();
  opt.scenes = {"dolls"};
  opt.factors = {4};
  opt.crop = 384;
  const auto report = mf::evaluate_middlebury(dir, opt);
  ASSERT_EQ(report.cases.size(), 1u);
  const auto& r = report.cases[0].rmse;
  std::printf("dolls_x4 crop: mrf %.3f bilinear %.3f bicubic %.3f jbf %.3f guided %.3f\n", r.at("mrf"),
              r.at("bilinear"), r.at("bicubic"), r.at("joint_bilateral"), r.at("guided"));
  EXPECT_LT(r.at("mrf"), 0.8 * r.at("bilinear"));
  EXPECT_LT(r.at("mrf"), r.at("bicubic"));
}

TEST(Middlebury, TunedMrfBeatsGuidedFilterOnCropsOfEveryScene) {
  // Regression guard of the tuned per-factor sets (middlebury_mrf_params(factor): coarse-to-fine
  // start, then the anisotropic TGV primal-dual solver) with their budgets
  // (middlebury_mrf_iterations(factor)): centred 384x384 crops of the three scenes at factors 2 and 16.
  // Measured ratios to the guided filter are printed; the bounds sit a little above them. The
  // full-image figure is the CLI's (mantis fusion eval-middlebury DIR).
  const std::string dir = std::string(MANTIS_SHARED_DATA_DIR) + "/middlebury_upsampling";
  if (!std::filesystem::exists(dir + "/dolls/gt.png")) GTEST_SKIP() << "real data folder " << dir << " absent";
  mf::MiddleburyOptions opt = one_thread_options();
  opt.factors = {2, 16};
  opt.crop = 384;
  const auto report = mf::evaluate_middlebury(dir, opt);
  ASSERT_EQ(report.cases.size(), 6u);
  for (const auto& c : report.cases) {
    const double ratio = c.rmse.at("mrf") / c.rmse.at("guided");
    std::printf("%s crop: mrf %.3f guided %.3f ratio %.3f\n", mf::MiddleburyReport::key(c).c_str(), c.rmse.at("mrf"),
                c.rmse.at("guided"), ratio);
    EXPECT_LT(ratio, c.factor == 2 ? kX2Bound : kX16Bound) << mf::MiddleburyReport::key(c);
  }
  const double g = report.geomean_rmse.at("mrf") / report.geomean_rmse.at("guided");
  std::printf("geomean ratio to guided %.3f\n", g);
  EXPECT_LT(g, kGeomeanBound);
}

TEST(Middlebury, TgvStageImprovesOnTheIrlsStageAtFactor2) {
  // The TGV stage of the tuned set against the same set with the second-order IRLS model only
  // (same budget), on centred crops at factor 2.
  const std::string dir = std::string(MANTIS_SHARED_DATA_DIR) + "/middlebury_upsampling";
  if (!std::filesystem::exists(dir + "/dolls/gt.png")) GTEST_SKIP() << "real data folder " << dir << " absent";
  mf::MiddleburyOptions opt = one_thread_options();
  opt.factors = {2};
  opt.crop = 256;
  const auto tgv = mf::evaluate_middlebury(dir, opt);
  opt.mrf_params = [](int factor) {
    mf::MrfParams p = mf::middlebury_mrf_params(factor);
    p.threads = 1;
    p.model = mf::MrfParams::Model::kSecondOrderIrls;
    return p;
  };
  const auto irls = mf::evaluate_middlebury(dir, opt);
  const double g_tgv = tgv.geomean_rmse.at("mrf"), g_irls = irls.geomean_rmse.at("mrf");
  std::printf("x2 crops geomean RMSE: TGV set %.3f, IRLS only %.3f\n", g_tgv, g_irls);
  EXPECT_LT(g_tgv, kTgvOverIrlsBound * g_irls);
}

TEST(Middlebury, FullImageBaselinesReproduceReferenceFiguresOnDolls) {
  // Per-image figures of the README's reference set, recomputed on the full dolls images.
  const std::string dir = std::string(MANTIS_SHARED_DATA_DIR) + "/middlebury_upsampling";
  if (!std::filesystem::exists(dir + "/dolls/gt.png")) GTEST_SKIP() << "real data folder " << dir << " absent";
  mf::MiddleburyOptions opt;
  opt.scenes = {"dolls"};
  opt.factors = {2, 16};
  opt.run_mrf = false;
  const auto report = mf::evaluate_middlebury(dir, opt);
  ASSERT_EQ(report.cases.size(), 2u);
  // Bilinear error grows with the factor and the guided filter beats bicubic.
  EXPECT_LT(report.cases[0].rmse.at("bilinear"), report.cases[1].rmse.at("bilinear"));
  for (const auto& c : report.cases) EXPECT_LT(c.rmse.at("guided"), c.rmse.at("bicubic"));
  EXPECT_NEAR(report.cases[0].rmse.at("bilinear"), 3.296, 0.01);
  EXPECT_NEAR(report.cases[0].rmse.at("guided"), 1.806, 0.01);
}

TEST(Middlebury, MissingFolderNamesTheFile) {
  mf::MiddleburyOptions opt;
  opt.scenes = {"nope"};
  try {
    mf::evaluate_middlebury("/nonexistent_dir", opt);
    FAIL() << "expected an exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent_dir/nope/gt.png"), std::string::npos) << e.what();
  }
}
