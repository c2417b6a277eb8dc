// Copyright 2026 Mantis developers. Apache-2.0.
// The map figure (size, where things are drawn, written as PNG) and the annotated scan image.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include <filesystem>
#include <string>

#include "mantis_inventory/figures.hpp"

namespace
{
using namespace mantis_inventory;

/// One 4 m x 3 m office with 0.1 m walls and a desk.
mantis_sim::World room()
{
  mantis_sim::World w;
  w.name = "test_room";
  w.rooms.push_back({"office00", "office", Eigen::Vector2d(0, 0), Eigen::Vector2d(4, 3), ""});
  const auto wall = [&](const char * id, Eigen::Vector2d a, Eigen::Vector2d b) {
      mantis_sim::Wall x;
      x.id = id;
      x.start = a;
      x.end = b;
      x.thickness = 0.1;
      w.walls.push_back(x);
    };
  wall("s", {0, 0}, {4, 0});
  wall("e", {4, 0}, {4, 3});
  wall("n", {4, 3}, {0, 3});
  wall("w", {0, 3}, {0, 0});
  mantis_sim::Furniture desk;
  desk.id = "desk00";
  desk.pose = {2.0, 2.5, 0.0};
  desk.size = Eigen::Vector3d(1.4, 0.7, 0.75);
  desk.room = "office00";
  w.furniture.push_back(desk);
  return w;
}

SurveyReport one_scan()
{
  SurveyReport r;
  r.office = "office00";
  r.detector = "combined";
  r.baseline_detector = "patch_2d";
  r.classes = {"mug"};
  ScanRecord s;
  s.ok = true;
  s.desk = "desk00";
  s.base_x = 2.0;
  s.base_y = 1.0;
  s.base_yaw = M_PI / 2;
  s.camera = {2.0, 1.2, M_PI / 2, 1.0, 1.2};
  TruthObject t;
  t.object_id = "m";
  t.class_name = "mug";
  t.box = {100, 100, 40, 40};
  t.p_map = Eigen::Vector3d(1.0, 2.5, 0.8);
  s.truth = {t};
  DetectedObject hit;
  hit.class_name = "mug";
  hit.box = {100, 100, 40, 40};
  hit.probability = 0.9;
  hit.has_position = true;
  hit.p_map = Eigen::Vector3d(1.0, 2.5, 0.8);
  DetectedObject wrong = hit;
  wrong.box = {400, 300, 40, 40};
  wrong.p_map = Eigen::Vector3d(3.0, 2.5, 0.8);
  s.detections = {hit, wrong};
  s.match = match_scan(s.detections, s.truth);
  s.baseline = {hit};
  s.baseline_match = match_scan(s.baseline, s.truth);
  r.scans = {s};
  return r;
}

TEST(MapFigure, SizeFollowsTheWallsMarginAndResolution)
{
  const auto w = room();
  const MapExtent e = map_extent(w);
  // Wall pieces reach half their thickness beyond their end points.
  EXPECT_NEAR(e.min.x(), -0.05, 1e-9);
  EXPECT_NEAR(e.max.x(), 4.05, 1e-9);
  EXPECT_NEAR(e.min.y(), -0.05, 1e-9);
  EXPECT_NEAR(e.max.y(), 3.05, 1e-9);
  MapFigureParams p;
  p.pixels_per_metre = 50;
  p.margin_m = 0.3;
  const cv::Size size = map_figure_size(w, p);
  EXPECT_EQ(size.width, 235);                     // 4.7 m * 50
  EXPECT_EQ(size.height, 185 + kLegendHeightPx);  // 3.7 m * 50 + legend
  const cv::Point2d origin = map_to_pixel(w, p, Eigen::Vector2d(0, 0));
  EXPECT_NEAR(origin.x, 17.5, 1e-9);   // (0 - (-0.35)) * 50
  EXPECT_NEAR(origin.y, 167.5, 1e-9);  // (3.35 - 0) * 50
}

TEST(MapFigure, DrawsHitsAndErrorsAtTheirMapPositionsAndWritesPng)
{
  const auto w = room();
  const SurveyReport r = one_scan();
  MapFigureParams p;
  p.pixels_per_metre = 50;
  p.margin_m = 0.3;
  const cv::Mat img = draw_map(w, r, p);
  ASSERT_EQ(img.size(), map_figure_size(w, p));
  ASSERT_EQ(img.type(), CV_8UC3);
  const auto at = [&](double x, double y) {
      const cv::Point2d q = map_to_pixel(w, p, Eigen::Vector2d(x, y));
      return img.at<cv::Vec3b>(static_cast<int>(std::lround(q.y)), static_cast<int>(std::lround(q.x)));
    };
  // The hit: a green dot (BGR 60, 170, 40).
  const cv::Vec3b hit = at(1.0, 2.5);
  EXPECT_GT(hit[1], 150);
  EXPECT_LT(hit[2], 100);
  // The false positive: the centre of a red cross.
  const cv::Vec3b fp = at(3.0, 2.5);
  EXPECT_GT(fp[2], 180);
  EXPECT_LT(fp[1], 100);
  // A wall is dark; the middle of the room away from everything stays light.
  const cv::Vec3b wall = at(2.0, 0.0);
  EXPECT_LT(wall[0] + wall[1] + wall[2], 150);
  const cv::Vec3b floor = at(0.5, 0.5);
  EXPECT_GT(floor[0] + floor[1] + floor[2], 600);

  const auto path = (std::filesystem::path(MANTIS_TEST_BINARY_DIR) / "map_test.png").string();
  write_png(img, path);
  const cv::Mat back = cv::imread(path, cv::IMREAD_COLOR);
  ASSERT_FALSE(back.empty());
  EXPECT_EQ(back.size(), img.size());
  EXPECT_THROW(write_png(img, "/nonexistent/dir/map.png"), std::runtime_error);
}

TEST(AnnotatedScan, MainDetectorLeftBaselineRight)
{
  const SurveyReport r = one_scan();
  const cv::Mat rgb(480, 640, CV_8UC3, cv::Scalar(128, 128, 128));
  const cv::Mat both = annotate_scan(rgb, r.scans[0], "combined", "patch_2d");
  EXPECT_EQ(both.size(), cv::Size(1280, 480));
  // The hit's box edge is green on the left, the false positive's box edge red.
  const cv::Vec3b hit_edge = both.at<cv::Vec3b>(120, 100);
  EXPECT_GT(hit_edge[1], 150);
  const cv::Vec3b fp_edge = both.at<cv::Vec3b>(320, 400);
  EXPECT_GT(fp_edge[2], 180);
  // The baseline copy has no detection at the false positive's place.
  const cv::Vec3b right = both.at<cv::Vec3b>(320, 640 + 400);
  EXPECT_EQ(right, cv::Vec3b(128, 128, 128));
  EXPECT_EQ(annotate_scan(rgb, r.scans[0], "combined", "").size(), cv::Size(640, 480));
  EXPECT_THROW(annotate_scan(cv::Mat(4, 4, CV_32FC1), r.scans[0], "c", ""), std::invalid_argument);
}

}  // namespace
