// Copyright 2026 Mantis developers. Apache-2.0.
// DetectorNode in one process: a clear load-time error without models, and on a scene the same
// detections as the library's ModelSet, on /detections, /detections_3d and /detections_baseline
// (with models that take the return features, once the scene's /scanner/depth has come too).
#include <gtest/gtest.h>

#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "mantis_detection/components/detector_node.hpp"
#include "mantis_detection/model_set.hpp"
#include "mantis_detection/synthetic.hpp"
#include "mantis_runtime/mantis.hpp"

namespace
{
using namespace std::chrono_literals;
namespace det = mantis::detection;
using sensor_msgs::msg::Image;

/// The shipped models (config/models); MANTIS_TEST_MODELS_DIR overrides it (another model set).
const std::string kModels = std::getenv("MANTIS_TEST_MODELS_DIR") ? std::getenv("MANTIS_TEST_MODELS_DIR") :
  MANTIS_DETECTION_MODELS_DIR;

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

std::unique_ptr<Image> to_image(const cv::Mat & m, const std::string & encoding, int64_t stamp_ns)
{
  auto img = std::make_unique<Image>();
  img->header.stamp = mantis::Time(stamp_ns).to_msg();
  img->header.frame_id = "camera_optical_frame";
  img->height = static_cast<uint32_t>(m.rows);
  img->width = static_cast<uint32_t>(m.cols);
  img->encoding = encoding;
  img->step = static_cast<uint32_t>(m.cols * m.elemSize());
  img->data.resize(static_cast<size_t>(img->step) * img->height);
  for (int r = 0; r < m.rows; ++r) {std::memcpy(img->data.data() + r * img->step, m.ptr(r), img->step);}
  return img;
}

TEST(DetectorNode, MissingModelDirectoryIsAClearLoadError)
{
  auto ctx = make_context();
  const std::string missing = "/nonexistent/mantis_models";
  try {
    mantis_detection::DetectorNode node(mantis::NodeOptions().context(ctx).parameter_overrides(
        {{"models_dir", missing}}));
    FAIL() << "constructed without models";
  } catch (const det::ModelFileError & e) {
    EXPECT_NE(std::string(e.what()).find(missing + "/manifest.yaml"), std::string::npos) << e.what();
  }
}

TEST(DetectorNode, MalformedManifestIsAClearLoadError)
{
  auto ctx = make_context();
  const auto dir = std::filesystem::path(MANTIS_TEST_BINARY_DIR) / "bad_models";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "manifest.yaml") << "format: [unterminated\n";
  try {
    mantis_detection::DetectorNode node(mantis::NodeOptions().context(ctx).parameter_overrides(
        {{"models_dir", dir.string()}}));
    FAIL() << "constructed from a malformed manifest";
  } catch (const det::ModelFileError & e) {
    EXPECT_NE(std::string(e.what()).find("manifest.yaml"), std::string::npos) << e.what();
  }
}

TEST(DetectorNode, UnknownDetectorParameterIsRejected)
{
  auto ctx = make_context();
  EXPECT_THROW(mantis_detection::DetectorNode(mantis::NodeOptions().context(ctx).parameter_overrides(
      {{"models_dir", kModels}, {"detector", "sift"}})), std::invalid_argument);
}

