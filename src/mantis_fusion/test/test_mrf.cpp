#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include <opencv2/imgproc.hpp>

#include "mantis_fusion/mrf.hpp"

namespace mf = mantis_fusion;

namespace {

/// Ground-truth scene on a w x h raster: a tilted background plane and a box (fronto-parallel step
/// towards the camera) in x in [box_x0, box_x1); the guide colours the two differently with texture-free
/// regions, so the depth step lies exactly on a colour edge.
struct Scene {
  cv::Mat depth;  // CV_32FC1 ground truth
  cv::Mat guide;  // CV_8UC3
};

Scene make_scene(int w, int h, int box_x0, int box_x1) {
  Scene s;
  s.depth.create(h, w, CV_32FC1);
  s.guide.create(h, w, CV_8UC3);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const bool box = x >= box_x0 && x < box_x1 && y >= h / 4 && y < 3 * h / 4;
      s.depth.at<float>(y, x) = box ? 1.0f + 0.001f * y : 2.0f + 0.004f * x + 0.002f * y;
      s.guide.at<cv::Vec3b>(y, x) = box ? cv::Vec3b(40, 60, 200) : cv::Vec3b(180, 170, 60);
    }
  }
  return s;
}

/// Block averages of gt over k x k blocks plus Gaussian noise (the noisy-Middlebury model).
cv::Mat observe(const cv::Mat& gt, int k, double sigma, unsigned seed) {
  cv::Mat low;
  cv::resize(gt, low, cv::Size(gt.cols / k, gt.rows / k), 0, 0, cv::INTER_AREA);
  std::mt19937 rng(seed);
  std::normal_distribution<float> n(0.0f, static_cast<float>(sigma));
  for (auto it = low.begin<float>(); it != low.end<float>(); ++it) *it += n(rng);
  return low;
}

double rmse_in(const cv::Mat& a, const cv::Mat& b, const cv::Rect& roi) {
  cv::Mat d = a(roi) - b(roi);
  return std::sqrt(cv::mean(d.mul(d))[0]);
}

mf::MrfParams test_params() {
  mf::MrfParams p;
  p.threads = 1;
  return p;
}

}  // namespace

TEST(Mrf, EnergyNeverIncreasesAcrossIterationsAndResumes) {
  const Scene s = make_scene(160, 120, 60, 110);
  const cv::Mat low = observe(s.depth, 4, 0.01, 1);
  mf::MrfSolver solver(low, s.guide, 4, test_params());
  solver.solve(mf::MrfBudget::iterations(7));
  for (int i = 0; i < 20; ++i) solver.resume(mf::MrfBudget::iterations(13));
  const auto& tr = solver.trace();
  ASSERT_GE(tr.size(), 10u);
  for (size_t i = 1; i < tr.size(); ++i) {
    EXPECT_LE(tr[i].energy, tr[i - 1].energy) << "energy rose at trace entry " << i;
  }
  EXPECT_LT(tr.back().energy, tr.front().energy);
  EXPECT_DOUBLE_EQ(solver.energy(solver.depth()), solver.status().energy);
}

TEST(Mrf, ResumedRunEqualsOneLongRun) {
  const Scene s = make_scene(96, 64, 30, 70);
  const cv::Mat low = observe(s.depth, 2, 0.01, 2);
  mf::MrfParams p = test_params();
  p.convergence_tolerance = 0.0;
  mf::MrfSolver a(low, s.guide, 2, p);
  a.solve(mf::MrfBudget::iterations(60));
  mf::MrfSolver b(low, s.guide, 2, p);
  b.solve(mf::MrfBudget::iterations(20));
  b.resume(mf::MrfBudget::iterations(30));
  b.resume(mf::MrfBudget::iterations(10));
  EXPECT_EQ(a.status().cg_iterations, 60);
  EXPECT_EQ(b.status().cg_iterations, 60);
  EXPECT_EQ(cv::norm(a.depth(), b.depth(), cv::NORM_INF), 0.0);
}

TEST(Mrf, ZeroTimeBudgetGivesInitialisationAndResumeConverges) {
  const Scene s = make_scene(128, 96, 40, 90);
  const cv::Mat low = observe(s.depth, 4, 0.01, 3);
  mf::MrfSolver solver(low, s.guide, 4, test_params());
  const auto first = solver.solve(mf::MrfBudget::seconds(0.0));
  EXPECT_EQ(first.cg_iterations, 0);
  EXPECT_FALSE(first.converged);
  ASSERT_FALSE(solver.depth().empty());
  const auto last = solver.resume(mf::MrfBudget::unlimited());
  EXPECT_TRUE(last.converged);
  EXPECT_LT(last.energy, first.energy);
  EXPECT_LT(rmse_in(solver.depth(), s.depth, cv::Rect(0, 0, 128, 96)), 0.02);
}

