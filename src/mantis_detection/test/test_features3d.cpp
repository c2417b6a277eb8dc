#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>

#include <opencv2/imgproc.hpp>

#include "mantis_detection/evaluation.hpp"
#include "mantis_detection/features3d.hpp"
#include "mantis_detection/patch_detector.hpp"
#include "mantis_detection/synthetic.hpp"

using namespace mantis::detection;

namespace
{
constexpr int kSurfaceVariation = 6;
constexpr int kOrientation = 7;
constexpr int kWidth = 10;
}  // namespace

TEST(Features3d, PlaneHasNoVariationAndKnownOrientationAndSize)
{
  // Fronto-parallel wall at 2 m: normal along the optical axis, orthogonal to up (-y).
  cv::Mat depth(100, 100, CV_32F, cv::Scalar(2.0f));
  const CameraIntrinsics k{100.0, 100.0, 50.0, 50.0};
  const Box b{20, 20, 30, 40};
  const auto f = compute_features3d(depth, b, k);
  EXPECT_NEAR(f[kSurfaceVariation], 0.0, 1e-6);
  EXPECT_NEAR(f[kOrientation], 0.0, 1e-6);
  EXPECT_NEAR(f[kWidth], 30 * 2.0 / 100.0, 1e-9);
  EXPECT_NEAR(f[11], 40 * 2.0 / 100.0, 1e-9);
  EXPECT_NEAR(f[12], 1.0, 1e-12);
  EXPECT_NEAR(f[4], 2.0, 0.1);
  // A floor plane 1 m below the camera (y = 1 down): height of points at row y is 1 - Y.
  Plane floor;
  floor.normal = Eigen::Vector3d(0.0, -1.0, 0.0);
  floor.offset = 1.0;
  const auto g = compute_features3d(depth, b, k, floor, floor);
  // Rows 20..59 -> Y = (y - 50) * 2 / 100 in [-0.6, 0.18]; height = 1 - Y.
  EXPECT_NEAR(g[2], 1.0 - 0.18, 1e-6);
  EXPECT_NEAR(g[3], 1.0 + 0.6, 1e-6);
  EXPECT_NEAR(g[8], g[2], 1e-12);  // support = floor here
  EXPECT_NEAR(g[9], 1.0, 1e-12);
}

TEST(Features3d, MugHasSurfaceVariationPictureHasNot)
{
  SyntheticSceneParams p;
  p.seed = 4;
  const auto s = render_mug_scene(p);
  ASSERT_FALSE(s.mugs.empty());
  ASSERT_FALSE(s.pictures.empty());
  const CameraIntrinsics k{s.fx, s.fy, s.image.cols / 2.0, s.image.rows / 2.0};
  const auto fm = compute_features3d(s.depth, s.mugs[0], k);
  const auto fp = compute_features3d(s.depth, s.pictures[0], k);
  EXPECT_GT(fm[kSurfaceVariation], 5.0 * fp[kSurfaceVariation]);
  EXPECT_NEAR(fm[kWidth], p.mug_width, 0.06);
}

TEST(Features3d, LogisticRegressionSeparatesSyntheticSets)
{
  std::mt19937_64 rng(9);
  std::normal_distribution<double> g(0.0, 1.0);
  const int n = 400;
  Eigen::MatrixXd x(n, 3);
  std::vector<int> y(n);
  for (int i = 0; i < n; ++i) {
    y[static_cast<std::size_t>(i)] = i % 2;
    // Separable along feature 1 (margin 1), features 0 and 2 are noise on very different scales.
    x(i, 0) = 100.0 * g(rng);
    x(i, 1) = (i % 2 ? 1.0 : -1.0) * (0.5 + std::abs(g(rng)));
    x(i, 2) = 0.01 * g(rng);
  }
  LogisticRegression lr;
  lr.fit(x, y, LogisticParams{});
  int ok = 0;
  for (int i = 0; i < n; ++i) {
    ok += (lr.probability(x.row(i).transpose()) > 0.5) == (y[static_cast<std::size_t>(i)] == 1) ? 1 : 0;
  }
  EXPECT_EQ(ok, n);
  EXPECT_GT(std::abs(lr.weights()[1]), 5.0 * std::abs(lr.weights()[0]));
  EXPECT_GT(lr.weights()[1], 0.0);
  LogisticRegression again;
  again.fit(x, y, LogisticParams{});
  EXPECT_EQ(again.weights(), lr.weights());
  EXPECT_THROW(lr.fit(x, std::vector<int>(n, 2)), std::invalid_argument);
}

