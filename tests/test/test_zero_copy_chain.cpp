// Zero-copy through the perception chain in one process: SimWorld -> ScannerDriver -> FusionNode
// built directly with intra-process communication on one executor. The stripe frames reach the
// driver as the objects the simulator published, the ambient camera image and the scanner depth
// reach FusionNode (and a probe node) as the objects the driver published -- as does the organised
// cloud /scanner/points at a FusionNode with input = points, which fuses exactly what the depth
// input gives -- and FusionNode
// serialises nothing until a subscriber outside the process (a second DDS participant) appears.
#include <gtest/gtest.h>

#include <chrono>
#include <memory>
#include <mutex>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "mantis_fusion/components/fusion_node.hpp"
#include "mantis_msgs/msg/plane_array.hpp"
#include "mantis_msgs/msg/stripe_frame.hpp"
#include "mantis_msgs/srv/scan.hpp"
#include "mantis_scanner/components/scanner_driver.hpp"
#include "mantis_sim/components/sim_world.hpp"
#include "sensor_msgs/msg/image.hpp"
#include "sensor_msgs/msg/point_cloud2.hpp"
#include "vision_msgs/msg/detection2_d_array.hpp"
#include "system_support.hpp"

using namespace std::chrono_literals;
using mantis_system_tests::eventually;
using Image = sensor_msgs::msg::Image;
using PointCloud2 = sensor_msgs::msg::PointCloud2;
using StripeFrame = mantis_msgs::msg::StripeFrame;

namespace
{

constexpr uint32_t kSweepFrames = 60;

/// Holds on to every message it receives, so that no address can be reused while the test runs.
template<class T>
struct Kept
{
  std::mutex mutex;
  std::vector<std::shared_ptr<const T>> messages;

  void add(std::shared_ptr<const T> m)
  {
    std::lock_guard<std::mutex> lock(mutex);
    messages.push_back(std::move(m));
  }
  size_t size()
  {
    std::lock_guard<std::mutex> lock(mutex);
    return messages.size();
  }
  std::vector<const void *> addresses()
  {
    std::lock_guard<std::mutex> lock(mutex);
    std::vector<const void *> out;
    for (const auto & m : messages) {out.push_back(m.get());}
    return out;
  }
};

/// Fails for every topic `node` serialised a message on, except the transient-local ones whose
/// history DDS keeps for late joiners (/rosout log lines, /tf_static): those are always
/// serialised, a known limitation of the runtime.
void expect_nothing_serialised(const mantis::Node & node)
{
  for (const auto & [topic, count] : node.serialization_counts()) {
    if (topic == "/rosout" || topic == "/tf_static") {continue;}
    ADD_FAILURE() << node.get_name() << " serialised " << count << " message(s) on " << topic
                  << " with no subscriber outside the process";
  }
}

class ZeroCopyChain : public ::testing::Test
{
protected:
  static void SetUpTestSuite() {mantis_system_tests::isolate_domain(60);}

