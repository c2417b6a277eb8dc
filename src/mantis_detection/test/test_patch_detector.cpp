#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>

#include <opencv2/imgproc.hpp>

#include "mantis_detection/evaluation.hpp"
#include "mantis_detection/patch_detector.hpp"
#include "mantis_detection/synthetic.hpp"

using namespace mantis::detection;

namespace
{
std::vector<SyntheticScene> make_scenes(std::uint64_t first_seed, int n)
{
  std::vector<SyntheticScene> s;
  for (int i = 0; i < n; ++i) {
    SyntheticSceneParams p;
    p.seed = first_seed + static_cast<std::uint64_t>(i);
    s.push_back(render_mug_scene(p));
  }
  return s;
}

std::vector<TrainingImage> to_training(const std::vector<SyntheticScene> & scenes)
{
  std::vector<TrainingImage> t;
  for (const auto & s : scenes) {
    t.push_back(TrainingImage{s.image, s.depth, s.fx, s.fy, s.mugs, {}});
  }
  return t;
}

PatchDetectorParams base_params(bool use_depth)
{
  PatchDetectorParams p;
  p.use_depth = use_depth;
  p.dictionary.num_patches = 60;
  p.boost.rounds = 60;
  p.seed = 3;
  return p;
}

ClassEvaluation evaluate_on(const PatchDetector & det, const std::vector<SyntheticScene> & scenes)
{
  std::vector<Detection> all;
  std::vector<GroundTruth> gt;
  for (std::size_t i = 0; i < scenes.size(); ++i) {
    auto d = det.detect(scenes[i].image, scenes[i].depth, scenes[i].fx, scenes[i].fy);
    for (auto & x : d) {
      x.image_id = static_cast<int>(i);
      all.push_back(x);
    }
    for (const auto & b : scenes[i].mugs) {
      gt.push_back(GroundTruth{static_cast<int>(i), "mug", b, false});
    }
  }
  return evaluate_class(all, gt, "mug");
}

class PatchDetectorTest : public ::testing::Test
{
protected:
  static void SetUpTestSuite()
  {
    train_ = std::make_unique<std::vector<SyntheticScene>>(make_scenes(1000, 30));
    test_ = std::make_unique<std::vector<SyntheticScene>>(make_scenes(5000, 20));
    det2d_ = std::make_unique<PatchDetector>(
      PatchDetector::train(to_training(*train_), base_params(false), &report2d_));
    det3d_ = std::make_unique<PatchDetector>(
      PatchDetector::train(to_training(*train_), base_params(true), &report3d_));
  }
  static void TearDownTestSuite()
  {
    train_.reset();
    test_.reset();
    det2d_.reset();
    det3d_.reset();
  }
  static std::unique_ptr<std::vector<SyntheticScene>> train_;
  static std::unique_ptr<std::vector<SyntheticScene>> test_;
  static std::unique_ptr<PatchDetector> det2d_;
  static std::unique_ptr<PatchDetector> det3d_;
  static TrainingReport report2d_;
  static TrainingReport report3d_;
};
std::unique_ptr<std::vector<SyntheticScene>> PatchDetectorTest::train_;
std::unique_ptr<std::vector<SyntheticScene>> PatchDetectorTest::test_;
std::unique_ptr<PatchDetector> PatchDetectorTest::det2d_;
std::unique_ptr<PatchDetector> PatchDetectorTest::det3d_;
TrainingReport PatchDetectorTest::report2d_;
TrainingReport PatchDetectorTest::report3d_;
}  // namespace

TEST_F(PatchDetectorTest, TrainingTrimsDictionaryAndMinesHardNegatives)
{
  for (const auto * r : {&report2d_, &report3d_}) {
    EXPECT_EQ(r->positives, 60 * 3);  // 30 scenes x 2 mugs x (1 + 2 jitter copies)
    EXPECT_GT(r->negatives, 0);
    EXPECT_GT(r->hard_negatives, 0);
    EXPECT_EQ(r->initial_patches, 60);
    EXPECT_LT(r->final_patches, r->initial_patches);
    EXPECT_GT(r->final_patches, 0);
  }
  bool has_depth = false;
  for (const auto & e : det3d_->dictionary().entries) {
    has_depth = has_depth || e.channel == Channel::kDepth;
  }
  EXPECT_TRUE(has_depth);
  for (const auto & e : det2d_->dictionary().entries) {
    EXPECT_NE(e.channel, Channel::kDepth);
  }
}