TEST(DetectorNode, PublishesTheLibrarysDetectionsForAScene)
{
  if (!std::filesystem::exists(kModels + "/manifest.yaml")) {
    GTEST_SKIP() << "no trained models in " << kModels << " (config/models is written by mantis detect train)";
  }
  auto ctx = make_context();
  auto node = std::make_shared<mantis_detection::DetectorNode>(mantis::NodeOptions().context(ctx)
      .parameter_overrides({{"models_dir", kModels}, {"min_probability", 0.0}}));
  auto probe = std::make_shared<mantis::Node>("probe", mantis::NodeOptions().context(ctx));
  const mantis::QoS qos = mantis::QoS(10).reliable();
  auto image_pub = probe->create_publisher<Image>("/camera/image_raw", mantis::QoS(2).reliable());
  auto depth_pub = probe->create_publisher<Image>("/fusion/depth", mantis::QoS(2).reliable());
  auto planes_pub = probe->create_publisher<mantis_msgs::msg::PlaneArray>("/fusion/planes",
      mantis::QoS(2).reliable());
  auto info_pub = probe->create_publisher<sensor_msgs::msg::CameraInfo>("/camera/camera_info",
      mantis::QoS(2).reliable());
  auto scan_pub = probe->create_publisher<Image>("/scanner/depth", mantis::QoS(2).reliable());
  std::shared_ptr<const vision_msgs::msg::Detection2DArray> d2, base;
  std::shared_ptr<const vision_msgs::msg::Detection3DArray> d3;
  auto s2 = probe->create_subscription<vision_msgs::msg::Detection2DArray>("/detections", qos,
      [&](std::shared_ptr<const vision_msgs::msg::Detection2DArray> m) {d2 = m;});
  auto sb = probe->create_subscription<vision_msgs::msg::Detection2DArray>("/detections_baseline", qos,
      [&](std::shared_ptr<const vision_msgs::msg::Detection2DArray> m) {base = m;});
  auto s3 = probe->create_subscription<vision_msgs::msg::Detection3DArray>("/detections_3d", qos,
      [&](std::shared_ptr<const vision_msgs::msg::Detection3DArray> m) {d3 = m;});
  mantis::SingleThreadedExecutor ex(ctx);
  ex.add_node(node);
  ex.add_node(probe);

  det::SyntheticSceneParams sp;
  sp.size = cv::Size(640, 480);
  sp.fx = 525.0;
  sp.num_mugs = 3;
  sp.seed = 7;
  const det::SyntheticScene scene = det::render_mug_scene(sp);
  const int64_t stamp = 12'340'000'000;
  sensor_msgs::msg::CameraInfo info;
  info.header.stamp = mantis::Time(stamp).to_msg();
  info.width = 640;
  info.height = 480;
  info.k = {sp.fx, 0, 319.5, 0, sp.fx, 239.5, 0, 0, 1};
  info_pub->publish(info);
  ASSERT_TRUE(spin_until(ex, [&] {return probe->count_subscribers("/fusion/planes") > 0;}, 10s));
  const det::ModelSet models = det::ModelSet::load(kModels);
  // The node reads /scanner/depth only when its detectors do (return features, no-return channel).
  const bool returns = models.needs_scanner_depth("combined");
  if (returns) {
    ASSERT_TRUE(spin_until(ex, [&] {return probe->count_subscribers("/scanner/depth") > 0;}, 10s));
  }
  for (int i = 0; i < 5; ++i) {ex.spin_once(10ms);}
  EXPECT_EQ(probe->count_subscribers("/scanner/depth") > 0, returns);
  // The scanner's own depth: the scene's, without a laser return on the left tenth.
  cv::Mat scan = scene.depth.clone();
  scan.colRange(0, 64).setTo(std::numeric_limits<float>::quiet_NaN());
  auto planes = std::make_unique<mantis_msgs::msg::PlaneArray>();
  planes->header.stamp = mantis::Time(stamp).to_msg();
  planes->floor_index = -1;
  image_pub->publish(to_image(scene.image, "mono8", stamp));
  depth_pub->publish(to_image(scene.depth, "32FC1", stamp));
  planes_pub->publish(std::move(planes));
  if (returns) {
    // The fusion's topics came first: the scene waits for its /scanner/depth.
    EXPECT_FALSE(spin_until(ex, [&] {return node->scenes() > 0;}, 2s));
    EXPECT_FALSE(d2);
  }
  scan_pub->publish(to_image(scan, "32FC1", stamp));
  ASSERT_TRUE(spin_until(ex, [&] {return d2 && d3 && base;}, 120s));

  det::SceneInput in;
  in.image = scene.image;
  in.depth = scene.depth;
  in.intrinsics = {sp.fx, sp.fx, 319.5, 239.5};
  in.scanner_depth = scan;
  const auto expected = models.detect(in, "combined");
  const auto expected_base = models.detect(in, "patch_2d");
  EXPECT_EQ(mantis::Time(d2->header.stamp).nanoseconds(), stamp);
  EXPECT_EQ(d2->header.frame_id, "camera_optical_frame");
  ASSERT_EQ(d2->detections.size(), expected.size());
  // The image-only baseline ran once, on the node's worker thread, and gave the library's result.
  EXPECT_EQ(node->baselines_computed(), 1u);
  ASSERT_EQ(base->detections.size(), expected_base.size());
  for (size_t i = 0; i < expected_base.size(); ++i) {
    EXPECT_EQ(base->detections[i].results[0].hypothesis.class_id, expected_base[i].class_name);
    EXPECT_DOUBLE_EQ(base->detections[i].results[0].hypothesis.score, expected_base[i].probability);
  }
  for (size_t i = 0; i < expected.size(); ++i) {
    const auto & m = d2->detections[i];
    ASSERT_EQ(m.results.size(), 1u);
    EXPECT_EQ(m.results[0].hypothesis.class_id, expected[i].class_name);
    EXPECT_DOUBLE_EQ(m.results[0].hypothesis.score, expected[i].probability);
    EXPECT_DOUBLE_EQ(m.bbox.size_x, expected[i].box.w);
    EXPECT_DOUBLE_EQ(m.bbox.center.position.x, expected[i].box.x + 0.5 * expected[i].box.w);
  }
  // Every 3-D detection lies at a depth the scene has (objects 0.55-0.73 m, wall 2 m).
  EXPECT_LE(d3->detections.size(), d2->detections.size());
  for (const auto & m : d3->detections) {
    EXPECT_GT(m.bbox.center.position.z, 0.5);
    EXPECT_LT(m.bbox.center.position.z, 2.5);
  }
  ex.remove_node(probe);
  ex.remove_node(node);
}

}  // namespace
