#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "mantis_sim/objects.hpp"
#include "mantis_sim/renderer.hpp"
#include "test_worlds.hpp"

namespace
{

using mantis_sim::CameraIntrinsics;
using mantis_sim::RenderOptions;
using mantis_sim::Renderer;

/// Camera at (1, 2, 1) looking along +x, optical axis horizontal.
Eigen::Isometry3d camera_pose(double x = 1.0, double y = 2.0, double z = 1.0)
{
  mantis_sim::CameraMount m;
  m.x = 0.0;
  m.y = 0.0;
  m.z = z;
  m.tilt = 0.0;
  return mantis_sim::base_pose_to_isometry(x, y, 0.0) * m.T_base_camera();
}

RenderOptions quiet()
{
  RenderOptions o;
  o.effects.noise_sigma = 0.0;
  return o;
}

}  // namespace

TEST(Renderer, DepthOfAWallIsExact)
{
  const mantis_sim::World w = mantis_sim::test::box_room(3.0, 4.0);
  const Renderer r(w);
  const CameraIntrinsics K;
  const auto res = r.render(K, camera_pose(), quiet());
  // East wall inner face at x = 3 - 0.06; camera at x = 1 => depth 1.94 m on every pixel that sees it.
  int checked = 0;
  double worst = 0.0;
  for (int v = 140; v < 340; ++v) {
    for (int u = 220; u < 420; ++u) {
      ASSERT_EQ(res.class_mask.at<uint8_t>(v, u), mantis_sim::kClassWall);
      EXPECT_NEAR(res.depth.at<float>(v, u), 1.94, 1e-4) << u << "," << v;
      worst = std::max(worst, std::abs(res.depth.at<float>(v, u) - 1.94));
      ++checked;
    }
  }
  EXPECT_EQ(checked, 200 * 200);
  std::printf("wall depth error: worst %.2e m\n", worst);
}

TEST(Renderer, DepthOfABoxFaceIsExact)
{
  mantis_sim::World w = mantis_sim::test::box_room(3.0, 4.0);
  mantis_sim::Furniture f;
  f.id = "cab";
  f.type = "cabinet";
  f.pose = {2.3, 2.0, 0.0};
  f.size = {0.4, 0.6, 1.4};
  f.material = "wood";
  w.furniture.push_back(f);
  const Renderer r(w);
  const CameraIntrinsics K;
  const auto res = r.render(K, camera_pose(), quiet());
  // Front face at x = 2.1 => depth 1.1 m; it spans y in [1.7, 2.3], z in [0, 1.4].
  int n = 0;
  for (int v = 0; v < K.height; ++v) {
    for (int u = 0; u < K.width; ++u) {
      const Eigen::Vector3d d = K.ray(u, v) * 1.1;  // camera frame point on the face plane
      const double world_y = 2.0 - d.x();
      const double world_z = 1.0 - d.y();
      if (std::abs(world_y - 2.0) < 0.29 && world_z > 0.01 && world_z < 1.39) {
        ASSERT_EQ(res.class_mask.at<uint8_t>(v, u), mantis_sim::kClassFurniture) << u << "," << v;
        EXPECT_NEAR(res.depth.at<float>(v, u), 1.1, 1e-4) << u << "," << v;
        ++n;
      }
    }
  }
  EXPECT_GT(n, 10000);
}

