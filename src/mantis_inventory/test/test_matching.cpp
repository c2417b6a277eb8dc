// Copyright 2026 Mantis developers. Apache-2.0.
// Matching detections to ground truth per scan and the survey table, on hand-made cases.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "mantis_inventory/matching.hpp"

namespace
{
using namespace mantis_inventory;

TruthObject truth(const std::string & id, const std::string & cls, Box b, bool counted = true)
{
  TruthObject t;
  t.object_id = id;
  t.class_name = cls;
  t.box = b;
  t.counted = counted;
  return t;
}

DetectedObject det(const std::string & cls, Box b, double p)
{
  DetectedObject d;
  d.class_name = cls;
  d.box = b;
  d.probability = p;
  return d;
}

TEST(Iou, OverlapOfShiftedBoxes)
{
  EXPECT_DOUBLE_EQ(iou({0, 0, 10, 10}, {0, 0, 10, 10}), 1.0);
  EXPECT_DOUBLE_EQ(iou({0, 0, 10, 10}, {1, 0, 10, 10}), 90.0 / 110.0);
  EXPECT_DOUBLE_EQ(iou({0, 0, 10, 10}, {20, 0, 10, 10}), 0.0);
  EXPECT_DOUBLE_EQ(iou({0, 0, 0, 10}, {0, 0, 10, 10}), 0.0);
}

// Ground truth: mugs A, B (counted), D (not counted), cup C.
std::vector<TruthObject> scene_truth()
{
  return {truth("A", "mug", {0, 0, 10, 10}), truth("B", "mug", {100, 100, 10, 10}),
    truth("C", "cup", {200, 200, 20, 20}), truth("D", "mug", {300, 300, 10, 10}, false)};
}

std::vector<DetectedObject> scene_detections()
{
  return {
    det("mug", {0, 0, 10, 10}, 0.9),       // 0: hit A
    det("mug", {1, 0, 10, 10}, 0.8),       // 1: A again (IoU 0.82): duplicate
    det("mug", {200, 200, 20, 20}, 0.7),   // 2: on the cup, wrong class: false positive
    det("cup", {202, 200, 20, 20}, 0.6),   // 3: hit C (IoU 0.82)
    det("mug", {300, 300, 10, 10}, 0.5),   // 4: on the uncounted mug: ignored
    det("mug", {104, 100, 10, 10}, 0.95),  // 5: IoU 0.43 with B: false positive
  };
}

TEST(MatchScan, HitsDuplicatesFalsePositivesAndIgnoredObjects)
{
  const auto t = scene_truth();
  const auto d = scene_detections();
  const ScanMatch m = match_scan(d, t);
  ASSERT_EQ(m.detections.size(), 6u);
  EXPECT_EQ(m.detections[0].outcome, Outcome::kHit);
  EXPECT_EQ(m.detections[0].truth, 0);
  EXPECT_EQ(m.detections[1].outcome, Outcome::kDuplicate);
  EXPECT_EQ(m.detections[1].truth, 0);
  EXPECT_EQ(m.detections[2].outcome, Outcome::kFalsePositive);
  EXPECT_EQ(m.detections[2].truth, -1);
  EXPECT_EQ(m.detections[3].outcome, Outcome::kHit);
  EXPECT_EQ(m.detections[3].truth, 2);
  EXPECT_NEAR(m.detections[3].iou, 360.0 / 440.0, 1e-12);
  EXPECT_EQ(m.detections[4].outcome, Outcome::kIgnored);
  EXPECT_EQ(m.detections[5].outcome, Outcome::kFalsePositive);
  EXPECT_EQ(m.truth_found_by, (std::vector<int>{0, -1, 3, -1}));
}

TEST(MatchScan, MoreProbableDetectionTakesTheObjectFirst)
{
  const std::vector<TruthObject> t{truth("A", "mug", {0, 0, 10, 10})};
  // The exact box is less probable than a shifted one (IoU 0.67): the shifted one is the hit.
  const std::vector<DetectedObject> d{det("mug", {0, 0, 10, 10}, 0.5), det("mug", {2, 0, 10, 10}, 0.9)};
  const ScanMatch m = match_scan(d, t);
  EXPECT_EQ(m.detections[1].outcome, Outcome::kHit);
  EXPECT_EQ(m.detections[0].outcome, Outcome::kDuplicate);
}

TEST(MatchScan, IouMustExceedTheThreshold)
{
  // IoU exactly 0.5: 10x10 against 10x20 sharing the 10x10 half... 100 / 200.
  const std::vector<TruthObject> t{truth("A", "mug", {0, 0, 10, 20})};
  const std::vector<DetectedObject> d{det("mug", {0, 0, 10, 10}, 0.9)};
  EXPECT_EQ(match_scan(d, t).detections[0].outcome, Outcome::kFalsePositive);
  MatchParams p;
  p.iou_threshold = 0.4;
  EXPECT_EQ(match_scan(d, t, p).detections[0].outcome, Outcome::kHit);
  p.iou_threshold = 1.0;
  EXPECT_THROW(match_scan(d, t, p), std::invalid_argument);
}

TEST(SurveyTable, CountsHitsErrorsRecallAndPrecisionPerClass)
{
  const auto t1 = scene_truth();
  const auto d1 = scene_detections();
  const auto m1 = match_scan(d1, t1);
  // A second scan: one mug found, nothing else.
  const std::vector<TruthObject> t2{truth("E", "mug", {50, 50, 20, 20}), truth("F", "stapler", {0, 0, 30, 10})};
  const std::vector<DetectedObject> d2{det("mug", {50, 50, 20, 20}, 0.8)};
  const auto m2 = match_scan(d2, t2);
  const auto rows = survey_table({{&d1, &t1, &m1}, {&d2, &t2, &m2}}, {"mug", "cup", "stapler", "glass"});
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows[0].class_name, "mug");
  EXPECT_EQ(rows[0].count, 3);   // A, B, E (D is not counted)
  EXPECT_EQ(rows[0].hit, 2);     // A, E
  EXPECT_EQ(rows[0].error, 3);   // duplicate of A, mug on the cup, shifted B
  EXPECT_DOUBLE_EQ(rows[0].recall, 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(rows[0].precision, 2.0 / 5.0);
  EXPECT_EQ(rows[1].count, 1);
  EXPECT_EQ(rows[1].hit, 1);
  EXPECT_EQ(rows[1].error, 0);
  EXPECT_DOUBLE_EQ(rows[1].precision, 1.0);
  EXPECT_EQ(rows[2].count, 1);
  EXPECT_EQ(rows[2].hit, 0);
  EXPECT_DOUBLE_EQ(rows[2].recall, 0.0);
  EXPECT_TRUE(std::isnan(rows[2].precision));  // no stapler detections
  EXPECT_EQ(rows[3].count, 0);
  EXPECT_TRUE(std::isnan(rows[3].recall));

  const std::string text = format_table("3-D detector (combined)", rows);
  EXPECT_NE(text.find("COUNT   HIT  ERROR  RECALL  PRECISION\n"), std::string::npos) << text;
  EXPECT_NE(text.find("\nmug                          3     2      3    0.67       0.40\n"), std::string::npos)
    << text;
  EXPECT_NE(text.find("\nstapler                      1     0      0    0.00          -\n"), std::string::npos)
    << text;
}

TEST(SurveyTable, MismatchedInputIsRejected)
{
  const auto t = scene_truth();
  const auto d = scene_detections();
  const ScanMatch empty;
  EXPECT_THROW(survey_table({{&d, &t, &empty}}, {"mug"}), std::invalid_argument);
}

}  // namespace