TEST(Mrf, DenseNoisyDepthWithMissingPixelsIsDenoisedAndFilled) {
  // Scanner-density input: one measurement per pixel, 10 % random NaN plus a 12x12 hole, noise 5 mm.
  const Scene s = make_scene(160, 120, 50, 120);
  cv::Mat z = s.depth.clone();
  std::mt19937 rng(4);
  std::normal_distribution<float> n(0.0f, 0.005f);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (auto it = z.begin<float>(); it != z.end<float>(); ++it) {
    *it = u(rng) < 0.1f ? std::numeric_limits<float>::quiet_NaN() : *it + n(rng);
  }
  const cv::Rect hole(10, 10, 12, 12);
  z(hole).setTo(std::numeric_limits<float>::quiet_NaN());
  const cv::Mat out = mf::upsample_depth_mrf(z, s.guide, 1, test_params());
  ASSERT_EQ(out.size(), s.depth.size());
  EXPECT_EQ(cv::countNonZero(out != out), 0) << "NaN in the output";
  // Away from the box outline, error well below the 5 mm noise.
  const double e_bg = rmse_in(out, s.depth, cv::Rect(5, 5, 40, 110));
  const double e_box = rmse_in(out, s.depth, cv::Rect(60, 40, 50, 40));
  EXPECT_LT(e_bg, 0.0025);
  EXPECT_LT(e_box, 0.0025);
  // The hole lies on a plane: second-difference smoothness extrapolates it.
  EXPECT_LT(rmse_in(out, s.depth, hole), 0.003);
}

TEST(Mrf, DepthStepOnAColourEdgeStaysSharp) {
  const Scene s = make_scene(192, 128, 64, 136);  // box edges at x = 64 and 136 (multiples of 8)
  const int k = 8;
  const cv::Mat low = observe(s.depth, k, 0.005, 5);
  const cv::Mat out = mf::upsample_depth_mrf(low, s.guide, k, test_params());
  cv::Mat bilinear;
  cv::resize(low, bilinear, s.guide.size(), 0, 0, cv::INTER_LINEAR);
  // Band of +-4 pixels around the left box edge, over rows inside the box.
  const cv::Rect band(60, 40, 8, 48);
  const double e_mrf = rmse_in(out, s.depth, band);
  const double e_lin = rmse_in(bilinear, s.depth, band);
  EXPECT_LT(e_mrf, 0.05) << "step of 1 m blurred";
  EXPECT_LT(e_mrf, 0.2 * e_lin);
  // Pixels just either side of the edge keep their own surface's depth (a blurred 1 m step would be off by ~0.5 m).
  EXPECT_NEAR(out.at<float>(64, 62), s.depth.at<float>(64, 62), 0.05);
  EXPECT_NEAR(out.at<float>(64, 65), s.depth.at<float>(64, 65), 0.05);
}

TEST(Mrf, FirstOrderTermSnapsAStepToTheColourEdgeAndKeepsEnergyMonotone) {
  // A 1 m step on a colour edge that lies inside 4x4 measurement blocks: at its minimum the
  // second-difference prior alone smears it into a ramp between block centres (a ramp of width L costs
  // sum |x''| = 2S/L, the step 2S); the edge-weighted first-difference term puts it on the edge.
  const Scene s = make_scene(96, 64, 30, 70);  // box edges at x = 30 and 70: inside 4-pixel blocks
  const int k = 4;
  const cv::Mat low = observe(s.depth, k, 0.005, 8);
  mf::MrfParams second = test_params();
  mf::MrfParams mixed = second;
  mixed.first_order_weight = 20.0;  // the Middlebury-tuned values (middlebury_mrf_params)
  mixed.first_order_huber = 0.0125;
  mixed.min_edge_weight = 0.002;
  const cv::Mat out2 = mf::upsample_depth_mrf(low, s.guide, k, second);
  mf::MrfSolver solver(low, s.guide, k, mixed);
  solver.solve(mf::MrfBudget::iterations(30));
  for (int i = 0; i < 30; ++i) solver.resume(mf::MrfBudget::iterations(17));
  solver.resume(mf::MrfBudget::unlimited());
  const auto& tr = solver.trace();
  for (size_t i = 1; i < tr.size(); ++i) EXPECT_LE(tr[i].energy, tr[i - 1].energy) << "energy rose at trace entry " << i;
  EXPECT_DOUBLE_EQ(solver.energy(solver.depth()), solver.status().energy);
  const cv::Mat out1 = solver.depth();
  const cv::Rect band(26, 20, 8, 24);  // +-4 pixels around the left box edge, rows inside the box
  const double e2 = rmse_in(out2, s.depth, band), e1 = rmse_in(out1, s.depth, band);
  std::printf("step band RMSE: second order only %.4f m, with first-order term %.4f m\n", e2, e1);
  EXPECT_LT(e1, 0.01);
  EXPECT_LT(e1, 0.6 * e2);
  // Away from edges the planes stay accurate.
  EXPECT_LT(rmse_in(out1, s.depth, cv::Rect(40, 22, 24, 20)), 0.01);
}

