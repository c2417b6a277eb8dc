// Copyright 2026 Mantis developers. Apache-2.0.
// The JSON report of a survey: tables, timing summary and per-scan records, read back as data.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "mantis_inventory/survey_report.hpp"

namespace
{
using namespace mantis_inventory;

SurveyReport two_scans()
{
  SurveyReport r;
  r.world = "office4.yaml";
  r.office = "office00";
  r.detector = "combined";
  r.baseline_detector = "patch_2d";
  r.classes = {"mug", "stapler"};
  r.peak_rss_mb = 812.5;
  r.survey_wall_s = 30.0;
  r.map_file = "map.png";
  ScanRecord a;
  a.index = 0;
  a.desk = "desk00";
  a.stamp_ns = 1230000000;
  a.ok = true;
  a.timing = {6.0, 0.1, 0.2, 0.15, 0.45, 8.0};
  TruthObject mug;
  mug.object_id = "obj_mug_3";
  mug.class_name = "mug";
  mug.box = {10, 20, 30, 40};
  mug.visible_fraction = 0.9;
  mug.p_map = Eigen::Vector3d(1.0, 2.0, 0.8);
  a.truth = {mug};
  DetectedObject hit;
  hit.class_name = "mug";
  hit.box = {10, 20, 30, 40};
  hit.probability = 0.93;
  hit.has_position = true;
  hit.p_map = Eigen::Vector3d(1.01, 2.02, 0.79);
  DetectedObject wrong = hit;
  wrong.box = {200, 200, 30, 40};
  wrong.probability = 0.6;
  wrong.has_position = false;
  a.detections = {hit};
  a.baseline = {hit, wrong};
  a.match = match_scan(a.detections, a.truth);
  a.baseline_match = match_scan(a.baseline, a.truth);
  ScanRecord b;
  b.index = 1;
  b.desk = "desk01";
  b.ok = false;
  b.error = "no /detections within scan_timeout_s";
  b.timing = {100.0, 100.0, 100.0, 100.0, 100.0, 100.0};  // a failed scan is not in the summary
  r.scans = {a, b};
  return r;
}

TEST(SurveyReport, TablesCountOnlyCompleteScans)
{
  const SurveyReport r = two_scans();
  const auto det = detector_table(r);
  ASSERT_EQ(det.size(), 2u);
  EXPECT_EQ(det[0].count, 1);
  EXPECT_EQ(det[0].hit, 1);
  EXPECT_EQ(det[0].error, 0);
  const auto base = baseline_table(r);
  EXPECT_EQ(base[0].hit, 1);
  EXPECT_EQ(base[0].error, 1);
  EXPECT_DOUBLE_EQ(base[0].precision, 0.5);
  const TimingSummary t = timing_summary(r);
  EXPECT_EQ(t.scans, 1);
  EXPECT_DOUBLE_EQ(t.mean.perception_s, 0.45);
  EXPECT_DOUBLE_EQ(t.max.sweep_s, 6.0);
}

TEST(SurveyReport, JsonHoldsTablesTimingAndScans)
{
  const SurveyReport r = two_scans();
  const auto path = std::filesystem::path(MANTIS_TEST_BINARY_DIR) / "report_test.json";
  write_report(r, path.string());
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  const YAML::Node j = YAML::Load(ss.str());  // JSON is YAML
  EXPECT_EQ(j["office"].as<std::string>(), "office00");
  EXPECT_EQ(j["detector"].as<std::string>(), "combined");
  const YAML::Node mug = j["tables"]["detector"][0];
  EXPECT_EQ(mug["class"].as<std::string>(), "mug");
  EXPECT_EQ(mug["count"].as<int>(), 1);
  EXPECT_EQ(mug["hit"].as<int>(), 1);
  EXPECT_DOUBLE_EQ(mug["recall"].as<double>(), 1.0);
  const YAML::Node stapler = j["tables"]["detector"][1];
  EXPECT_TRUE(stapler["recall"].IsNull());  // no stapler in the views
  EXPECT_EQ(j["tables"]["baseline"][0]["error"].as<int>(), 1);
  EXPECT_EQ(j["timing"]["scans"].as<int>(), 1);
  EXPECT_DOUBLE_EQ(j["timing"]["mean_s"]["perception_s"].as<double>(), 0.45);
  EXPECT_DOUBLE_EQ(j["peak_rss_mb"].as<double>(), 812.5);
  ASSERT_EQ(j["scans"].size(), 2u);
  const YAML::Node s0 = j["scans"][0];
  EXPECT_TRUE(s0["ok"].as<bool>());
  EXPECT_EQ(s0["stamp_ns"].as<int64_t>(), 1230000000);
  EXPECT_EQ(s0["truth"][0]["id"].as<std::string>(), "obj_mug_3");
  EXPECT_DOUBLE_EQ(s0["truth"][0]["map"][2].as<double>(), 0.8);
  EXPECT_EQ(s0["detections"][0]["outcome"].as<std::string>(), "hit");
  EXPECT_EQ(s0["detections"][0]["truth"].as<std::string>(), "obj_mug_3");
  EXPECT_DOUBLE_EQ(s0["detections"][0]["map"][0].as<double>(), 1.01);
  EXPECT_EQ(s0["baseline"][1]["outcome"].as<std::string>(), "false_positive");
  EXPECT_TRUE(s0["baseline"][1]["truth"].IsNull());
  EXPECT_TRUE(s0["baseline"][1]["map"].IsNull());
  const YAML::Node s1 = j["scans"][1];
  EXPECT_FALSE(s1["ok"].as<bool>());
  EXPECT_EQ(s1["error"].as<std::string>(), "no /detections within scan_timeout_s");
}

TEST(SurveyReport, UnwritablePathIsNamed)
{
  try {
    write_report(two_scans(), "/nonexistent/dir/report.json");
    FAIL() << "wrote into a missing folder";
  } catch (const std::runtime_error & e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/dir/report.json"), std::string::npos);
  }
}

}  // namespace
