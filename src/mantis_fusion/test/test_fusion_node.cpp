// Copyright 2026 Mantis developers. Apache-2.0.
// FusionNode in a process: a synthetic floor with a box, seen by a pitched camera, goes in as
// image + sparse depth; dense depth, normals, cloud and planes (floor and box top) come out.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <random>
#include <thread>

#include "mantis_fusion/components/fusion_node.hpp"
#include "mantis_runtime/context.hpp"
#include "mantis_runtime/executor.hpp"

namespace
{

constexpr int kW = 320, kH = 240;
constexpr double kFx = 260, kCx = 159.5, kCy = 119.5, kTilt = 0.55, kCamHeight = 1.3;

// Ray-cast the floor (z=0) and a 0.4 m high box top of a camera at kCamHeight pitched kTilt.
float scene_depth(int u, int v)
{
  const double x = (u - kCx) / kFx, y = (v - kCy) / kFx;
  // Camera optical frame -> world: up in camera = (0, -cos t, -sin t).
  const double up_y = -std::cos(kTilt), up_z = -std::sin(kTilt);
  const double ray_up = x * 0.0 + y * up_y + up_z;   // dot(ray, up) per unit z
  if (ray_up >= -1e-6) {return NAN;}
  const double t_floor = kCamHeight / -ray_up;        // z where the ray reaches the floor
  const double t_box = (kCamHeight - 0.4) / -ray_up;
  // The box: a band of image columns 120..200 and rows 100..150 is the box top.
  if (u >= 120 && u < 200 && v >= 100 && v < 150) {return static_cast<float>(t_box);}
  return static_cast<float>(t_floor);
}

}  // namespace

TEST(FusionNode, FusesImageAndDepthIntoPlanesWithTheFloor)
{
  ::setenv("ROS_LOCALHOST_ONLY", "1", 1);
  ::setenv("ROS_DOMAIN_ID", std::to_string(20 + ::getpid() % 150).c_str(), 1);
  mantis::NodeOptions opts;
  opts.append_parameter_override("mrf.budget_s", 0.5);
  opts.append_parameter_override("planes.min_inliers", int64_t{300});
  auto fusion = std::make_shared<mantis_fusion::FusionNode>(opts);
  auto feeder = std::make_shared<mantis::Node>("feeder");
  auto image_pub = feeder->create_publisher<sensor_msgs::msg::Image>("/camera/image_raw", mantis::QoS(2));
  auto depth_pub = feeder->create_publisher<sensor_msgs::msg::Image>("/scanner/depth", mantis::QoS(2));
  auto info_pub = feeder->create_publisher<sensor_msgs::msg::CameraInfo>("/camera/camera_info", mantis::QoS(2));
  std::shared_ptr<const mantis_msgs::msg::PlaneArray> planes;
  std::shared_ptr<const sensor_msgs::msg::Image> dense;
  auto planes_sub = feeder->create_subscription<mantis_msgs::msg::PlaneArray>("/fusion/planes",
      mantis::QoS(2), [&](std::shared_ptr<const mantis_msgs::msg::PlaneArray> m) {planes = m;});
  auto depth_sub = feeder->create_subscription<sensor_msgs::msg::Image>("/fusion/depth",
      mantis::QoS(2), [&](std::shared_ptr<const sensor_msgs::msg::Image> m) {dense = m;});

  mantis::SingleThreadedExecutor exec;
  exec.add_node(fusion);
  exec.add_node(feeder);

  sensor_msgs::msg::CameraInfo info;
  info.width = kW;
  info.height = kH;
  info.k = {kFx, 0, kCx, 0, kFx, kCy, 0, 0, 1};
  info_pub->publish(info);
  exec.spin_some();

  auto img = std::make_unique<sensor_msgs::msg::Image>();
  auto dep = std::make_unique<sensor_msgs::msg::Image>();
  for (auto * m : {img.get(), dep.get()}) {
    m->header.stamp.sec = 5;
    m->header.frame_id = "camera_optical_frame";
    m->width = kW;
    m->height = kH;
  }
  img->encoding = "rgb8";
  img->step = kW * 3;
  img->data.resize(img->step * kH);
  dep->encoding = "32FC1";
  dep->step = kW * 4;
  dep->data.resize(dep->step * kH);
  std::mt19937 rng(3);
  std::normal_distribution<float> noise(0.0f, 0.001f);
  std::uniform_real_distribution<float> drop(0, 1);
  for (int v = 0; v < kH; ++v) {
    for (int u = 0; u < kW; ++u) {
      const bool box = u >= 120 && u < 200 && v >= 100 && v < 150;
      uint8_t * px = img->data.data() + v * img->step + u * 3;
      px[0] = box ? 200 : 90;
      px[1] = box ? 60 : 90;
      px[2] = box ? 40 : 90;
      float d = scene_depth(u, v);
      if (drop(rng) < 0.1f) {d = NAN;} else {d += noise(rng);}
      std::memcpy(dep->data.data() + v * dep->step + u * 4, &d, 4);
    }
  }
  image_pub->publish(std::move(img));
  depth_pub->publish(std::move(dep));
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while ((!planes || !dense) && std::chrono::steady_clock::now() < end) {
    exec.spin_some(std::chrono::milliseconds(50));
  }
  ASSERT_TRUE(planes) << "no /fusion/planes";
  ASSERT_TRUE(dense);
  EXPECT_EQ(fusion->frames(), 1u);
  EXPECT_EQ(dense->width, static_cast<uint32_t>(kW));
  EXPECT_EQ(dense->encoding, "32FC1");
  EXPECT_EQ(planes->header.stamp.sec, 5);
  ASSERT_GE(planes->floor_index, 0);
  const auto & floor = planes->planes[static_cast<std::size_t>(planes->floor_index)];
  EXPECT_TRUE(floor.is_floor);
  // The floor's distance to the camera is its height (1.3 m).
  EXPECT_NEAR(std::abs(floor.coefficients[3]), kCamHeight, 0.02);
  bool box_top = false;
  for (const auto & p : planes->planes) {
    if (!p.is_floor && std::abs(p.height_above_floor - 0.4) < 0.02) {box_top = true;}
  }
  EXPECT_TRUE(box_top) << planes->planes.size() << " planes";
  EXPECT_EQ(planes->label_image.width, static_cast<uint32_t>(kW));
  exec.remove_node(fusion);
  exec.remove_node(feeder);
}
