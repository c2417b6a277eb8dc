// Copyright 2026 Mantis developers. Apache-2.0.
// box_geometry: the metric centre and size of a box from the depth inside it.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "mantis_detection/components/box_geometry.hpp"

namespace
{
namespace det = mantis::detection;

const det::CameraIntrinsics kK{500.0, 500.0, 320.0, 240.0};

/// A wall at 2 m with a 0.10 m x 0.08 m fronto-parallel block at 1 m centred on the optical axis.
cv::Mat block_scene()
{
  cv::Mat depth(480, 640, CV_32FC1, cv::Scalar(2.0f));
  // 0.10 m at 1 m = 50 px wide, 0.08 m = 40 px high, centred at (320, 240).
  depth(cv::Rect(295, 220, 50, 40)).setTo(1.0f);
  return depth;
}

TEST(BoxGeometry, BlockInFrontOfAWallGivesItsCentreAndSize)
{
  const cv::Mat depth = block_scene();
  det::BoxGeometryParams p;
  p.trim = 0.0;
  // A box a little larger than the block: the wall pixels around it are beyond the depth band.
  const auto g = det::box_geometry(depth, det::Box{290, 215, 60, 50}, kK, p);
  ASSERT_TRUE(g.has_value());
  EXPECT_EQ(g->points, 50 * 40);
  EXPECT_NEAR(g->center.z(), 1.0, 1e-6);
  EXPECT_NEAR(g->center.x(), -0.001, 1e-6);   // pixel columns 295..344 around cx = 320
  EXPECT_NEAR(g->center.y(), -0.001, 1e-6);
  EXPECT_NEAR(g->size.x(), 49.0 / 500.0, 1e-6);  // centres of the outermost pixels
  EXPECT_NEAR(g->size.y(), 39.0 / 500.0, 1e-6);
  EXPECT_NEAR(g->size.z(), 0.0, 1e-6);
}

TEST(BoxGeometry, MissingDepthGivesNoGeometry)
{
  cv::Mat depth(480, 640, CV_32FC1, cv::Scalar(std::numeric_limits<float>::quiet_NaN()));
  depth.at<float>(240, 320) = 1.0f;
  EXPECT_FALSE(det::box_geometry(depth, det::Box{300, 220, 40, 40}, kK).has_value());
  // A box outside the image is clipped to nothing.
  EXPECT_FALSE(det::box_geometry(block_scene(), det::Box{700, 500, 40, 40}, kK).has_value());
}

TEST(BoxGeometry, BadInputsThrow)
{
  const cv::Mat depth = block_scene();
  det::BoxGeometryParams p;
  p.trim = 0.5;
  EXPECT_THROW(det::box_geometry(depth, det::Box{290, 215, 60, 50}, kK, p), std::invalid_argument);
  cv::Mat wrong(480, 640, CV_16UC1, cv::Scalar(1000));
  EXPECT_THROW(det::box_geometry(wrong, det::Box{290, 215, 60, 50}, kK), std::invalid_argument);
}

}  // namespace