  /// Builds the chain (with the DetectorNode from the component index when asked; with a second
  /// FusionNode fed by the organised cloud, its outputs remapped to /fusion_points/*, when asked)
  /// and spins it.
  void build(bool with_detector = false, bool with_cloud_fusion = false)
  {
    ctx_ = mantis::Context::make();
    const auto opts = [this] {
        return mantis::NodeOptions().context(ctx_).use_intra_process_comms(true);
      };
    sim_ = std::make_shared<mantis_sim::SimWorld>(opts()
        .append_parameter_override("sweep_frames", int64_t{kSweepFrames})
        .append_parameter_override("render_threads", int64_t{1}));
    driver_ = std::make_shared<mantis_scanner::ScannerDriver>(opts()
        .append_parameter_override("threads", int64_t{1}));
    fusion_ = std::make_shared<mantis_fusion::FusionNode>(opts()
        .append_parameter_override("mrf.max_cg_iterations", int64_t{20}));
    if (with_cloud_fusion) {
      cloud_fusion_ = std::make_shared<mantis_fusion::FusionNode>(opts()
          .arguments({"--ros-args", "-r", "__node:=fusion_points", "-r", "/fusion/depth:=/fusion_points/depth",
            "-r", "/fusion/normals:=/fusion_points/normals", "-r", "/fusion/points:=/fusion_points/points",
            "-r", "/fusion/planes:=/fusion_points/planes"})
          .append_parameter_override("input", std::string("points"))
          .append_parameter_override("mrf.max_cg_iterations", int64_t{20}));
    }
    if (with_detector) {
      detector_ = mantis_system_tests::load_component("mantis_detection",
          "mantis_detection::DetectorNode",
          opts().append_parameter_override("models_dir", mantis_system_tests::detector_models_dir()));
    }
    probe_ = std::make_shared<mantis::Node>("zero_copy_probe", opts());
    const auto qos = mantis::QoS(2).reliable();
    frame_sub_ = probe_->create_subscription<StripeFrame>("/scanner/stripe_frames",
        mantis::QoS(kSweepFrames + 8).reliable(),
        [this](std::shared_ptr<const StripeFrame> m) {frames_.add(std::move(m));});
    depth_sub_ = probe_->create_subscription<Image>("/scanner/depth", qos,
        [this](std::shared_ptr<const Image> m) {depths_.add(std::move(m));});
    image_sub_ = probe_->create_subscription<Image>("/camera/image_raw", qos,
        [this](std::shared_ptr<const Image> m) {images_.add(std::move(m));});
    points_sub_ = probe_->create_subscription<PointCloud2>("/scanner/points", qos,
        [this](std::shared_ptr<const PointCloud2> m) {clouds_.add(std::move(m));});
    fused_sub_ = probe_->create_subscription<Image>("/fusion/depth", qos,
        [this](std::shared_ptr<const Image> m) {fused_.add(std::move(m));});
    if (cloud_fusion_) {
      cloud_fused_sub_ = probe_->create_subscription<Image>("/fusion_points/depth", qos,
          [this](std::shared_ptr<const Image> m) {cloud_fused_.add(std::move(m));});
      planes_sub_ = probe_->create_subscription<mantis_msgs::msg::PlaneArray>("/fusion/planes", qos,
          [this](std::shared_ptr<const mantis_msgs::msg::PlaneArray> m) {planes_.add(std::move(m));});
      cloud_planes_sub_ = probe_->create_subscription<mantis_msgs::msg::PlaneArray>("/fusion_points/planes", qos,
          [this](std::shared_ptr<const mantis_msgs::msg::PlaneArray> m) {cloud_planes_.add(std::move(m));});
    }
    scan_ = probe_->create_client<mantis_msgs::srv::Scan>("/scanner_driver/scan");
    spin_ = std::make_unique<mantis_system_tests::BackgroundSpin>(ctx_);
    for (const auto & n : std::vector<std::shared_ptr<mantis::Node>>{sim_, driver_, fusion_, probe_}) {
      spin_->add(n);
    }
    if (cloud_fusion_) {
      spin_->add(cloud_fusion_);
    }
    if (detector_.node) {
      spin_->add(detector_.node);
      detections_sub_ = probe_->create_subscription<vision_msgs::msg::Detection2DArray>("/detections",
          mantis::QoS(10).reliable(),
          [this](std::shared_ptr<const vision_msgs::msg::Detection2DArray> m) {detections_.add(std::move(m));});
    }
    spin_->start();
  }

  void TearDown() override
  {
    if (spin_) {spin_->stop();}
    if (ctx_) {ctx_->shutdown("test done");}
  }

  /// Asks the driver for one sweep and waits until FusionNode has fused `fused_before + 1` frames.
  void sweep_and_fuse(uint64_t fused_before)
  {
    ASSERT_TRUE(scan_->wait_for_service(10s)) << "/scanner_driver/scan not available";
    auto reply = scan_->async_send_request(mantis_msgs::srv::Scan::Request{});
    ASSERT_EQ(reply.wait_for(20s), std::future_status::ready) << "no reply from /scanner_driver/scan";
    ASSERT_TRUE(reply.get()->success) << reply.get()->message;
    ASSERT_TRUE(eventually([&] {return fusion_->frames() > fused_before;}, 60s))
      << "FusionNode fused no frame (driver received " << driver_->received_frame_addresses().size()
      << " stripe frames)";
    ASSERT_TRUE(eventually([&] {return fused_.size() > fused_before;}, 10s));
  }