TEST(Renderer, MasksAndBoxesAreConsistent)
{
  mantis_sim::World w = mantis_sim::test::box_room(3.0, 4.0);
  mantis_sim::Furniture f;
  f.id = "cab";
  f.type = "cabinet";
  f.pose = {2.3, 2.0, 0.0};
  f.size = {0.3, 0.3, 0.9};
  f.material = "wood";
  w.furniture.push_back(f);
  // A free mug on the cabinet, a mug half hidden behind it (left edge) on the floor, and a cup far left.
  w.objects.push_back(mantis_sim::test::make_object("free", "mug", {2.3, 2.0, 0.9}));
  w.objects.push_back(mantis_sim::test::make_object("hidden", "mug", {2.6, 2.22, 0.5}));
  w.objects.push_back(mantis_sim::test::make_object("cup", "paper_cup", {2.2, 2.5, 0.8}));
  const Renderer r(w);
  const CameraIntrinsics K;
  const auto res = r.render(K, camera_pose(), quiet());
  ASSERT_EQ(res.boxes.size(), 3u);
  for (const auto& b : res.boxes) {
    const auto& o = w.objects[b.instance - 1];
    EXPECT_EQ(b.object_id, o.id);
    EXPECT_EQ(b.class_id, mantis_sim::class_id(o.object_class));
    int count = 0;
    int x0 = K.width, y0 = K.height, x1 = -1, y1 = -1;
    for (int v = 0; v < K.height; ++v) {
      for (int u = 0; u < K.width; ++u) {
        if (res.instance.at<int32_t>(v, u) == b.instance) {
          ++count;
          EXPECT_EQ(res.class_mask.at<uint8_t>(v, u), b.class_id);
          x0 = std::min(x0, u);
          y0 = std::min(y0, v);
          x1 = std::max(x1, u);
          y1 = std::max(y1, v);
        }
      }
    }
    EXPECT_EQ(count, b.visible_pixels) << b.object_id;
    EXPECT_EQ(b.box, cv::Rect(x0, y0, x1 - x0 + 1, y1 - y0 + 1)) << b.object_id;
    EXPECT_GE(b.unoccluded_pixels, b.visible_pixels);
    EXPECT_NEAR(b.visible_fraction + b.occluded_fraction, 1.0, 1e-12);
    if (o.id == "free" || o.id == "cup") {
      EXPECT_EQ(b.occluded_fraction, 0.0) << o.id;
    } else {
      EXPECT_GT(b.occluded_fraction, 0.2) << o.id;
      EXPECT_LT(b.occluded_fraction, 0.95) << o.id;
    }
  }
}

TEST(Renderer, SameSeedSameBytesOtherSeedOtherNoise)
{
  const mantis_sim::World w = mantis_sim::test::box_room(3.0, 4.0);
  const Renderer r(w);
  const CameraIntrinsics K;
  RenderOptions o;
  o.effects.seed = 3;
  const auto a = r.render(K, camera_pose(), o);
  const auto b = r.render(K, camera_pose(), o);
  EXPECT_EQ(cv::norm(a.rgb, b.rgb, cv::NORM_INF), 0.0);
  o.effects.seed = 4;
  const auto c = r.render(K, camera_pose(), o);
  EXPECT_GT(cv::norm(a.rgb, c.rgb, cv::NORM_L1), 0.0);
  EXPECT_EQ(cv::norm(a.depth, c.depth, cv::NORM_INF), 0.0);  // noise never touches ground truth
}