TEST_F(PatchDetectorTest, ThreeDimensionalDetectorRejectsPicturesOfMugs)
{
  const auto r2 = evaluate_on(*det2d_, *test_);
  const auto r3 = evaluate_on(*det3d_, *test_);
  std::size_t mugs = 0;
  std::size_t pictures = 0;
  for (const auto & s : *test_) {
    mugs += s.mugs.size();
    pictures += s.pictures.size();
  }
  std::printf("held-out synthetic set (%zu scenes, %zu mugs, %zu pictures): "
    "2-D AP %.3f max F1 %.3f | 3-D AP %.3f max F1 %.3f\n", test_->size(), mugs, pictures,
    r2.average_precision, r2.max_f1, r3.average_precision, r3.max_f1);
  RecordProperty("ap_2d", std::to_string(r2.average_precision));
  RecordProperty("ap_3d", std::to_string(r3.average_precision));
  EXPECT_GT(r3.average_precision, 0.8);
  EXPECT_GT(r3.average_precision, r2.average_precision + 0.15);
  EXPECT_GT(r3.max_f1, r2.max_f1);
  // The 2-D detector does find the mugs: it fails on the pictures, not on appearance.
  EXPECT_GT(r2.curve.empty() ? 0.0 : r2.curve.back().recall, 0.8);
}

TEST_F(PatchDetectorTest, PicturesScoreLowerWithDepth)
{
  // Mean score margin between real mugs and pictures: clear with depth, absent without.
  double m2 = 0.0;
  double m3 = 0.0;
  int n = 0;
  for (const auto & s : *test_) {
    for (std::size_t k = 0; k < std::min(s.mugs.size(), s.pictures.size()); ++k) {
      m2 += det2d_->score_window(s.image, s.depth, s.mugs[k]) -
        det2d_->score_window(s.image, s.depth, s.pictures[k]);
      m3 += det3d_->score_window(s.image, s.depth, s.mugs[k]) -
        det3d_->score_window(s.image, s.depth, s.pictures[k]);
      ++n;
    }
  }
  ASSERT_GT(n, 0);
  EXPECT_GT(m3 / n, m2 / n + 1.0);
}

TEST_F(PatchDetectorTest, DepthPruningUsesMetricSize)
{
  // A mug box passes; the same pixel box on the wall (2 m) is twice too wide and is pruned.
  const auto & s = (*test_)[0];
  ASSERT_FALSE(s.mugs.empty());
  const Box & b = s.mugs[0];
  const cv::Rect r(static_cast<int>(b.x), static_cast<int>(b.y), static_cast<int>(b.w), static_cast<int>(b.h));
  EXPECT_TRUE(det3d_->passes_pruning(s.depth, r, 1.0, s.fx, s.fy));
  cv::Mat wall(s.depth.size(), CV_32F, cv::Scalar(2.0f));
  EXPECT_FALSE(det3d_->passes_pruning(wall, r, 1.0, s.fx, s.fy));
  cv::Mat missing(s.depth.size(), CV_32F, cv::Scalar(std::numeric_limits<float>::quiet_NaN()));
  EXPECT_FALSE(det3d_->passes_pruning(missing, r, 1.0, s.fx, s.fy));
  DetectionStats st;
  det3d_->detect(s.image, s.depth, s.fx, s.fy, &st);
  EXPECT_GT(st.pruned, st.windows / 2);
  EXPECT_EQ(st.pruned + st.scored, st.windows);
  // The vision-only detector prunes nothing.
  EXPECT_TRUE(det2d_->passes_pruning(wall, r, 1.0, s.fx, s.fy));
}

TEST_F(PatchDetectorTest, DetectPrunesExactlyTheWindowsThatFailPassesPruning)
{
  // detect() rejects most windows through a per-level prefilter (valid-sample counts, depth
  // range); it must prune exactly the windows passes_pruning rejects, holes in the depth included.
  const auto & s = (*test_)[0];
  cv::Mat depth = s.depth.clone();
  depth(cv::Rect(10, 10, 40, 30)).setTo(std::numeric_limits<float>::quiet_NaN());
  depth(cv::Rect(90, 60, 7, 9)).setTo(std::numeric_limits<float>::quiet_NaN());
  const auto & p = det3d_->params();
  long long expected_windows = 0;
  long long expected_pruned = 0;
  for (double sc : pyramid_scales(p)) {
    const cv::Size ls(static_cast<int>(std::lround(depth.cols * sc)), static_cast<int>(std::lround(depth.rows * sc)));
    if (ls.width < p.window.width || ls.height < p.window.height) {
      break;
    }
    cv::Mat ld;
    cv::resize(depth, ld, ls, 0.0, 0.0, cv::INTER_NEAREST);
    const double sx = static_cast<double>(ls.width) / depth.cols;
    for (int y = 0; y + p.window.height <= ls.height; y += p.stride) {
      for (int x = 0; x + p.window.width <= ls.width; x += p.stride) {
        ++expected_windows;
        expected_pruned += det3d_->passes_pruning(ld, cv::Rect(x, y, p.window.width, p.window.height), sx, s.fx,
          s.fy) ? 0 : 1;
      }
    }
  }
  DetectionStats st;
  det3d_->detect(s.image, depth, s.fx, s.fy, &st);
  EXPECT_EQ(st.windows, expected_windows);
  EXPECT_EQ(st.pruned, expected_pruned);
  EXPECT_GT(expected_pruned, 0);
  EXPECT_LT(expected_pruned, expected_windows);
}