TEST(Mrf, ZeroConfidenceIgnoresAnOutlier) {
  const Scene s = make_scene(96, 64, 200, 200);  // no box: one plane
  // An outlier of 2 sigma: inside the data term's quadratic zone, so with full confidence it pulls
  // the surface; with zero confidence it must have no effect.
  cv::Mat z = s.depth.clone();
  z.at<float>(30, 40) += 0.02f;
  cv::Mat conf(z.size(), CV_32FC1, cv::Scalar(1.0f));
  mf::MrfParams p = test_params();
  p.noise_sigma = 0.01;
  const cv::Mat with = mf::upsample_depth_mrf(z, s.guide, 1, p);
  conf.at<float>(30, 40) = 0.0f;
  const cv::Mat without = mf::upsample_depth_mrf(z, s.guide, 1, p, mf::MrfBudget::unlimited(), conf);
  const double pull_with = std::abs(with.at<float>(30, 40) - s.depth.at<float>(30, 40));
  const double pull_without = std::abs(without.at<float>(30, 40) - s.depth.at<float>(30, 40));
  EXPECT_GT(pull_with, 0.001);
  EXPECT_LT(pull_without, 0.1 * pull_with);
}

TEST(Mrf, InvalidInputsThrowNamingTheInput) {
  const Scene s = make_scene(64, 64, 10, 20);
  cv::Mat low = observe(s.depth, 2, 0.0, 6);
  EXPECT_THROW(mf::MrfSolver(low, s.guide, 3), std::invalid_argument);  // wrong size for the scale
  cv::Mat low8;
  low.convertTo(low8, CV_8U);
  EXPECT_THROW(mf::MrfSolver(low8, s.guide, 2), std::invalid_argument);
  cv::Mat all_nan(low.size(), CV_32FC1, cv::Scalar(std::numeric_limits<float>::quiet_NaN()));
  EXPECT_THROW(mf::MrfSolver(all_nan, s.guide, 2), std::invalid_argument);
  mf::MrfParams q;
  q.first_order_weight = -1.0;
  try {
    mf::MrfSolver bad(low, s.guide, 2, q);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("first_order_weight"), std::string::npos);
  }
  mf::MrfParams p;
  p.smoothness_weight = -1.0;
  try {
    mf::MrfSolver bad(low, s.guide, 2, p);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("smoothness_weight"), std::string::npos);
  }
}

namespace {

/// A slanted plane (slope 0.02 m per pixel in x, 0.01 in y) and, beyond a diagonal colour edge
/// x + y > c, the same slope raised by 0.5 m towards the camera: a depth step along an oblique colour edge.
Scene make_slanted_step_scene(int w, int h, int c) {
  Scene s;
  s.depth.create(h, w, CV_32FC1);
  s.guide.create(h, w, CV_8UC3);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const bool near = x + y > c;
      s.depth.at<float>(y, x) = 3.0f + 0.02f * x + 0.01f * y - (near ? 0.5f : 0.0f);
      s.guide.at<cv::Vec3b>(y, x) = near ? cv::Vec3b(40, 60, 200) : cv::Vec3b(180, 170, 60);
    }
  }
  return s;
}

mf::MrfParams tgv_test_params() {
  mf::MrfParams p = mf::MrfParams{};
  p.model = mf::MrfParams::Model::kAnisotropicTgv;
  p.threads = 1;
  return p;
}

}  // namespace