TEST(Renderer, ShadowsDarkenOccludedFloor)
{
  mantis_sim::World w = mantis_sim::test::box_room(3.0, 4.0);
  w.lights[0].position = {2.8, 2.0, 2.3};
  mantis_sim::Furniture f;
  f.id = "table";
  f.type = "desk";
  f.pose = {2.0, 2.0, 0.0};
  f.size = {0.6, 0.6, 0.7};
  f.material = "wood";
  w.furniture.push_back(f);
  const Renderer r(w);
  // The desk top shades the floor at x = 1.45 from the light; the floor at x = 1.0 is lit.
  const auto shaded = r.cast_ray({1.45, 2.0, 0.3}, {0, 0, -1});
  ASSERT_TRUE(shaded.hit);
  EXPECT_EQ(shaded.class_id, mantis_sim::kClassFloor);
  EXPECT_TRUE(r.occluded(shaded.point + Eigen::Vector3d(0, 0, 1e-3), w.lights[0].position));
  const auto lit_point = r.cast_ray({1.0, 2.0, 0.3}, {0, 0, -1});
  EXPECT_FALSE(r.occluded(lit_point.point + Eigen::Vector3d(0, 0, 1e-3), w.lights[0].position));
  const CameraIntrinsics K;
  RenderOptions o = quiet();
  o.effects.vignetting = 0.0;
  mantis_sim::CameraMount m;
  m.x = 0.0;
  m.z = 1.5;
  m.tilt = 1.0;
  const auto T = mantis_sim::base_pose_to_isometry(0.5, 2.0, 0.0) * m.T_base_camera();
  const auto with = r.render(K, T, o);
  o.effects.shadows = false;
  const auto without = r.render(K, T, o);
  auto pixel = [&](const cv::Mat& img, const Eigen::Vector3d& p_world) {
    const Eigen::Vector2d px = K.project(T.inverse() * p_world);
    EXPECT_TRUE(px.x() >= 0 && px.x() < K.width && px.y() >= 0 && px.y() < K.height);
    return img.at<cv::Vec3b>(static_cast<int>(px.y() + 0.5), static_cast<int>(px.x() + 0.5));
  };
  EXPECT_LT(pixel(with.rgb, shaded.point)[1] + 20, pixel(without.rgb, shaded.point)[1]);
  EXPECT_EQ(pixel(with.rgb, lit_point.point)[1], pixel(without.rgb, lit_point.point)[1]);
}

TEST(Renderer, DoorAngleMovesTheLeaf)
{
  mantis_sim::World w = mantis_sim::test::room_with_door(true);
  Renderer r(w);
  // Ray along the wall line through the doorway from inside the room hits the closed leaf.
  const auto closed = r.cast_ray({1.0, 2.2, 1.0}, {-1, 0, 0});
  ASSERT_TRUE(closed.hit);
  EXPECT_EQ(closed.class_id, mantis_sim::kClassDoor);
  EXPECT_NEAR(closed.distance, 1.0 - 0.02, 1e-4);
  r.set_door_angle(0, M_PI / 2);
  const auto open = r.cast_ray({1.0, 2.2, 1.0}, {-1, 0, 0});
  ASSERT_TRUE(open.hit);
  EXPECT_NE(open.class_id, mantis_sim::kClassDoor);
  EXPECT_THROW(r.set_door_angle(0, 2.0), std::invalid_argument);
}

TEST(Renderer, DistortedProjectionInvertsRay)
{
  const CameraIntrinsics K;
  for (double u : {0.0, 100.5, 319.5, 639.0}) {
    for (double v : {0.0, 239.5, 479.0}) {
      const Eigen::Vector2d px = K.project(K.ray(u, v) * 2.0);
      EXPECT_NEAR(px.x(), u, 1e-8);
      EXPECT_NEAR(px.y(), v, 1e-8);
    }
  }
}

TEST(Renderer, PressedLeverMovesDown)
{
  const mantis_sim::World w = mantis_sim::test::room_with_door(true);
  Renderer r(w);
  // Room-side lever of the west door: axis at y = 1.62, reaching towards the hinge (+y), 6 cm off the leaf.
  const Eigen::Vector3d from(0.08, 1.72, 1.5);
  const auto rest = r.cast_ray(from, {0, 0, -1});
  ASSERT_TRUE(rest.hit);
  EXPECT_EQ(rest.class_id, mantis_sim::kClassDoorHandle);
  EXPECT_NEAR(rest.point.z(), 1.0 + 0.01, 2e-3);
  r.set_door_lever(0, 0.6);
  const auto pressed = r.cast_ray(from, {0, 0, -1});
  ASSERT_TRUE(pressed.hit);
  EXPECT_EQ(pressed.class_id, mantis_sim::kClassDoorHandle);
  EXPECT_LT(pressed.point.z(), rest.point.z() - 0.04);
  EXPECT_THROW(r.set_door_lever(0, 1.0), std::invalid_argument);
}
