// Copyright 2026 Mantis developers. Apache-2.0.
// ScannerDriver with SimWorld in one process (one executor): a desk scan through ~/scan, zero-copy
// stripe frames, calibration-file errors. (SimWorld alone: src/mantis_sim/test/test_sim_world.cpp.)
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "mantis_msgs/srv/scan.hpp"
#include "mantis_runtime/mantis.hpp"
#include "mantis_scanner/camera_model.hpp"
#include "mantis_scanner/components/scanner_driver.hpp"
#include "mantis_sim/camera.hpp"
#include "mantis_sim/components/sim_world.hpp"
#include "mantis_sim/renderer.hpp"
#include "mantis_sim/world_yaml.hpp"
#include "sensor_msgs/msg/image.hpp"
#include "sensor_msgs/msg/point_cloud2.hpp"

namespace
{
using namespace std::chrono_literals;

const std::string kConfig = MANTIS_TEST_CONFIG_DIR;
const std::string kWorld = MANTIS_TEST_CONFIG_DIR "/worlds/office4.yaml";

std::shared_ptr<mantis::Context> make_context()
{
  ::setenv("ROS_LOCALHOST_ONLY", "1", 1);
  const unsigned domain = 1 + static_cast<unsigned>(::getpid()) % 200;
  ::setenv("ROS_DOMAIN_ID", std::to_string(domain).c_str(), 1);
  mantis::InitOptions o;
  o.domain_id = domain;
  o.localhost_only = true;
  return mantis::Context::make({}, o);
}

mantis::NodeOptions sim_options(const std::shared_ptr<mantis::Context> & ctx, double rtf)
{
  return mantis::NodeOptions().context(ctx).parameter_overrides(
    {{"world", kWorld}, {"real_time_factor", rtf}, {"lidar_rate_hz", 5.0}});
}

mantis::NodeOptions driver_options(const std::shared_ptr<mantis::Context> & ctx,
  const std::string & camera = kConfig + "/scanner/sim_camera.yaml")
{
  return mantis::NodeOptions().context(ctx).parameter_overrides(
    {{"camera_info_file", camera}, {"laser_file", kConfig + "/scanner/sim_laser.yaml"}});
}

template<class Pred>
bool spin_until(mantis::Executor & ex, Pred done, std::chrono::seconds limit)
{
  const auto deadline = std::chrono::steady_clock::now() + limit;
  while (!done()) {
    if (std::chrono::steady_clock::now() > deadline) {return false;}
    ex.spin_once(20ms);
  }
  return true;
}

TEST(ScannerDriver, ScanThroughSimWorldMatchesGroundTruthDepthWithSameFrameObjects)
{
  auto ctx = make_context();
  auto sim = std::make_shared<mantis_sim::SimWorld>(sim_options(ctx, 4.0));
  auto driver = std::make_shared<mantis_scanner::ScannerDriver>(driver_options(ctx));
  auto probe = std::make_shared<mantis::Node>("probe", mantis::NodeOptions().context(ctx));
  std::shared_ptr<const sensor_msgs::msg::Image> depth;
  std::shared_ptr<const sensor_msgs::msg::PointCloud2> cloud;
  auto depth_sub = probe->create_subscription<sensor_msgs::msg::Image>("/scanner/depth",
      mantis::QoS(2).reliable(), [&](std::shared_ptr<const sensor_msgs::msg::Image> m) {depth = m;});
  auto cloud_sub = probe->create_subscription<sensor_msgs::msg::PointCloud2>("/scanner/points",
      mantis::QoS(2).reliable(), [&](std::shared_ptr<const sensor_msgs::msg::PointCloud2> m) {cloud = m;});
  auto client = probe->create_client<mantis_msgs::srv::Scan>("/scanner_driver/scan");
  mantis::SingleThreadedExecutor ex(ctx);
  ex.add_node(sim);
  ex.add_node(driver);
  ex.add_node(probe);
  ASSERT_TRUE(spin_until(ex, [&] {return client->service_is_ready();}, 10s));
  auto future = client->async_send_request(mantis_msgs::srv::Scan_Request{});
  ASSERT_TRUE(spin_until(ex, [&] {return future.wait_for(0s) == std::future_status::ready;}, 30s));
  ASSERT_TRUE(future.get()->success) << future.get()->message;
  ASSERT_TRUE(spin_until(ex, [&] {return depth && cloud;}, 240s)) << "no /scanner/depth after ~/scan";

  // Camera raster, encoding, frame.
  const mantis_sim::CameraIntrinsics K;
  ASSERT_EQ(depth->width, static_cast<uint32_t>(K.width));
  ASSERT_EQ(depth->height, static_cast<uint32_t>(K.height));
  EXPECT_EQ(depth->encoding, "32FC1");
  EXPECT_EQ(depth->header.frame_id, "camera_optical_frame");
  EXPECT_EQ(cloud->width * cloud->height, depth->width * depth->height);
  EXPECT_EQ(cloud->point_step, 16u);

  // Ground truth straight from the simulator library at the pose the sim robot stands at.
  const mantis_sim::World world = mantis_sim::load_world(kWorld);
  const mantis_sim::Renderer renderer(world, 2);
  const std::vector<double> pose = sim->true_pose();
  const cv::Mat gt = renderer.render(K, mantis_sim::base_pose_to_isometry(pose[0], pose[1], pose[2]) *
      mantis_sim::CameraMount{}.T_base_camera()).depth;
  const cv::Mat scan(K.height, K.width, CV_32FC1, const_cast<uint8_t *>(depth->data.data()), depth->step);
  std::vector<double> errors;
  int gt_pixels = 0, outliers = 0;
  for (int v = 0; v < K.height; ++v) {
    for (int u = 0; u < K.width; ++u) {
      const float g = gt.at<float>(v, u);
      const float s = scan.at<float>(v, u);
      if (!std::isfinite(g)) {continue;}
      ++gt_pixels;
      if (!std::isfinite(s)) {continue;}
      const double e = std::abs(static_cast<double>(s) - g);
      if (e > 0.02) {++outliers;} else {errors.push_back(e);}
    }
  }
  ASSERT_GT(errors.size(), 10000u);
  std::nth_element(errors.begin(), errors.begin() + errors.size() / 2, errors.end());
  const double median_mm = errors[errors.size() / 2] * 1e3;
  const double coverage = static_cast<double>(errors.size() + outliers) / gt_pixels;
  const double outlier_fraction = static_cast<double>(outliers) / (errors.size() + outliers);
  std::printf("median |depth error| %.3f mm, coverage %.3f, outliers %.4f, driver processing %.3f s, "
    "last frame -> published %.4f s\n", median_mm, coverage, outlier_fraction,
    driver->last_processing_s(), driver->last_publish_latency_s());
  EXPECT_LT(median_mm, 2.0);
  EXPECT_GT(coverage, 0.5);
  EXPECT_LT(outlier_fraction, 0.05);

  // Zero-copy: the driver's subscription got the very objects SimWorld handed to publish().
  const auto published = sim->published_frame_addresses();
  const auto received = driver->received_frame_addresses();
  EXPECT_EQ(published.size(), 601u);  // ambient + 600 laser frames
  EXPECT_EQ(received, published);
  ex.remove_node(probe);
  ex.remove_node(driver);
  ex.remove_node(sim);
}

TEST(ScannerDriver, MissingCalibrationFileThrowsNamingTheFile)
{
  auto ctx = make_context();
  const std::string missing = kConfig + "/scanner/no_such_camera.yaml";
  try {
    mantis_scanner::ScannerDriver driver(driver_options(ctx, missing));
    FAIL() << "constructed with a missing camera_info_file";
  } catch (const mantis_scanner::CalibrationFileError & e) {
    EXPECT_NE(std::string(e.what()).find(missing), std::string::npos) << e.what();
  }
}

TEST(ScannerDriver, UnknownDeviceIsRejected)
{
  auto ctx = make_context();
  auto o = driver_options(ctx);
  auto p = o.parameter_overrides();
  p.emplace_back("device", std::string("v4l2"));
  o.parameter_overrides(p);
  EXPECT_THROW(mantis_scanner::ScannerDriver driver(o), std::invalid_argument);
}

}  // namespace