TEST_F(PatchDetectorTest, PrefilterDecidesAsPassesPruningForAnySizeRange)
{
  // The prefilter decides the metric-size test from counts of samples under / above the size
  // range's depth limits; with ranges that cut through the scene's depths (and a narrow surface
  // band) it must still prune exactly the windows passes_pruning rejects.
  const auto & s = (*test_)[1];
  struct Range
  {
    double min_w, max_w, min_h, max_h, band;
  };
  for (const Range r : {Range{0.06, 0.09, 0.05, 0.12, 0.15}, Range{0.10, 0.14, 0.10, 0.14, 0.03},
      Range{0.02, 0.05, 0.02, 0.05, 0.15}, Range{0.08, 0.081, 0.0, 1.0, 0.5}})
  {
    PatchDetectorParams q = det3d_->params();
    q.pruning.min_width = r.min_w;
    q.pruning.max_width = r.max_w;
    q.pruning.min_height = r.min_h;
    q.pruning.max_height = r.max_h;
    q.pruning.surface_band = r.band;
    const PatchDetector det = PatchDetector::with_params(*det3d_, q);
    long long windows = 0;
    long long pruned = 0;
    for (double sc : pyramid_scales(q)) {
      const cv::Size ls(static_cast<int>(std::lround(s.depth.cols * sc)), static_cast<int>(std::lround(s.depth.rows * sc)));
      if (ls.width < q.window.width || ls.height < q.window.height) {
        break;
      }
      cv::Mat ld;
      cv::resize(s.depth, ld, ls, 0.0, 0.0, cv::INTER_NEAREST);
      const double sx = static_cast<double>(ls.width) / s.depth.cols;
      for (int y = 0; y + q.window.height <= ls.height; y += q.stride) {
        for (int x = 0; x + q.window.width <= ls.width; x += q.stride) {
          ++windows;
          pruned += det.passes_pruning(ld, cv::Rect(x, y, q.window.width, q.window.height), sx, s.fx, s.fy) ? 0 : 1;
        }
      }
    }
    DetectionStats st;
    det.detect(s.image, s.depth, s.fx, s.fy, &st);
    EXPECT_EQ(st.windows, windows) << "width " << r.min_w << ".." << r.max_w;
    EXPECT_EQ(st.pruned, pruned) << "width " << r.min_w << ".." << r.max_w;
    EXPECT_GT(pruned, 0);
  }
}

TEST(PyramidScales, LevelsLieOnTheStepGridAndCoverTheRange)
{
  PatchDetectorParams p;
  p.max_scale = 1.0;
  p.min_scale = 0.7;
  p.scale_step = 1.15;
  // 1.15^-k within half a step of [0.7, 1]: k = 0 .. 3 (1.15^-3 = 0.658 > 0.7 / sqrt(1.15) = 0.653).
  std::vector<double> s = pyramid_scales(p);
  ASSERT_EQ(s.size(), 4u);
  for (std::size_t k = 0; k < s.size(); ++k) {
    EXPECT_DOUBLE_EQ(s[k], std::pow(1.15, -static_cast<double>(k)));
  }
  // A range between grid points: 0.62 .. 0.26 with step 1.26 -> 1.26^-2 (0.630) .. 1.26^-6 (0.250).
  p.max_scale = 0.62;
  p.min_scale = 0.26;
  p.scale_step = 1.26;
  s = pyramid_scales(p);
  ASSERT_EQ(s.size(), 5u);
  EXPECT_DOUBLE_EQ(s.front(), std::pow(1.26, -2.0));
  EXPECT_DOUBLE_EQ(s.back(), std::pow(1.26, -6.0));
  // Every scale of the range is within half a step of a level.
  for (double x = p.min_scale; x <= p.max_scale; x *= 1.01) {
    double nearest = 1e9;
    for (double v : s) {
      nearest = std::min(nearest, std::abs(std::log(x / v)));
    }
    EXPECT_LE(nearest, 0.5 * std::log(p.scale_step) + 1e-9) << x;
  }
  // A range narrower than a step still gets its nearest level.
  p.max_scale = 0.5;
  p.min_scale = 0.5;
  s = pyramid_scales(p);
  ASSERT_EQ(s.size(), 1u);
  EXPECT_NEAR(std::log(s[0] / 0.5), 0.0, 0.5 * std::log(1.26));
}

