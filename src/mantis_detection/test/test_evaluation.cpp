#include <cmath>

#include <gtest/gtest.h>

#include "mantis_detection/evaluation.hpp"

using namespace mantis::detection;

namespace
{
Detection det(int image, double x, double score)
{
  return Detection{image, "mug", Box{x, 0.0, 10.0, 10.0}, score};
}
GroundTruth gt(int image, double x, bool difficult = false)
{
  return GroundTruth{image, "mug", Box{x, 0.0, 10.0, 10.0}, difficult};
}
}  // namespace

TEST(Evaluation, IouOfKnownBoxes)
{
  EXPECT_DOUBLE_EQ(iou(Box{0, 0, 10, 10}, Box{0, 0, 10, 10}), 1.0);
  EXPECT_DOUBLE_EQ(iou(Box{0, 0, 10, 10}, Box{5, 0, 10, 10}), 50.0 / 150.0);
  EXPECT_DOUBLE_EQ(iou(Box{0, 0, 10, 10}, Box{20, 0, 10, 10}), 0.0);
  EXPECT_DOUBLE_EQ(iou(Box{0, 0, 0, 10}, Box{0, 0, 10, 10}), 0.0);
}

// 3 ground-truth boxes, 5 detections in descending score: TP, FP (background), TP, FP (duplicate
// of the second TP), TP. Curve (P, R): (1,1/3) (1/2,1/3) (2/3,2/3) (1/2,2/3) (3/5,1).
// 11-point AP = (4*1 + 3*2/3 + 4*3/5) / 11 = 8.4/11; max F1 = 2*0.6*1/1.6 = 0.75 at score 0.5.
TEST(Evaluation, HandComputedCurveApAndF1)
{
  std::vector<GroundTruth> g = {gt(0, 0), gt(0, 100), gt(1, 0)};
  std::vector<Detection> d = {
    det(0, 1, 0.9), det(0, 50, 0.8), det(0, 101, 0.7), det(0, 99, 0.6), det(1, 0, 0.5)};
  const auto r = evaluate_class(d, g, "mug");
  ASSERT_EQ(r.curve.size(), 5u);
  const double p[] = {1.0, 0.5, 2.0 / 3.0, 0.5, 0.6};
  const double rc[] = {1.0 / 3.0, 1.0 / 3.0, 2.0 / 3.0, 2.0 / 3.0, 1.0};
  for (int i = 0; i < 5; ++i) {
    EXPECT_NEAR(r.curve[i].precision, p[i], 1e-12) << i;
    EXPECT_NEAR(r.curve[i].recall, rc[i], 1e-12) << i;
  }
  EXPECT_NEAR(r.average_precision, 8.4 / 11.0, 1e-12);
  EXPECT_NEAR(r.max_f1, 0.75, 1e-12);
  EXPECT_DOUBLE_EQ(r.max_f1_threshold, 0.5);
  EXPECT_EQ(r.true_positives, 3);
  EXPECT_EQ(r.num_ground_truth, 3);
}

TEST(Evaluation, IouMustExceedHalf)
{
  // Overlap of exactly 1/3 (shift 5 of 10) is not a match; an IoU of 0.5 exactly is not either.
  std::vector<GroundTruth> g = {GroundTruth{0, "mug", Box{0, 0, 12, 10}, false}};
  std::vector<Detection> d = {Detection{0, "mug", Box{4, 0, 12, 10}, 1.0}};  // IoU = 8*10/(160) = 0.5
  EXPECT_EQ(evaluate_class(d, g, "mug").true_positives, 0);
  d[0].box.x = 3.0;  // IoU = 90/150 = 0.6
  EXPECT_EQ(evaluate_class(d, g, "mug").true_positives, 1);
}

TEST(Evaluation, OtherClassDoesNotMatch)
{
  std::vector<GroundTruth> g = {GroundTruth{0, "cup", Box{0, 0, 10, 10}, false}};
  std::vector<Detection> d = {det(0, 0, 1.0)};
  const auto all = evaluate(d, g);
  ASSERT_EQ(all.size(), 2u);
  EXPECT_EQ(all.at("mug").true_positives, 0);
  EXPECT_DOUBLE_EQ(all.at("mug").average_precision, 0.0);
  EXPECT_EQ(all.at("cup").num_ground_truth, 1);
  EXPECT_DOUBLE_EQ(all.at("cup").average_precision, 0.0);
}

TEST(Evaluation, DifficultBoxIsIgnored)
{
  std::vector<GroundTruth> g = {gt(0, 0), gt(0, 100, true)};
  std::vector<Detection> d = {det(0, 100, 0.9), det(0, 0, 0.8)};
  const auto r = evaluate_class(d, g, "mug");
  EXPECT_EQ(r.num_ground_truth, 1);
  EXPECT_EQ(r.num_detections, 1);
  EXPECT_DOUBLE_EQ(r.average_precision, 1.0);
  EXPECT_DOUBLE_EQ(r.max_f1, 1.0);
}