TEST(Features3d, SquaredInputsLearnABand)
{
  // Positives have feature 1 in a band (|x1| < 1, like a plausible metric size), negatives on both
  // sides of it; feature 0 is noise. No single threshold on x1 separates them, its square does.
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  const int n = 600;
  Eigen::MatrixXd x(n, 2);
  std::vector<int> y(n);
  for (int i = 0; i < n; ++i) {
    x(i, 0) = u(rng);
    x(i, 1) = u(rng);
    y[static_cast<std::size_t>(i)] = std::abs(x(i, 1)) < 1.0 ? 1 : 0;
  }
  auto accuracy = [&](const LogisticRegression & lr) {
      int ok = 0;
      for (int i = 0; i < n; ++i) {
        ok += (lr.probability(x.row(i).transpose()) > 0.5) == (y[static_cast<std::size_t>(i)] == 1) ? 1 : 0;
      }
      return static_cast<double>(ok) / n;
    };
  LogisticRegression linear;
  linear.fit(x, y);
  LogisticParams sq;
  sq.squared_from = 1;
  LogisticRegression band;
  band.fit(x, y, sq);
  // Linear: no better than always saying "negative" (2 / 3 of the samples).
  EXPECT_LT(accuracy(linear), 0.72);
  EXPECT_GT(accuracy(band), 0.95);
  EXPECT_EQ(band.inputs(), 2);
  EXPECT_EQ(band.squared_from(), 1);
  ASSERT_EQ(band.weights().size(), 3);
  EXPECT_LT(band.weights()[2], 0.0) << "far from the band's centre is less likely";
  // The model file keeps the squared inputs; a bad index is refused naming the field.
  const LogisticRegression back = LogisticRegression::from_yaml(band.to_yaml());
  for (int i = 0; i < 10; ++i) {
    EXPECT_NEAR(back.decision(x.row(i).transpose()), band.decision(x.row(i).transpose()), 1e-12);
  }
  std::string text = band.to_yaml();
  text.replace(text.find("squared_from: 1"), 15, "squared_from: 2");
  try {
    LogisticRegression::from_yaml(text);
    ADD_FAILURE() << "squared_from past the inputs must be refused";
  } catch (const std::invalid_argument & e) {
    EXPECT_NE(std::string(e.what()).find("squared_from"), std::string::npos) << e.what();
  }
  // A refused fit leaves the model as it was.
  sq.squared_from = 2;
  EXPECT_THROW(band.fit(x, y, sq), std::invalid_argument);
  LogisticRegression kept = band;
  sq.squared_from = -1;
  EXPECT_THROW(kept.fit(x, std::vector<int>(n, 2), sq), std::invalid_argument);
  EXPECT_EQ(kept.squared_from(), 1);
  EXPECT_NEAR(kept.decision(x.row(0).transpose()), band.decision(x.row(0).transpose()), 1e-12);
  EXPECT_THROW(band.decision(Eigen::VectorXd::Zero(3)), std::invalid_argument);
}

namespace
{
struct Candidates
{
  std::vector<Detection> dets;   // 2-D detections
  std::vector<Eigen::VectorXd> f3d;
  std::vector<int> labels;
  std::vector<GroundTruth> gt;
};

Candidates collect(const PatchDetector & det, std::uint64_t first_seed, int n)
{
  Candidates c;
  for (int i = 0; i < n; ++i) {
    SyntheticSceneParams p;
    p.seed = first_seed + static_cast<std::uint64_t>(i);
    p.num_cans = 2;
    const auto s = render_mug_scene(p);
    const CameraIntrinsics k{s.fx, s.fy, s.image.cols / 2.0, s.image.rows / 2.0};
    for (auto d : det.detect(s.image, cv::Mat(), s.fx, s.fy)) {
      d.image_id = i;
      double best = 0.0;
      for (const auto & m : s.mugs) {
        best = std::max(best, iou(d.box, m));
      }
      c.dets.push_back(d);
      c.f3d.push_back(compute_features3d(s.depth, d.box, k));
      c.labels.push_back(best > 0.5 ? 1 : 0);
    }
    for (const auto & m : s.mugs) {
      c.gt.push_back(GroundTruth{i, "mug", m, false});
    }
  }
  return c;
}

ClassEvaluation eval_with_scores(const Candidates & c, const std::vector<double> & scores)
{
  std::vector<Detection> d = c.dets;
  for (std::size_t i = 0; i < d.size(); ++i) {
    d[i].score = scores[i];
  }
  return evaluate_class(d, c.gt, "mug");
}
}  // namespace