TEST_F(PatchDetectorTest, SharedPyramidGivesTheSameDetectionsAndRefusesAnotherImage)
{
  // Two detectors with one step (the second with a narrower scale range, so its levels are a
  // subset) on one cache: the second reuses the first's levels, preparations and depth medians;
  // the detections must be those of separate runs.
  const auto & s = (*test_)[2];
  PatchDetectorParams q = det3d_->params();
  q.min_scale = q.max_scale / q.scale_step;
  const PatchDetector narrow = PatchDetector::with_params(*det3d_, q);
  const auto alone_a = det3d_->detect(s.image, s.depth, s.fx, s.fy);
  const auto alone_b = narrow.detect(s.image, s.depth, s.fx, s.fy);
  const auto alone_2d = det2d_->detect(s.image, s.depth, s.fx, s.fy);
  ASSERT_FALSE(alone_a.empty());
  ASSERT_FALSE(alone_b.empty());
  PyramidCache cache;
  const auto shared_a = det3d_->detect(s.image, s.depth, s.fx, s.fy, nullptr, &cache);
  const auto shared_b = narrow.detect(s.image, s.depth, s.fx, s.fy, nullptr, &cache);
  const auto shared_2d = det2d_->detect(s.image, s.depth, s.fx, s.fy, nullptr, &cache);
  auto same = [](const std::vector<Detection> & x, const std::vector<Detection> & y) {
      if (x.size() != y.size()) {
        return false;
      }
      for (std::size_t i = 0; i < x.size(); ++i) {
        if (x[i].score != y[i].score || x[i].box.x != y[i].box.x || x[i].box.y != y[i].box.y ||
          x[i].box.w != y[i].box.w || x[i].box.h != y[i].box.h)
        {
          return false;
        }
      }
      return true;
    };
  EXPECT_TRUE(same(alone_a, shared_a));
  EXPECT_TRUE(same(alone_b, shared_b));
  EXPECT_TRUE(same(alone_2d, shared_2d));
  // The cache belongs to one image.
  const auto & other = (*test_)[3];
  try {
    det3d_->detect(other.image, other.depth, other.fx, other.fy, nullptr, &cache);
    FAIL() << "a cache of another image was accepted";
  } catch (const std::invalid_argument & e) {
    EXPECT_NE(std::string(e.what()).find("PyramidCache"), std::string::npos) << e.what();
  }
}

TEST_F(PatchDetectorTest, ModelRoundTripsThroughYaml)
{
  const auto & s = (*test_)[1];
  for (const auto * det : {det2d_.get(), det3d_.get()}) {
    const PatchDetector back = PatchDetector::from_yaml(det->to_yaml());
    EXPECT_EQ(back.dictionary().entries.size(), det->dictionary().entries.size());
    const auto a = det->detect(s.image, s.depth, s.fx, s.fy);
    const auto b = back.detect(s.image, s.depth, s.fx, s.fy);
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
      EXPECT_EQ(a[i].score, b[i].score);
      EXPECT_EQ(a[i].box.x, b[i].box.x);
    }
  }
  EXPECT_THROW(PatchDetector::from_yaml("format: other"), std::invalid_argument);
}

TEST(PatchDetector, TrainingIsDeterministic)
{
  const auto scenes = make_scenes(9000, 6);
  auto p = base_params(true);
  p.dictionary.num_patches = 20;
  p.boost.rounds = 15;
  const auto a = PatchDetector::train(to_training(scenes), p);
  const auto b = PatchDetector::train(to_training(scenes), p);
  const auto da = a.detect(scenes[0].image, scenes[0].depth, scenes[0].fx, scenes[0].fy);
  const auto db = b.detect(scenes[0].image, scenes[0].depth, scenes[0].fx, scenes[0].fy);
  ASSERT_EQ(da.size(), db.size());
  for (std::size_t i = 0; i < da.size(); ++i) {
    EXPECT_EQ(da[i].score, db[i].score);
    EXPECT_EQ(da[i].box.x, db[i].box.x);
  }
}

TEST(PatchDetector, RejectsBadInput)
{
  PatchDetectorParams p;
  p.stride = 0;
  EXPECT_THROW(validate(p), std::invalid_argument);
  EXPECT_THROW(PatchDetector::train({}, PatchDetectorParams{}), std::invalid_argument);
  const auto scenes = make_scenes(42, 1);
  auto t = to_training(scenes);
  t[0].depth = cv::Mat();
  EXPECT_THROW(PatchDetector::train(t, base_params(true)), std::invalid_argument);
  PatchDetector untrained;
  EXPECT_THROW(untrained.detect(scenes[0].image, scenes[0].depth, 1.0, 1.0), std::invalid_argument);
}