TEST(Evaluation, PerfectDetectorHasApOne)
{
  std::vector<GroundTruth> g = {gt(0, 0), gt(1, 0), gt(2, 0)};
  std::vector<Detection> d = {det(0, 0, 0.3), det(1, 0, 0.2), det(2, 0, 0.1), det(3, 0, 0.05)};
  const auto r = evaluate_class(d, g, "mug");
  EXPECT_DOUBLE_EQ(r.average_precision, 1.0);
  EXPECT_DOUBLE_EQ(r.max_f1, 1.0);
  EXPECT_DOUBLE_EQ(r.max_f1_threshold, 0.1);
}

TEST(Evaluation, Interpolated11PointOnCurve)
{
  // Precision 1 up to recall 0.5, then 0.5 up to recall 1: (6*1 + 5*0.5)/11.
  std::vector<PrPoint> c = {{0.9, 1.0, 0.5}, {0.1, 0.5, 1.0}};
  EXPECT_NEAR(interpolated_ap_11(c), 8.5 / 11.0, 1e-12);
  EXPECT_DOUBLE_EQ(interpolated_ap_11({}), 0.0);
}

TEST(Evaluation, NonMaximumSuppressionGreedy)
{
  std::vector<Box> b = {{0, 0, 10, 10}, {1, 0, 10, 10}, {8, 0, 10, 10}, {50, 50, 10, 10}};
  std::vector<double> s = {0.5, 0.9, 0.4, 0.1};
  const auto kept = non_maximum_suppression(b, s, 0.5);
  // 1 (0.9) suppresses 0 (IoU 0.82); 2 overlaps 1 by 3/17 -> kept; 3 separate.
  ASSERT_EQ(kept.size(), 3u);
  EXPECT_EQ(kept[0], 1u);
  EXPECT_EQ(kept[1], 2u);
  EXPECT_EQ(kept[2], 3u);
  EXPECT_THROW(non_maximum_suppression(b, {0.1}, 0.5), std::invalid_argument);
  // Groups: 0 and 1 in one group do not suppress each other.
  const auto grouped = non_maximum_suppression(b, s, 0.5, 10, {7, 7, 8, 9});
  EXPECT_EQ(grouped, (std::vector<std::size_t>{1, 0, 2, 3}));
  EXPECT_EQ(non_maximum_suppression(b, s, 0.5, 10, {7, 8, 9, 9}), kept);
  EXPECT_THROW(non_maximum_suppression(b, s, 0.5, 10, {1}), std::invalid_argument);
}

TEST(Evaluation, BoxVotingAveragesOverlappingWindowsByScore)
{
  const std::vector<Box> b = {{0, 0, 10, 10}, {1, 0, 10, 10}, {8, 0, 10, 10}, {50, 50, 10, 10}};
  const std::vector<double> s = {0.5, 0.9, 0.4, 0.1};
  const std::vector<std::size_t> kept = {1, 2, 3};
  const auto v = vote_boxes(b, s, kept, 0.5, 1.0);
  ASSERT_EQ(v.size(), 3u);
  // Box 1 votes with box 0 (IoU 0.82, weight exp(-0.4)); box 2 (IoU 3/17) does not.
  const double w0 = std::exp(-0.4);
  EXPECT_NEAR(v[0].x, (1.0 + w0 * 0.0) / (1.0 + w0), 1e-12);
  EXPECT_NEAR(v[0].x + v[0].w, (11.0 + w0 * 10.0) / (1.0 + w0), 1e-12);
  EXPECT_NEAR(v[0].y, 0.0, 1e-12);
  EXPECT_NEAR(v[0].h, 10.0, 1e-12);
  // Boxes 2 and 3 overlap no other box by 0.5: they stay as they were.
  EXPECT_DOUBLE_EQ(v[1].x, 8.0);
  EXPECT_DOUBLE_EQ(v[1].w, 10.0);
  EXPECT_DOUBLE_EQ(v[2].x, 50.0);
  // A small scale leaves the kept box itself; a large one averages its neighbours evenly.
  EXPECT_DOUBLE_EQ(vote_boxes(b, s, {1}, 0.5, 1e-9)[0].x, 1.0);
  EXPECT_NEAR(vote_boxes(b, s, {1}, 0.5, 1e9)[0].x, 0.5, 1e-6);
  // A lower min_iou takes box 2 in as well (IoU 3/17 with box 1).
  EXPECT_NEAR(vote_boxes(b, s, {1}, 0.1, 1e9)[0].x, 3.0, 1e-6);
  EXPECT_THROW(vote_boxes(b, {0.1}, kept, 0.5, 1.0), std::invalid_argument);
  EXPECT_THROW(vote_boxes(b, s, {4}, 0.5, 1.0), std::invalid_argument);
  EXPECT_THROW(vote_boxes(b, s, kept, 0.5, 0.0), std::invalid_argument);
}

TEST(Evaluation, RejectsBadParams)
{
  EvaluationParams p;
  p.iou_threshold = 1.5;
  EXPECT_THROW(evaluate({}, {}, p), std::invalid_argument);
}
