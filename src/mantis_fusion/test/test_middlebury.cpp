#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>

#include "mantis_fusion/middlebury.hpp"

namespace mf = mantis_fusion;

TEST(Middlebury, CropOfDollsX4MrfBeatsBicubicAndBilinear) {
  const std::string dir = std::string(MANTIS_SHARED_DATA_DIR) + "/middlebury_upsampling";
  if (!std::filesystem::exists(dir + "/dolls/gt.png")) GTEST_SKIP() << "real data folder " << dir << " absent";
  mf::MiddleburyOptions opt;
  opt.scenes = {"dolls"};
  opt.factors = {4};
  opt.crop = 384;
  opt.mrf.threads = 1;
  const auto report = mf::evaluate_middlebury(dir, opt);
  ASSERT_EQ(report.cases.size(), 1u);
  const auto& r = report.cases[0].rmse;
  std::printf("dolls_x4 crop: mrf %.3f bilinear %.3f bicubic %.3f jbf %.3f guided %.3f\n", r.at("mrf"),
              r.at("bilinear"), r.at("bicubic"), r.at("joint_bilateral"), r.at("guided"));
  EXPECT_LT(r.at("mrf"), 0.8 * r.at("bilinear"));
  EXPECT_LT(r.at("mrf"), r.at("bicubic"));
}

TEST(Middlebury, TunedMrfBeatsGuidedFilterOnCropsOfEveryScene) {
  // Regression guard of the tuned parameter set (middlebury_mrf_params): centred 384x384 crops of the
  // three scenes at factor 16, with the CLI's default budget of 1000 CG iterations (measured: ratios
  // 0.77, 0.62, 0.84, geomean 0.74; MrfParams{} gave 0.94, 0.81, 0.95 at 600 iterations). The full-image figure is the
  // CLI's (mantis fusion eval-middlebury DIR).
  const std::string dir = std::string(MANTIS_SHARED_DATA_DIR) + "/middlebury_upsampling";
  if (!std::filesystem::exists(dir + "/dolls/gt.png")) GTEST_SKIP() << "real data folder " << dir << " absent";
  mf::MiddleburyOptions opt;
  opt.factors = {16};
  opt.crop = 384;
  opt.mrf_budget = mf::MrfBudget::iterations(1000);
  const auto report = mf::evaluate_middlebury(dir, opt);
  ASSERT_EQ(report.cases.size(), 3u);
  for (const auto& c : report.cases) {
    const double ratio = c.rmse.at("mrf") / c.rmse.at("guided");
    std::printf("%s crop: mrf %.3f guided %.3f ratio %.3f\n", mf::MiddleburyReport::key(c).c_str(), c.rmse.at("mrf"),
                c.rmse.at("guided"), ratio);
    EXPECT_LT(ratio, 0.9) << mf::MiddleburyReport::key(c);
  }
  const double g = report.geomean_rmse.at("mrf") / report.geomean_rmse.at("guided");
  std::printf("geomean ratio to guided %.3f\n", g);
  EXPECT_LT(g, 0.8);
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