  std::shared_ptr<mantis::Context> ctx_;
  std::shared_ptr<mantis_sim::SimWorld> sim_;
  std::shared_ptr<mantis_scanner::ScannerDriver> driver_;
  std::shared_ptr<mantis_fusion::FusionNode> fusion_;
  std::shared_ptr<mantis_fusion::FusionNode> cloud_fusion_;  ///< input = points
  Kept<Image> cloud_fused_;
  Kept<mantis_msgs::msg::PlaneArray> planes_, cloud_planes_;
  std::shared_ptr<mantis::Subscription<Image>> cloud_fused_sub_;
  std::shared_ptr<mantis::Subscription<mantis_msgs::msg::PlaneArray>> planes_sub_, cloud_planes_sub_;
  mantis::components::NodeInstance detector_;
  std::shared_ptr<mantis::Node> probe_;
  Kept<StripeFrame> frames_;
  Kept<vision_msgs::msg::Detection2DArray> detections_;
  std::shared_ptr<mantis::Subscription<vision_msgs::msg::Detection2DArray>> detections_sub_;
  Kept<Image> depths_, images_, fused_;
  Kept<PointCloud2> clouds_;
  std::shared_ptr<mantis::Subscription<StripeFrame>> frame_sub_;
  std::shared_ptr<mantis::Subscription<Image>> depth_sub_, image_sub_, fused_sub_;
  std::shared_ptr<mantis::Subscription<PointCloud2>> points_sub_;
  std::shared_ptr<mantis::Client<mantis_msgs::srv::Scan>> scan_;
  std::unique_ptr<mantis_system_tests::BackgroundSpin> spin_;
};

}  // namespace

TEST_F(ZeroCopyChain, ConsumersGetThePublishedObjectsAndNothingIsSerialised)
{
  build();
  ASSERT_NO_FATAL_FAILURE(sweep_and_fuse(0));

  // Stripe frames: simulator -> driver (and the probe), one ambient frame + kSweepFrames laser frames.
  const std::vector<const void *> published = sim_->published_frame_addresses();
  const std::vector<const void *> received = driver_->received_frame_addresses();
  ASSERT_EQ(published.size(), kSweepFrames + 1);
  EXPECT_EQ(received, published) << "ScannerDriver did not get the StripeFrame objects SimWorld published";
  ASSERT_TRUE(eventually([&] {return frames_.size() == published.size();}, 5s));
  EXPECT_EQ(frames_.addresses(), published);
  // The probe keeps every frame alive, so the addresses are distinct objects, not reused memory.
  EXPECT_EQ(std::set<const void *>(published.begin(), published.end()).size(), published.size());

  // Driver -> FusionNode: the ambient image and the depth image FusionNode fused are the objects
  // the probe received from the driver.
  ASSERT_EQ(depths_.size(), 1u);
  ASSERT_EQ(images_.size(), 1u);
  ASSERT_EQ(clouds_.size(), 1u);
  EXPECT_EQ(fusion_->last_depth_address(), depths_.addresses()[0]);
  EXPECT_EQ(fusion_->last_image_address(), images_.addresses()[0]);
  {
    std::lock_guard<std::mutex> lock(depths_.mutex);
    const Image & d = *depths_.messages[0];
    EXPECT_EQ(d.encoding, "32FC1");
    EXPECT_EQ(d.width, 640u);
    EXPECT_EQ(d.height, 480u);
  }

  // No subscriber outside this process: FusionNode's publishers serialised nothing, and neither
  // did the simulator's (stripe frames, /tf, /clock, ...) or the driver's (depth, cloud, image).
  EXPECT_EQ(fusion_->serialization_count(), 0u);
  for (const mantis::Node * n : {static_cast<const mantis::Node *>(sim_.get()),
      static_cast<const mantis::Node *>(driver_.get()), static_cast<const mantis::Node *>(fusion_.get())})
  {
    expect_nothing_serialised(*n);
  }
}

