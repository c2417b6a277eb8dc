// Copyright 2026 Mantis developers. Apache-2.0.
#include <gtest/gtest.h>

#include <cmath>

#include "mantis_runtime/tf_buffer.hpp"

namespace
{

geometry_msgs::msg::TransformStamped make(const std::string & parent, const std::string & child,
  int64_t stamp_ns, const Eigen::Isometry3d & T)
{
  geometry_msgs::msg::TransformStamped t;
  t.header.frame_id = parent;
  t.child_frame_id = child;
  t.header.stamp.sec = static_cast<int32_t>(stamp_ns / 1000000000LL);
  t.header.stamp.nanosec = static_cast<uint32_t>(stamp_ns % 1000000000LL);
  t.transform = mantis::to_msg(T);
  return t;
}

Eigen::Isometry3d pose(double x, double y, double z, double yaw)
{
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(x, y, z);
  return T;
}

constexpr int64_t kSec = 1000000000LL;

}  // namespace

TEST(TfBuffer, ChainsTransformsThroughTheTree)
{
  mantis::TfBuffer tf;
  const auto T_map_odom = pose(1, 2, 0, 0.3);
  const auto T_odom_base = pose(0.5, 0, 0, -0.2);
  const auto T_base_cam = pose(0.1, 0, 1.2, 0.0);
  tf.set_transform(make("map", "odom", 10 * kSec, T_map_odom), false);
  tf.set_transform(make("odom", "base_link", 10 * kSec, T_odom_base), false);
  tf.set_transform(make("base_link", "camera_link", 0, T_base_cam), true);
  const Eigen::Isometry3d T_map_cam = tf.lookup("map", "camera_link", 10 * kSec);
  EXPECT_TRUE(T_map_cam.isApprox(T_map_odom * T_odom_base * T_base_cam, 1e-12));
  // The other direction is the inverse; siblings go through their common ancestor.
  EXPECT_TRUE(tf.lookup("camera_link", "map", 10 * kSec).isApprox(T_map_cam.inverse(), 1e-12));
  EXPECT_TRUE(tf.lookup("odom", "camera_link", 0).isApprox(T_odom_base * T_base_cam, 1e-12));
  const Eigen::Vector3d p_cam(0, 0, 2);
  const Eigen::Vector3d p_map = T_map_cam * p_cam;
  EXPECT_NEAR((tf.lookup("map", "camera_link") * p_cam - p_map).norm(), 0.0, 1e-12);
}

TEST(TfBuffer, InterpolatesInTime)
{
  mantis::TfBuffer tf;
  tf.set_transform(make("odom", "base_link", 1 * kSec, pose(0, 0, 0, 0.0)), false);
  tf.set_transform(make("odom", "base_link", 3 * kSec, pose(2, 4, 0, 1.0)), false);
  const auto T = tf.lookup("odom", "base_link", 2 * kSec);
  EXPECT_NEAR(T.translation().x(), 1.0, 1e-12);
  EXPECT_NEAR(T.translation().y(), 2.0, 1e-12);
  const double yaw = std::atan2(T.rotation()(1, 0), T.rotation()(0, 0));
  EXPECT_NEAR(yaw, 0.5, 1e-9);
  const auto latest = tf.lookup_transform("odom", "base_link");
  EXPECT_EQ(latest.header.stamp.sec, 3);
  EXPECT_NEAR(latest.transform.translation.x, 2.0, 1e-12);
}

TEST(TfBuffer, ReportsExtrapolationUnknownAndDisconnectedFrames)
{
  mantis::TfBuffer tf;
  tf.set_transform(make("odom", "base_link", 1 * kSec, pose(0, 0, 0, 0)), false);
  tf.set_transform(make("odom", "base_link", 2 * kSec, pose(1, 0, 0, 0)), false);
  tf.set_transform(make("world", "lonely", 0, pose(0, 0, 0, 0)), true);
  std::string why;
  EXPECT_FALSE(tf.can_transform("odom", "base_link", 5 * kSec, &why));
  EXPECT_NE(why.find("extrapolation into the future"), std::string::npos) << why;
  EXPECT_FALSE(tf.can_transform("odom", "base_link", kSec / 2, &why));
  EXPECT_NE(why.find("extrapolation into the past"), std::string::npos) << why;
  EXPECT_FALSE(tf.can_transform("odom", "nowhere", 0, &why));
  EXPECT_NE(why.find("\"nowhere\" passed to lookupTransform argument source_frame does not exist"),
    std::string::npos) << why;
  EXPECT_FALSE(tf.can_transform("odom", "lonely", 0, &why));
  EXPECT_NE(why.find("not part of the same tree"), std::string::npos) << why;
  EXPECT_THROW(tf.set_transform(make("a", "a", 0, pose(0, 0, 0, 0)), false), std::invalid_argument);
}

TEST(TfBuffer, StaticTransformsHoldAtAllTimesAndCacheExpires)
{
  mantis::TfBuffer tf(std::chrono::seconds(2));
  tf.set_transform(make("base_link", "laser_stage", 0, pose(0.3, 0, 1, 0)), true);
  EXPECT_TRUE(tf.can_transform("base_link", "laser_stage", 12345 * kSec));
  for (int s = 0; s <= 10; ++s) {
    tf.set_transform(make("odom", "base_link", s * kSec, pose(s, 0, 0, 0)), false);
  }
  EXPECT_FALSE(tf.can_transform("odom", "base_link", 5 * kSec));   // older than 2 s: gone
  EXPECT_TRUE(tf.can_transform("odom", "laser_stage", 9 * kSec));
  tf.clear();
  EXPECT_TRUE(tf.can_transform("base_link", "laser_stage", 0));
  EXPECT_FALSE(tf.can_transform("odom", "base_link", 0));
}