TEST(MrfTgv, SlantedPlaneWithAStepAlongAnObliqueColourEdge) {
  // TGV: constant slope fields are free, so the slanted plane comes back without staircasing (the
  // first differences stay at the true slope), and the anisotropic tensor keeps the 0.5 m step on the
  // oblique colour edge sharp while smoothing along it.
  const Scene s = make_slanted_step_scene(160, 128, 150);
  const int k = 8;
  const cv::Mat low = observe(s.depth, k, 0.01, 11);
  mf::MrfSolver solver(low, s.guide, k, tgv_test_params());
  solver.solve(mf::MrfBudget::iterations(3000));
  const cv::Mat out = solver.depth();
  cv::Mat bilinear;
  cv::resize(low, bilinear, s.guide.size(), 0, 0, cv::INTER_LINEAR);
  // Far side of the plane, away from the edge and the border.
  const cv::Rect far(8, 8, 48, 40);
  const double e_plane = rmse_in(out, s.depth, far);
  // Staircasing test: horizontal first differences over the interior region stay at the true slope 0.02.
  double max_dev = 0.0, sum = 0.0;
  int n = 0;
  for (int y = far.y; y < far.y + far.height; ++y) {
    for (int x = far.x; x + 1 < far.x + far.width; ++x) {
      const double d = out.at<float>(y, x + 1) - out.at<float>(y, x);
      max_dev = std::max(max_dev, std::abs(d - 0.02));
      sum += d;
      ++n;
    }
  }
  // Band of pixels within 3 pixels of the edge (x + y = 150), away from the image border.
  double band2 = 0.0, band2_lin = 0.0;
  int nb = 0;
  for (int y = 40; y < 100; ++y) {
    for (int x = 0; x < 160; ++x) {
      if (std::abs(x + y - 150) > 3) continue;
      const double e = out.at<float>(y, x) - s.depth.at<float>(y, x);
      const double el = bilinear.at<float>(y, x) - s.depth.at<float>(y, x);
      band2 += e * e;
      band2_lin += el * el;
      ++nb;
    }
  }
  const double e_band = std::sqrt(band2 / nb), e_band_lin = std::sqrt(band2_lin / nb);
  std::printf("TGV slanted step: plane RMSE %.4f m, mean slope %.4f, max slope deviation %.4f, edge band RMSE %.4f m "
              "(bilinear %.4f)\n",
              e_plane, sum / n, max_dev, e_band, e_band_lin);
  EXPECT_LT(e_plane, 0.01);
  EXPECT_NEAR(sum / n, 0.02, 0.001);
  EXPECT_LT(max_dev, 0.005) << "staircasing: first differences vary along the plane";
  EXPECT_LT(e_band, 0.05) << "0.5 m step blurred";
  EXPECT_LT(e_band, 0.3 * e_band_lin);
}

TEST(MrfTgv, PrimalDualEnergyConvergesAndSplitBudgetsGiveTheSameIterates) {
  const Scene s = make_scene(96, 64, 30, 70);
  const cv::Mat low = observe(s.depth, 4, 0.01, 12);
  mf::MrfParams p = tgv_test_params();
  p.convergence_tolerance = 0.0;
  p.cg_iterations_per_reweight = 50;
  mf::MrfSolver a(low, s.guide, 4, p);
  a.solve(mf::MrfBudget::iterations(4000));
  const auto& tr = a.trace();
  ASSERT_GE(tr.size(), 40u);
  // Converges: the energy falls far below the initialisation's and settles. Primal-dual iterates are
  // not monotone step by step; the test is that the second half of the run stays within 1e-4 (relative)
  // of the final energy and never below it by more than 1e-5 (float rounding): no oscillation.
  const double e0 = tr.front().energy, e_end = tr.back().energy;
  std::printf("TGV energy: initial %.6g, at 1/4 %.8g, at 1/2 %.8g, final %.8g\n", e0, tr[tr.size() / 4].energy,
              tr[tr.size() / 2].energy, e_end);
  EXPECT_LT(e_end, 0.5 * e0);
  for (size_t i = tr.size() / 2; i < tr.size(); ++i) {
    EXPECT_LT(std::abs(tr[i].energy - e_end), 1e-4 * e_end) << "trace entry " << i;
    EXPECT_GT(tr[i].energy, e_end * (1.0 - 1e-5)) << "trace entry " << i;
  }
  EXPECT_DOUBLE_EQ(a.energy(a.depth()), a.status().energy);
  // Anytime/resumable: the full primal-dual state is kept, so split budgets reproduce one long run.
  mf::MrfSolver b(low, s.guide, 4, p);
  b.solve(mf::MrfBudget::iterations(1234));
  b.resume(mf::MrfBudget::iterations(766));
  b.resume(mf::MrfBudget::iterations(2000));
  EXPECT_EQ(b.status().cg_iterations, 4000);
  EXPECT_EQ(cv::norm(a.depth(), b.depth(), cv::NORM_INF), 0.0);
  // And the converged result is accurate away from the box outline.
  EXPECT_LT(rmse_in(a.depth(), s.depth, cv::Rect(4, 4, 20, 56)), 0.01);
}

TEST(MrfTgv, InvalidTgvParametersThrowNamingTheField) {
  const Scene s = make_scene(64, 64, 10, 20);
  const cv::Mat low = observe(s.depth, 2, 0.0, 6);
  mf::MrfParams p = tgv_test_params();
  p.tgv_alpha0 = 0.0;
  try {
    mf::MrfSolver bad(low, s.guide, 2, p);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("tgv_alpha0"), std::string::npos) << e.what();
  }
  p = tgv_test_params();
  p.tgv_tensor_min = 0.0;
  EXPECT_THROW(mf::MrfSolver(low, s.guide, 2, p), std::invalid_argument);
}