TEST_F(ZeroCopyChain, FusionFromTheCloudGetsTheCloudObjectAndFusesAsFromDepth)
{
  build(/*with_detector=*/false, /*with_cloud_fusion=*/true);
  ASSERT_NO_FATAL_FAILURE(sweep_and_fuse(0));
  ASSERT_TRUE(eventually([&] {return cloud_fusion_->frames() == 1 && cloud_fused_.size() == 1;}, 60s))
    << "the FusionNode with input = points fused no frame";
  ASSERT_TRUE(eventually([&] {return planes_.size() == 1 && cloud_planes_.size() == 1;}, 10s));

  // The cloud and the camera image it fused are the objects the driver published (the probe
  // received the same ones); it never looked at /scanner/depth.
  ASSERT_EQ(clouds_.size(), 1u);
  ASSERT_EQ(images_.size(), 1u);
  EXPECT_EQ(cloud_fusion_->last_cloud_address(), clouds_.addresses()[0]);
  EXPECT_EQ(cloud_fusion_->last_image_address(), images_.addresses()[0]);
  EXPECT_EQ(cloud_fusion_->last_depth_address(), nullptr);
  EXPECT_EQ(fusion_->last_cloud_address(), nullptr);
  EXPECT_EQ(fusion_->last_depth_address(), depths_.addresses()[0]);

  // Same fused depth (bit for bit, fixed MRF iterations) and the same planes as from the depth image.
  {
    std::lock_guard<std::mutex> a(fused_.mutex), b(cloud_fused_.mutex);
    const Image & from_depth = *fused_.messages.at(0);
    const Image & from_cloud = *cloud_fused_.messages.at(0);
    EXPECT_EQ(from_cloud.header.stamp.sec, from_depth.header.stamp.sec);
    EXPECT_EQ(from_cloud.header.stamp.nanosec, from_depth.header.stamp.nanosec);
    EXPECT_EQ(from_cloud.header.frame_id, from_depth.header.frame_id);
    EXPECT_EQ(from_cloud.encoding, from_depth.encoding);
    EXPECT_EQ(from_cloud.width, from_depth.width);
    EXPECT_TRUE(from_cloud.data == from_depth.data) << "fused depth differs between depth and cloud input";
  }
  {
    std::lock_guard<std::mutex> a(planes_.mutex), b(cloud_planes_.mutex);
    const auto & p = *planes_.messages.at(0);
    const auto & q = *cloud_planes_.messages.at(0);
    EXPECT_EQ(q.floor_index, p.floor_index);
    ASSERT_EQ(q.planes.size(), p.planes.size());
    ASSERT_FALSE(p.planes.empty());
    for (size_t i = 0; i < p.planes.size(); ++i) {
      EXPECT_EQ(q.planes[i].coefficients, p.planes[i].coefficients) << "plane " << i;
      EXPECT_EQ(q.planes[i].inlier_count, p.planes[i].inlier_count) << "plane " << i;
    }
    EXPECT_TRUE(q.label_image.data == p.label_image.data);
  }
  // Still nothing serialised: both fusion nodes' inputs are intra-process.
  EXPECT_EQ(cloud_fusion_->serialization_count(), 0u);
  expect_nothing_serialised(*cloud_fusion_);
  expect_nothing_serialised(*driver_);
}

TEST(FusionNodeInput, AnUnknownInputIsAConstructionErrorNamingTheParameter)
{
  mantis_system_tests::isolate_domain(61);
  auto ctx = mantis::Context::make();
  try {
    mantis_fusion::FusionNode bad(mantis::NodeOptions().context(ctx)
      .append_parameter_override("input", std::string("cloud")));
    ADD_FAILURE() << "FusionNode accepted input = cloud";
  } catch (const std::invalid_argument & e) {
    EXPECT_NE(std::string(e.what()).find("'input'"), std::string::npos) << e.what();
  }
  ctx->shutdown("test done");
}

