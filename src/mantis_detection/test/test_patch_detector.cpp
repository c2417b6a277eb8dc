#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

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
    t.push_back(TrainingImage{s.image, s.depth, s.fx, s.fy, s.mugs, {}, {}});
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

/// Windows and pruned windows of `det` on `depth` as passes_pruning decides them, window by window
/// (the positions detect() visits, over the side borders too with border_overhang).
std::pair<long long, long long> expected_pruning(const PatchDetector & det, const cv::Mat & depth, double fx,
  double fy)
{
  const auto & p = det.params();
  const int overhang = static_cast<int>(p.border_overhang * p.window.width) / p.stride * p.stride;
  long long windows = 0;
  long long pruned = 0;
  for (double sc : pyramid_scales(p)) {
    const cv::Size ls(static_cast<int>(std::lround(depth.cols * sc)), static_cast<int>(std::lround(depth.rows * sc)));
    if (ls.width < p.window.width || ls.height < p.window.height) {
      break;
    }
    cv::Mat ld;
    cv::resize(depth, ld, ls, 0.0, 0.0, cv::INTER_NEAREST);
    const double sx = static_cast<double>(ls.width) / depth.cols;
    for (int y = 0; y + p.window.height <= ls.height; y += p.stride) {
      for (int x = -overhang; x + p.window.width <= ls.width + overhang; x += p.stride) {
        ++windows;
        pruned += det.passes_pruning(ld, cv::Rect(x, y, p.window.width, p.window.height), sx, fx, fy) ? 0 : 1;
      }
    }
  }
  return {windows, pruned};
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
  depth(cv::Rect(0, 70, 5, 30)).setTo(std::numeric_limits<float>::quiet_NaN());
  // Windows inside the image, and hanging over its sides (the prefilter's tables are padded).
  for (const double overhang : {0.0, 0.5, 0.3}) {
    PatchDetectorParams q = det3d_->params();
    q.border_overhang = overhang;
    const PatchDetector det = PatchDetector::with_params(*det3d_, q);
    const auto [windows, pruned] = expected_pruning(det, depth, s.fx, s.fy);
    DetectionStats st;
    det.detect(s.image, depth, s.fx, s.fy, &st);
    EXPECT_EQ(st.windows, windows) << "overhang " << overhang;
    EXPECT_EQ(st.pruned, pruned) << "overhang " << overhang;
    EXPECT_GT(pruned, 0);
    EXPECT_LT(pruned, windows);
  }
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
    q.border_overhang = 0.5;
    const PatchDetector det = PatchDetector::with_params(*det3d_, q);
    const auto [windows, pruned] = expected_pruning(det, s.depth, s.fx, s.fy);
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

TEST_F(PatchDetectorTest, SoftCascadeDropsLowPartialSumsAndKeepsTheOthersScores)
{
  // Same training as det3d_ with a cascade: the cascade changes nothing but its thresholds.
  auto p = base_params(true);
  p.cascade_stumps = {5, 15, 1000};  // the last lies past the 60 stumps: it cuts nothing
  p.cascade_keep = 0.99;
  const PatchDetector cascade = PatchDetector::train(to_training(*train_), p);
  ASSERT_EQ(cascade.dictionary().entries.size(), det3d_->dictionary().entries.size());
  ASSERT_EQ(cascade.classifier().stumps().size(), det3d_->classifier().stumps().size());
  for (std::size_t k = 0; k < cascade.classifier().stumps().size(); ++k) {
    EXPECT_EQ(cascade.classifier().stumps()[k].threshold, det3d_->classifier().stumps()[k].threshold);
  }
  EXPECT_EQ(cascade.params().cascade_stumps, (std::vector<int>{5, 15}));
  const auto & th = cascade.params().cascade_thresholds;
  ASSERT_EQ(th.size(), 2u);
  EXPECT_TRUE(std::isfinite(th[0]) && std::isfinite(th[1]));
  EXPECT_TRUE(det3d_->params().cascade_stumps.empty());

  // Every window, no suppression: the cascade's output is the plain detector's minus the windows
  // its checkpoints drop, with bit-identical scores.
  PatchDetectorParams all = cascade.params();
  all.score_threshold = -std::numeric_limits<double>::infinity();
  all.nms_iou = 0.999;
  all.max_detections = 1000000;
  all.cascade_thresholds.clear();  // with_params keeps the trained cascade whatever it is given
  const PatchDetector c_all = PatchDetector::with_params(cascade, all);
  EXPECT_EQ(c_all.params().cascade_thresholds, cascade.params().cascade_thresholds);
  const PatchDetector plain_all = PatchDetector::with_params(*det3d_, all);
  EXPECT_TRUE(plain_all.params().cascade_stumps.empty());
  long long rejected = 0;
  long long scored = 0;
  for (int i = 0; i < 4; ++i) {
    const auto & s = (*test_)[static_cast<std::size_t>(i)];
    DetectionStats sc;
    DetectionStats sp;
    const auto a = c_all.detect(s.image, s.depth, s.fx, s.fy, &sc);
    const auto b = plain_all.detect(s.image, s.depth, s.fx, s.fy, &sp);
    EXPECT_EQ(sp.cascade_rejected, 0);
    EXPECT_EQ(static_cast<long long>(b.size()), sp.scored);
    EXPECT_EQ(sc.scored, sp.scored);
    EXPECT_EQ(static_cast<long long>(a.size()), sc.scored - sc.cascade_rejected);
    std::size_t j = 0;  // both best first; a is a subsequence of b
    for (const auto & d : a) {
      while (j < b.size() && !(b[j].box.x == d.box.x && b[j].box.y == d.box.y && b[j].box.w == d.box.w)) {
        ++j;
      }
      ASSERT_LT(j, b.size()) << "a cascade detection the plain detector does not have";
      EXPECT_EQ(b[j].score, d.score);
      ++j;
    }
    EXPECT_EQ(a.front().score, b.front().score);  // the best window passes
    rejected += sc.cascade_rejected;
    scored += sc.scored;
  }
  // Most windows end at a checkpoint, and the mugs are still found.
  EXPECT_GT(static_cast<double>(rejected) / static_cast<double>(scored), 0.5);
  const double ap_plain = evaluate_on(*det3d_, *test_).average_precision;
  const double ap_cascade = evaluate_on(cascade, *test_).average_precision;
  std::printf("soft cascade: %.3f of the windows rejected, AP %.3f -> %.3f\n",
    static_cast<double>(rejected) / static_cast<double>(scored), ap_plain, ap_cascade);
  EXPECT_GT(ap_cascade, ap_plain - 0.03);

  // One checkpoint with a threshold no window passes: nothing is detected.
  std::string closed = PatchDetector::with_params(*det3d_, all).to_yaml();
  const std::string params_key = "params:\n";
  closed.insert(closed.find(params_key) + params_key.size(), "  cascade: {stumps: [5], thresholds: [1e9]}\n");
  const auto & s0 = (*test_)[0];
  DetectionStats s_closed;
  EXPECT_TRUE(PatchDetector::from_yaml(closed).detect(s0.image, s0.depth, s0.fx, s0.fy, &s_closed).empty());
  EXPECT_EQ(s_closed.cascade_rejected, s_closed.scored);

  // The model file keeps the cascade; files without one have no such field.
  const std::string text = cascade.to_yaml();
  const PatchDetector back = PatchDetector::from_yaml(text);
  EXPECT_EQ(back.params().cascade_stumps, cascade.params().cascade_stumps);
  EXPECT_EQ(back.params().cascade_thresholds, cascade.params().cascade_thresholds);
  EXPECT_EQ(det3d_->to_yaml().find("cascade"), std::string::npos);
  std::string uneven = text;
  const std::size_t at = uneven.find("thresholds: [");
  ASSERT_NE(at, std::string::npos);
  uneven.insert(at + 13, "0.5, ");
  try {
    PatchDetector::from_yaml(uneven);
    ADD_FAILURE() << "a threshold per checkpoint not checked";
  } catch (const std::invalid_argument & e) {
    EXPECT_NE(std::string(e.what()).find("params.cascade.thresholds"), std::string::npos) << e.what();
  }
  PatchDetectorParams bad = base_params(true);
  bad.cascade_stumps = {10, 10};
  EXPECT_THROW(validate(bad), std::invalid_argument);
  bad = base_params(true);
  bad.cascade_stumps = {0};
  EXPECT_THROW(validate(bad), std::invalid_argument);
  bad = base_params(true);
  bad.cascade_keep = 0.0;
  EXPECT_THROW(validate(bad), std::invalid_argument);
}

TEST_F(PatchDetectorTest, BoxVotingMovesTheBoxesNotTheScores)
{
  PatchDetectorParams q = det3d_->params();
  q.box_vote_iou = 0.4;
  q.box_vote_scale = 3.0;
  const PatchDetector voted = PatchDetector::with_params(*det3d_, q);
  // Voting comes after NMS: the same detections in the same order with the same scores; only
  // the boxes move, towards the windows scoring nearly as well around each.
  int moved = 0;
  double iou_plain = 0.0;
  double iou_voted = 0.0;
  int matched = 0;
  for (const auto & s : *test_) {
    const auto a = det3d_->detect(s.image, s.depth, s.fx, s.fy);
    const auto b = voted.detect(s.image, s.depth, s.fx, s.fy);
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
      EXPECT_EQ(a[i].score, b[i].score);
      EXPECT_GT(iou(a[i].box, b[i].box), 0.4);
      moved += iou(a[i].box, b[i].box) < 0.999 ? 1 : 0;
    }
    for (const auto & m : s.mugs) {  // the best detection of each mug, if it finds it
      for (std::size_t i = 0; i < a.size(); ++i) {
        if (iou(a[i].box, m) > 0.5) {
          iou_plain += iou(a[i].box, m);
          iou_voted += iou(b[i].box, m);
          ++matched;
          break;
        }
      }
    }
  }
  ASSERT_GT(matched, 20);
  std::printf("box voting: %d boxes moved; mean IoU with the mug of its first hit %.3f -> %.3f (%d mugs)\n", moved,
    iou_plain / matched, iou_voted / matched, matched);
  EXPECT_GT(moved, matched);
  EXPECT_GT(iou_voted / matched, iou_plain / matched);

  // The model file keeps the voting; files without it have no such field and vote nothing.
  const std::string text = voted.to_yaml();
  EXPECT_EQ(det3d_->to_yaml().find("box_vote"), std::string::npos);
  const PatchDetector back = PatchDetector::from_yaml(text);
  EXPECT_EQ(back.params().box_vote_iou, 0.4);
  EXPECT_EQ(back.params().box_vote_scale, 3.0);
  std::string no_scale = text;
  const std::size_t at = no_scale.find(", scale: 3}");
  ASSERT_NE(at, std::string::npos);
  no_scale.replace(at, 11, "}");
  try {
    PatchDetector::from_yaml(no_scale);
    ADD_FAILURE() << "box_vote without a scale loaded";
  } catch (const std::invalid_argument & e) {
    EXPECT_NE(std::string(e.what()).find("params.box_vote"), std::string::npos) << e.what();
  }
  q.box_vote_iou = 1.0;
  EXPECT_THROW(validate(q), std::invalid_argument);
  q.box_vote_iou = 0.4;
  q.box_vote_scale = 0.0;
  EXPECT_THROW(validate(q), std::invalid_argument);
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

namespace
{
/// Share of `cuts` (image part, the mug's visible box in it) whose mug `det` finds (IoU > 0.5).
double cut_off_recall(const PatchDetector & det, const std::vector<std::pair<SyntheticScene, Box>> & cuts)
{
  int found = 0;
  for (const auto & [s, visible] : cuts) {
    for (const auto & d : det.detect(s.image, s.depth, s.fx, s.fy)) {
      EXPECT_GE(d.box.x, 0.0);
      EXPECT_LE(d.box.x + d.box.w, s.image.cols + 1e-9);
      if (iou(d.box, visible) > 0.5) {
        ++found;
        break;
      }
    }
  }
  return static_cast<double>(found) / static_cast<double>(cuts.size());
}
}  // namespace

TEST(PatchDetector, WindowsHangOverTheSideBordersAndFindCutOffMugs)
{
  auto p = base_params(true);
  p.border_overhang = 0.5;
  p.truncation_copies = 2;
  TrainingReport report;
  const auto det = PatchDetector::train(to_training(make_scenes(1000, 30)), p, &report);
  EXPECT_EQ(report.positives, 60 * (1 + 2 + 2));  // 2 mugs x 30 scenes x (box, jitter, truncation copies)
  auto inside = p;
  inside.border_overhang = 0.0;
  inside.truncation_copies = 0;
  const auto det_inside = PatchDetector::with_params(det, inside);

  // Each test mug cut off by the image's left or right side: 35 % of it outside the image part.
  std::vector<std::pair<SyntheticScene, Box>> cuts;
  for (const auto & s : make_scenes(5000, 20)) {
    for (std::size_t m = 0; m < s.mugs.size(); ++m) {
      const Box & b = s.mugs[m];
      const bool left = m % 2 == 0;
      const int x0 = left ? static_cast<int>(std::lround(b.x + 0.35 * b.w)) : 0;
      const int x1 = left ? s.image.cols : static_cast<int>(std::lround(b.x + 0.65 * b.w));
      if (x1 - x0 < s.image.cols / 2) {
        continue;  // too little image left
      }
      SyntheticScene c = s;
      c.image = s.image.colRange(x0, x1).clone();
      c.depth = s.depth.colRange(x0, x1).clone();
      const Box visible{std::max(0.0, b.x - x0), b.y, std::min<double>(x1, b.x + b.w) - std::max<double>(x0, b.x), b.h};
      cuts.emplace_back(c, visible);
    }
  }
  ASSERT_GE(cuts.size(), 20u);
  const double with = cut_off_recall(det, cuts);
  const double without = cut_off_recall(det_inside, cuts);
  EXPECT_GE(with, 0.7) << "windows over the border find " << with << " of the cut-off mugs";
  EXPECT_LE(without, with - 0.3) << "windows inside the image only find " << without;
  std::printf("cut-off mugs found: %.3f with windows over the border, %.3f without (%zu cuts)\n", with, without,
    cuts.size());

  // The overhanging windows are the extra columns of window positions: 2 x (overhang / stride)
  // per row and level.
  const auto & s = cuts.front().first;
  DetectionStats a;
  DetectionStats b;
  det.detect(s.image, s.depth, s.fx, s.fy, &a);
  det_inside.detect(s.image, s.depth, s.fx, s.fy, &b);
  const int extra_columns = 2 * (static_cast<int>(0.5 * p.window.width) / p.stride);
  long long rows = 0;
  for (double sc : pyramid_scales(p)) {
    const int w = static_cast<int>(std::lround(s.image.cols * sc));
    const int h = static_cast<int>(std::lround(s.image.rows * sc));
    if (w >= p.window.width && h >= p.window.height) {
      rows += (h - p.window.height) / p.stride + 1;
    }
  }
  EXPECT_EQ(a.windows - b.windows, extra_columns * rows);

  // The overhang is stored in the model file; files without it load as inside-only.
  EXPECT_EQ(PatchDetector::from_yaml(det.to_yaml()).params().border_overhang, 0.5);
  std::string old = det.to_yaml();
  const auto at = old.find("border_overhang");
  ASSERT_NE(at, std::string::npos);
  const auto line = old.rfind('\n', at) + 1;
  old.erase(line, old.find('\n', at) - line + 1);
  EXPECT_EQ(PatchDetector::from_yaml(old).params().border_overhang, 0.0);
}

TEST(PatchDetector, RejectsBadOverhang)
{
  PatchDetectorParams p;
  p.border_overhang = 0.6;
  EXPECT_THROW(validate(p), std::invalid_argument);
  p.border_overhang = 0.0;
  p.truncation_copies = 1;
  try {
    validate(p);
    FAIL() << "truncation copies without overhang accepted";
  } catch (const std::invalid_argument & e) {
    EXPECT_NE(std::string(e.what()).find("truncation_copies"), std::string::npos) << e.what();
  }
}

namespace
{
/// Mean IoU, over the test mugs, of the best-scoring detection that overlaps the mug (IoU > 0.2;
/// 0 where none does).
double mean_localisation(const PatchDetector & det, const std::vector<SyntheticScene> & scenes)
{
  double sum = 0.0;
  int n = 0;
  for (const auto & s : scenes) {
    const auto dets = det.detect(s.image, s.depth, s.fx, s.fy);  // best first
    for (const Box & m : s.mugs) {
      double best = 0.0;
      for (const auto & d : dets) {
        if (iou(d.box, m) > 0.2) {
          best = iou(d.box, m);
          break;
        }
      }
      sum += best;
      ++n;
    }
  }
  return sum / n;
}
}  // namespace

TEST(PatchDetector, NegativesCloserToTheObjectsLocaliseBetter)
{
  const auto train = to_training(make_scenes(1000, 30));
  const auto test = make_scenes(5000, 20);
  // Over five training seeds (some draw no negative between IoU 0.3 and 0.45 at all).
  double loose = 0.0;
  double tight = 0.0;
  for (const std::uint64_t seed : {3, 4, 5, 6, 7}) {
    auto p = base_params(true);
    p.seed = seed;
    p.dictionary.seed = seed;
    loose += mean_localisation(PatchDetector::train(train, p), test) / 5.0;
    p.negative_max_iou = 0.45;
    tight += mean_localisation(PatchDetector::train(train, p), test) / 5.0;
  }
  std::printf("mean IoU of the best detection on a mug: %.3f with negatives at IoU <= 0.3, %.3f at <= 0.45\n",
    loose, tight);
  EXPECT_GT(tight, loose + 0.05);
  PatchDetectorParams bad;
  bad.negative_max_iou = 0.5;  // a negative could then be a correct detection
  EXPECT_THROW(validate(bad), std::invalid_argument);
}

namespace
{

/// Half the mugs laser-dark: the scanner got no return on their pixels (those nearer than the
/// wall behind them), and the fused depth there is the wall's, as the MRF fills such a hole from
/// around it: in depth they are not there.
std::vector<TrainingImage> with_dark_mugs(const std::vector<SyntheticScene> & scenes)
{
  auto out = to_training(scenes);
  std::size_t k = 0;
  for (auto & t : out) {
    t.depth = t.depth.clone();
    t.scanner_depth = t.depth.clone();
    for (const Box & b : t.objects) {
      if (k++ % 2 == 1) {
        continue;
      }
      const cv::Rect r = cv::Rect(cvRound(b.x), cvRound(b.y), cvRound(b.w), cvRound(b.h)) &
        cv::Rect(0, 0, t.depth.cols, t.depth.rows);
      cv::Mat d = t.depth(r);
      std::vector<float> v(d.begin<float>(), d.end<float>());
      std::sort(v.begin(), v.end());
      const cv::Mat mug = d < v.back() - 0.05f;  // the farthest pixel in the box is behind the mug
      d.setTo(v.back(), mug);
      t.scanner_depth(r).setTo(std::numeric_limits<float>::quiet_NaN(), mug);
    }
  }
  return out;
}

ClassEvaluation evaluate_on(const PatchDetector & det, const std::vector<TrainingImage> & images)
{
  std::vector<Detection> all;
  std::vector<GroundTruth> gt;
  for (std::size_t i = 0; i < images.size(); ++i) {
    for (auto x : det.detect(images[i].image, images[i].depth, images[i].scanner_depth, images[i].fx, images[i].fy)) {
      x.image_id = static_cast<int>(i);
      all.push_back(x);
    }
    for (const auto & b : images[i].objects) {
      gt.push_back(GroundTruth{static_cast<int>(i), "mug", b, false});
    }
  }
  return evaluate_class(all, gt, "mug");
}

}  // namespace

TEST_F(PatchDetectorTest, NoReturnChannelFindsLaserDarkMugs)
{
  const auto train = with_dark_mugs(*train_);
  const auto test = with_dark_mugs(*test_);
  // No depth pruning: the dark mugs' windows show the wall's depth, too far for a mug's size.
  PatchDetectorParams p = base_params(true);
  p.pruning.enabled = false;
  const PatchDetector plain = PatchDetector::train(train, p);
  p.use_no_return = true;
  const PatchDetector dark = PatchDetector::train(train, p);
  const auto entries = dark.dictionary().entries;
  EXPECT_TRUE(std::any_of(entries.begin(), entries.end(), [](const PatchEntry & e) {
      return e.channel == Channel::kNoReturn;
    }));
  const auto r_plain = evaluate_on(plain, test);
  const auto r_dark = evaluate_on(dark, test);
  std::printf("half the mugs laser-dark (their fused depth the wall behind): 3-D AP %.3f max F1 %.3f | with the "
    "no-return channel AP %.3f max F1 %.3f\n", r_plain.average_precision, r_plain.max_f1, r_dark.average_precision,
    r_dark.max_f1);
  EXPECT_GT(r_dark.average_precision, 0.8);
  EXPECT_GT(r_dark.average_precision, r_plain.average_precision + 0.1);

  // The scanner depth is needed, and its absence named, in training and detection.
  const auto & s = test[1];
  ASSERT_FALSE(s.objects.empty());
  try {
    dark.detect(s.image, s.depth, s.fx, s.fy);
    ADD_FAILURE() << "detection with the no-return channel needs the scanner depth";
  } catch (const std::invalid_argument & e) {
    EXPECT_NE(std::string(e.what()).find("scanner depth"), std::string::npos) << e.what();
  }
  auto missing = train;
  missing[2].scanner_depth = cv::Mat();
  EXPECT_THROW(PatchDetector::train(missing, p), std::invalid_argument);
  EXPECT_THROW(dark.score_window(s.image, s.depth, s.objects[0]), std::invalid_argument);
  // score_window reads the mask only around the box: on the scene moved into a larger canvas
  // the same window scores the same.
  const Box & box = s.objects[0];
  const auto moved = [](const cv::Mat & m) {
      cv::Mat out;
      cv::copyMakeBorder(m, out, 30, 10, 40, 20, cv::BORDER_REPLICATE);
      return out;
    };
  EXPECT_NEAR(dark.score_window(s.image, s.depth, box, s.scanner_depth),
    dark.score_window(moved(s.image), moved(s.depth), Box{box.x + 40, box.y + 30, box.w, box.h},
      moved(s.scanner_depth)),
    1e-9);
  p.use_depth = false;
  EXPECT_THROW(validate(p), std::invalid_argument);  // the channel belongs to the 3-D variant
  EXPECT_THROW(PatchDetector::with_params(dark, base_params(true)), std::invalid_argument);

  // One pyramid cache for detectors with and without the channel: what each gives alone.
  PyramidCache cache;
  const auto shared_plain = plain.detect(s.image, s.depth, s.scanner_depth, s.fx, s.fy, nullptr, &cache);
  const auto shared_dark = dark.detect(s.image, s.depth, s.scanner_depth, s.fx, s.fy, nullptr, &cache);
  const auto alone_dark = dark.detect(s.image, s.depth, s.scanner_depth, s.fx, s.fy);
  ASSERT_EQ(shared_dark.size(), alone_dark.size());
  for (std::size_t i = 0; i < alone_dark.size(); ++i) {
    EXPECT_EQ(shared_dark[i].score, alone_dark[i].score);
  }
  EXPECT_EQ(shared_plain.size(), plain.detect(s.image, s.depth, s.fx, s.fy).size());
  const cv::Mat other_scanner = s.scanner_depth.clone();
  EXPECT_THROW(dark.detect(s.image, s.depth, other_scanner, s.fx, s.fy, nullptr, &cache), std::invalid_argument);

  // The model file says so and loads back with the same detections; without the flag its
  // no-return patches are refused.
  const std::string text = dark.to_yaml();
  EXPECT_NE(text.find("use_no_return: true"), std::string::npos);
  EXPECT_EQ(plain.to_yaml().find("use_no_return"), std::string::npos);
  const auto back = PatchDetector::from_yaml(text).detect(s.image, s.depth, s.scanner_depth, s.fx, s.fy);
  ASSERT_EQ(back.size(), alone_dark.size());
  for (std::size_t i = 0; i < back.size(); ++i) {
    EXPECT_EQ(back[i].score, alone_dark[i].score);
  }
  const std::string flag = "use_no_return: true";
  std::string without = text;
  without.replace(without.find(flag), flag.size(), "use_no_return: false");
  try {
    PatchDetector::from_yaml(without);
    ADD_FAILURE() << "no-return patches without use_no_return";
  } catch (const std::invalid_argument & e) {
    EXPECT_NE(std::string(e.what()).find(".channel must be 0 .. 2"), std::string::npos) << e.what();
  }
}