TEST(Features3d, CombinationBeatsEitherPartOnMugsVersusPictures)
{
  std::vector<TrainingImage> train;
  for (int i = 0; i < 20; ++i) {
    SyntheticSceneParams p;
    p.seed = 1000 + static_cast<std::uint64_t>(i);
    const auto s = render_mug_scene(p);
    train.push_back(TrainingImage{s.image, cv::Mat(), s.fx, s.fy, s.mugs, {}, {}});
  }
  PatchDetectorParams dp;
  dp.use_depth = false;
  dp.dictionary.num_patches = 40;
  dp.boost.rounds = 40;
  dp.seed = 3;
  // Candidates: the 2-D detector's top windows whatever their score, so that the pictures and the
  // cans (3-D distractors) are among them.
  auto all = dp;
  all.score_threshold = -std::numeric_limits<double>::infinity();
  all.max_detections = 40;
  const auto det2d = PatchDetector::with_params(PatchDetector::train(train, dp), all);
  const Candidates fit = collect(det2d, 3000, 20);
  const Candidates test = collect(det2d, 7000, 20);

  Eigen::MatrixXd x3(static_cast<Eigen::Index>(fit.dets.size()), kNumFeatures3d);
  Eigen::MatrixXd xc(static_cast<Eigen::Index>(fit.dets.size()), kNumFeatures3d + 1);
  for (std::size_t i = 0; i < fit.dets.size(); ++i) {
    x3.row(static_cast<Eigen::Index>(i)) = fit.f3d[i].transpose();
    xc.row(static_cast<Eigen::Index>(i)) = combine_features(fit.dets[i].score, fit.f3d[i]).transpose();
  }
  LogisticRegression only3d;
  only3d.fit(x3, fit.labels);
  LogisticRegression combined;
  combined.fit(xc, fit.labels);

  std::vector<double> s2;
  std::vector<double> s3;
  std::vector<double> sc;
  for (std::size_t i = 0; i < test.dets.size(); ++i) {
    s2.push_back(test.dets[i].score);
    s3.push_back(only3d.decision(test.f3d[i]));
    sc.push_back(combined.decision(combine_features(test.dets[i].score, test.f3d[i])));
  }
  const auto r2 = eval_with_scores(test, s2);
  const auto r3 = eval_with_scores(test, s3);
  const auto rc = eval_with_scores(test, sc);
  std::printf("rescoring 2-D candidates on 20 held-out scenes with mugs, pictures and cans: AP / max F1: 2-D %.3f / %.3f, "
    "3-D features %.3f / %.3f, combined %.3f / %.3f\n", r2.average_precision, r2.max_f1,
    r3.average_precision, r3.max_f1, rc.average_precision, rc.max_f1);
  EXPECT_GT(rc.average_precision, r2.average_precision + 0.1);
  EXPECT_GT(rc.max_f1, r2.max_f1 + 0.1);
  EXPECT_GE(rc.average_precision, r3.average_precision);
  EXPECT_GT(rc.max_f1, r3.max_f1);
}