TEST_F(ZeroCopyChain, AnOutsideSubscriberMakesFusionSerialiseOncePerMessage)
{
  build();
  ASSERT_NO_FATAL_FAILURE(sweep_and_fuse(0));
  EXPECT_EQ(fusion_->serialization_count(), 0u);

  // A second Context is a second DDS participant: to the publishers it is another process.
  const size_t subscribers_before = probe_->count_subscribers("/fusion/depth");
  auto outside_ctx = mantis::Context::make();
  auto outside = std::make_shared<mantis::Node>("outside_listener",
      mantis::NodeOptions().context(outside_ctx));
  Kept<Image> outside_fused;
  auto sub = outside->create_subscription<Image>("/fusion/depth", mantis::QoS(2).reliable(),
      [&](std::shared_ptr<const Image> m) {outside_fused.add(std::move(m));});
  mantis_system_tests::BackgroundSpin outside_spin(outside_ctx);
  outside_spin.add(outside);
  outside_spin.start();
  ASSERT_TRUE(eventually([&] {return probe_->count_subscribers("/fusion/depth") > subscribers_before;}, 10s))
    << "the outside subscription never appeared in the graph";

  ASSERT_NO_FATAL_FAILURE(sweep_and_fuse(1));
  ASSERT_TRUE(eventually([&] {return outside_fused.size() == 1;}, 10s));
  // Only /fusion/depth has an outside reader: exactly one serialisation for one fused frame.
  EXPECT_EQ(fusion_->serialization_count(), 1u);
  {
    std::lock_guard<std::mutex> a(outside_fused.mutex), b(fused_.mutex);
    const Image & remote = *outside_fused.messages[0];
    const Image & local = *fused_.messages.back();
    EXPECT_NE(static_cast<const void *>(&remote), static_cast<const void *>(&local));
    EXPECT_EQ(remote.data, local.data);
  }
  outside_spin.stop();
  outside_ctx->shutdown("test done");
}

TEST_F(ZeroCopyChain, TheDetectorConsumesFusionOutputInProcess)
{
  if (mantis_system_tests::detector_models_dir().empty()) {
    GTEST_SKIP() << "no trained detector models (manifest.yaml in " MANTIS_WORKSPACE_MODELS_DIR " or "
      MANTIS_INSTALLED_MODELS_DIR "; or set MANTIS_TEST_MODELS_DIR)";
  }
  build(/*with_detector=*/true);
  // Two sweeps: the second scene is detected whether or not the first one was (see the next test).
  ASSERT_NO_FATAL_FAILURE(sweep_and_fuse(0));
  ASSERT_NO_FATAL_FAILURE(sweep_and_fuse(1));
  const auto second_stamp = [&] {
      std::lock_guard<std::mutex> lock(depths_.mutex);
      return depths_.messages.at(1)->header.stamp;
    }();
  // The second scene's detections: same stamp as the second depth image.
  ASSERT_TRUE(eventually([&] {
      std::lock_guard<std::mutex> lock(detections_.mutex);
      for (const auto & d : detections_.messages) {
        if (d->header.stamp.sec == second_stamp.sec && d->header.stamp.nanosec == second_stamp.nanosec) {
          return true;
        }
      }
      return false;
    }, 60s)) << "no /detections for the second scan";
  // The detector's subscriptions to /camera/image_raw, /fusion/depth and /fusion/planes are
  // intra-process: were one of them a DDS reader, FusionNode would have serialised for it.
  EXPECT_EQ(fusion_->serialization_count(), 0u);
  // Nor did the detector serialise its /detections, /detections_3d, /detections_baseline.
  expect_nothing_serialised(*detector_.node);
}

TEST_F(ZeroCopyChain, TheDetectorDetectsTheFirstScanOfAFreshPipeline)
{
  if (mantis_system_tests::detector_models_dir().empty()) {
    GTEST_SKIP() << "no trained detector models (manifest.yaml in " MANTIS_WORKSPACE_MODELS_DIR " or "
      MANTIS_INSTALLED_MODELS_DIR "; or set MANTIS_TEST_MODELS_DIR)";
  }
  build(/*with_detector=*/true);
  ASSERT_NO_FATAL_FAILURE(sweep_and_fuse(0));
  // The driver publishes camera_info after the images; a consumer must not drop the scene that
  // completes before the first camera_info (FusionNode keeps it until the info arrives).
  EXPECT_TRUE(eventually([&] {return detections_.size() == 1;}, 30s))
    << "the first scan of a fresh pipeline produced no /detections";
}