TEST(Features3d, ReturnFeaturesMeasureMissingLaserInAndAroundTheWindow)
{
  // A dark object: no laser return on a 20 x 20 block of an otherwise measured surface; zero depth
  // counts as no return too.
  cv::Mat scan(100, 100, CV_32FC1, cv::Scalar(1.0f));
  scan(cv::Rect(40, 40, 20, 20)).setTo(std::numeric_limits<float>::quiet_NaN());
  scan.at<float>(99, 99) = 0.0f;
  ASSERT_EQ(return_feature_names().size(), static_cast<std::size_t>(kNumReturnFeatures));
  EXPECT_STREQ(return_feature_names()[0], "no_return_window");

  // On the block: no return inside, returns all around.
  Eigen::VectorXd on = compute_return_features(scan, Box{40, 40, 20, 20});
  ASSERT_EQ(on.size(), kNumReturnFeatures);
  EXPECT_DOUBLE_EQ(on[0], 1.0);  // window
  EXPECT_DOUBLE_EQ(on[1], 1.0);  // centre
  EXPECT_DOUBLE_EQ(on[2], 0.0);  // left band, x 30..40
  EXPECT_DOUBLE_EQ(on[3], 0.0);  // right band, x 60..70
  EXPECT_DOUBLE_EQ(on[4], 0.0);  // above
  EXPECT_DOUBLE_EQ(on[5], 0.0);  // below

  // Half on the block (x 30..50): half the window, half its centre (x 35..45), the right band
  // (x 50..60) wholly on it; the bands above and below (y 30..40, 60..70) off it.
  Eigen::VectorXd half = compute_return_features(scan, Box{30, 40, 20, 20});
  EXPECT_DOUBLE_EQ(half[0], 0.5);
  EXPECT_DOUBLE_EQ(half[1], 0.5);
  EXPECT_DOUBLE_EQ(half[2], 0.0);
  EXPECT_DOUBLE_EQ(half[3], 1.0);
  EXPECT_DOUBLE_EQ(half[4], 0.0);
  EXPECT_DOUBLE_EQ(half[5], 0.0);

  // At the image corner the left band and the band above lie outside: they take the window's
  // fraction (1 of 100 pixels at the other corner).
  Eigen::VectorXd corner = compute_return_features(scan, Box{90, 90, 10, 10});
  EXPECT_DOUBLE_EQ(corner[0], 0.01);
  EXPECT_DOUBLE_EQ(corner[3], 0.01);  // right band outside
  EXPECT_DOUBLE_EQ(corner[5], 0.01);  // below outside
  EXPECT_DOUBLE_EQ(corner[2], 0.0);   // left band x 85..90 measured

  // A window wholly outside the image gives zeros; a depth of the wrong type is refused.
  EXPECT_TRUE(compute_return_features(scan, Box{200, 200, 10, 10}).isZero());
  EXPECT_THROW(compute_return_features(cv::Mat(10, 10, CV_16UC1), Box{0, 0, 5, 5}), std::invalid_argument);
}

TEST(Features3d, BoxOnPartOfANoReturnRegionGrowsTowardsIt)
{
  // A laser-dark object 30 x 20 pixels at (40, 40).
  cv::Mat scan(100, 100, CV_32FC1, cv::Scalar(1.0f));
  scan(cv::Rect(40, 40, 30, 20)).setTo(std::numeric_limits<float>::quiet_NaN());
  // A box on its left half: the region within the box grown by 35 % (x 34..60) is 20 x 20 at
  // (40, 40); the box moves halfway to it.
  const Box part = refine_box_from_returns(scan, Box{40, 40, 15, 20});
  EXPECT_DOUBLE_EQ(part.x, 40.0);
  EXPECT_DOUBLE_EQ(part.y, 40.0);
  EXPECT_DOUBLE_EQ(part.w, 17.5);
  EXPECT_DOUBLE_EQ(part.h, 20.0);
  // On the whole object it stays where it is.
  const Box whole = refine_box_from_returns(scan, Box{40, 40, 30, 20});
  EXPECT_DOUBLE_EQ(whole.x, 40.0);
  EXPECT_DOUBLE_EQ(whole.w, 30.0);
  // No region under the box, or one of at most a fifth of its area: unchanged.
  const Box away = refine_box_from_returns(scan, Box{0, 0, 20, 20});
  EXPECT_DOUBLE_EQ(away.x, 0.0);
  EXPECT_DOUBLE_EQ(away.w, 20.0);
  cv::Mat speck(100, 100, CV_32FC1, cv::Scalar(1.0f));
  speck(cv::Rect(50, 50, 4, 4)).setTo(0.0f);  // zero depth = no return too; 16 <= 0.2 x 400
  const Box small = refine_box_from_returns(speck, Box{45, 45, 20, 20});
  EXPECT_DOUBLE_EQ(small.x, 45.0);
  EXPECT_DOUBLE_EQ(small.w, 20.0);
  speck(cv::Rect(50, 50, 8, 8)).setTo(0.0f);  // 64 < 80: still too small
  EXPECT_DOUBLE_EQ(refine_box_from_returns(speck, Box{45, 45, 20, 20}).w, 20.0);
  speck(cv::Rect(50, 50, 10, 10)).setTo(0.0f);  // large enough, but IoU 100 / 400 <= 0.3
  EXPECT_DOUBLE_EQ(refine_box_from_returns(speck, Box{45, 45, 20, 20}).w, 20.0);
  speck(cv::Rect(50, 50, 12, 12)).setTo(0.0f);  // IoU 144 / 400
  const Box enough = refine_box_from_returns(speck, Box{45, 45, 20, 20});
  EXPECT_DOUBLE_EQ(enough.x, 47.5);
  EXPECT_DOUBLE_EQ(enough.w, 16.0);
  EXPECT_THROW(refine_box_from_returns(cv::Mat(10, 10, CV_8UC1), Box{0, 0, 5, 5}), std::invalid_argument);
}
