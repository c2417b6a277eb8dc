// Recorded-data playback: a live sweep of SimWorld -> ScannerDriver -> FusionNode is recorded
// (raw stripe frames, the camera topics and tf) with the bag recorder; the bag is then played into
// a fresh ScannerDriver + FusionNode without the simulator. The depth images of both stages, and
// the camera image the driver republishes, must be bit-identical to the live run's; with the
// DetectorNode in the chain (when trained models exist), so must the detections.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "mantis_bag/bag_reader.hpp"
#include "mantis_bag/player.hpp"
#include "mantis_bag/recorder.hpp"
#include "mantis_fusion/components/fusion_node.hpp"
#include "mantis_interfaces/serialization.hpp"
#include "mantis_msgs/srv/scan.hpp"
#include "mantis_scanner/components/scanner_driver.hpp"
#include "mantis_sim/components/sim_world.hpp"
#include "sensor_msgs/msg/image.hpp"
#include "system_support.hpp"
#include "tf2_msgs/msg/tf_message.hpp"
#include "vision_msgs/msg/detection2_d_array.hpp"
#include "vision_msgs/msg/detection3_d_array.hpp"

using namespace std::chrono_literals;
using mantis_system_tests::eventually;
using Image = sensor_msgs::msg::Image;
using Detection2DArray = vision_msgs::msg::Detection2DArray;
using Detection3DArray = vision_msgs::msg::Detection3DArray;

namespace
{

constexpr uint32_t kSweepFrames = 150;
const std::vector<std::string> kRecorded = {"/scanner/stripe_frames", "/camera/image_raw",
  "/camera/camera_info", "/tf", "/tf_static"};
// Played back: the sensor data the driver consumes, and tf. The camera topics are the driver's
// own outputs (the ambient image travels inside the stripe frames), so they are compared, not fed.
const std::vector<std::string> kPlayed = {"/scanner/stripe_frames", "/tf", "/tf_static"};

/// What one run of the chain produced: the latest message of each output, and how many scans
/// the driver and FusionNode published.
struct RunOutput
{
  std::shared_ptr<const Image> scanner_depth, fusion_depth, camera_image;
  size_t scanner_depths = 0, fusion_depths = 0;
  std::shared_ptr<const Detection2DArray> detections, detections_baseline;
  std::shared_ptr<const Detection3DArray> detections_3d;
  size_t stripe_frames_received = 0;
};

/// ScannerDriver + FusionNode (+ DetectorNode) + a probe keeping their latest outputs, in one
/// Context (+ SimWorld for the live run).
struct Chain
{
  std::shared_ptr<mantis::Context> ctx = mantis::Context::make();
  std::shared_ptr<mantis_sim::SimWorld> sim;
  std::shared_ptr<mantis_scanner::ScannerDriver> driver;
  std::shared_ptr<mantis_fusion::FusionNode> fusion;
  mantis::components::NodeInstance detector;
  std::shared_ptr<mantis::Node> probe;
  std::mutex mutex;
  RunOutput out;
  std::vector<std::shared_ptr<mantis::SubscriptionBase>> subs;
  std::unique_ptr<mantis_system_tests::BackgroundSpin> spin;

  Chain(bool with_simulator, bool with_detector)
  {
    const auto opts = [this] {return mantis::NodeOptions().context(ctx).use_intra_process_comms(true);};
    if (with_simulator) {
      sim = std::make_shared<mantis_sim::SimWorld>(opts()
          .append_parameter_override("sweep_frames", int64_t{kSweepFrames})
          .append_parameter_override("render_threads", int64_t{1})
          // Half speed: the recorder (its own executor, keep_last 100 readers) keeps up on a
          // loaded machine, so the bag holds every frame.
          .append_parameter_override("real_time_factor", 0.5));
    }
    driver = std::make_shared<mantis_scanner::ScannerDriver>(opts()
        .append_parameter_override("threads", int64_t{1}));
    // An iteration budget: the fused depth depends on the inputs only, not on the machine's speed.
    fusion = std::make_shared<mantis_fusion::FusionNode>(opts()
        .append_parameter_override("mrf.max_cg_iterations", int64_t{30}));
    if (with_detector) {
      // The detector's library exports no CMake target: constructed from the component index.
      detector = mantis_system_tests::load_component("mantis_detection", "mantis_detection::DetectorNode",
          opts().append_parameter_override("models_dir", mantis_system_tests::detector_models_dir()));
    }
    probe = std::make_shared<mantis::Node>("playback_probe", opts());
    const auto qos = mantis::QoS(2).reliable();
    const auto keep = [this](auto & slot, size_t * count = nullptr) {
        return [this, &slot, count](typename std::remove_reference_t<decltype(slot)> m) {
                 std::lock_guard<std::mutex> lock(mutex);
                 slot = std::move(m);
                 if (count) {++*count;}
               };
      };
    subs.push_back(probe->create_subscription<Image>("/scanner/depth", qos,
        keep(out.scanner_depth, &out.scanner_depths)));
    subs.push_back(probe->create_subscription<Image>("/fusion/depth", qos,
        keep(out.fusion_depth, &out.fusion_depths)));
    subs.push_back(probe->create_subscription<Image>("/camera/image_raw", qos, keep(out.camera_image)));
    if (with_detector) {
      const auto dq = mantis::QoS(10).reliable();
      subs.push_back(probe->create_subscription<Detection2DArray>("/detections", dq, keep(out.detections)));
      subs.push_back(probe->create_subscription<Detection3DArray>("/detections_3d", dq,
          keep(out.detections_3d)));
      subs.push_back(probe->create_subscription<Detection2DArray>("/detections_baseline", dq,
          keep(out.detections_baseline)));
    }
    // tf consumers, so that the player has a subscriber for every topic it plays.
    for (const char * t : {"/tf", "/tf_static"}) {
      subs.push_back(probe->create_subscription<tf2_msgs::msg::TFMessage>(t,
          mantis::QoS(100).reliable(), [](std::shared_ptr<const tf2_msgs::msg::TFMessage>) {}));
    }
    spin = std::make_unique<mantis_system_tests::BackgroundSpin>(ctx);
    if (sim) {spin->add(sim);}
    if (detector.node) {spin->add(detector.node);}
    for (const auto & n : std::vector<std::shared_ptr<mantis::Node>>{driver, fusion, probe}) {spin->add(n);}
  }

  ~Chain()
  {
    spin->stop();
    ctx->shutdown("test done");
  }

  /// `scans` scans fused.
  bool fused(size_t scans)
  {
    std::lock_guard<std::mutex> lock(mutex);
    return out.scanner_depths == scans && out.fusion_depths == scans && out.camera_image;
  }

  /// `scans` scans fused, and (with the detector) the last one's detections in.
  bool complete(size_t scans)
  {
    if (!fused(scans)) {return false;}
    std::lock_guard<std::mutex> lock(mutex);
    if (!detector.node) {return true;}
    const auto & stamp = out.fusion_depth->header.stamp;
    const auto same = [&](const auto & m) {
        return m && m->header.stamp.sec == stamp.sec && m->header.stamp.nanosec == stamp.nanosec;
      };
    return same(out.detections) && same(out.detections_3d) && same(out.detections_baseline);
  }

  RunOutput result()
  {
    std::lock_guard<std::mutex> lock(mutex);
    RunOutput r = out;
    r.stripe_frames_received = driver->received_frame_addresses().size();
    return r;
  }
};

size_t finite_pixels(const Image & depth)
{
  size_t n = 0;
  for (size_t i = 0; i + 4 <= depth.data.size(); i += 4) {
    float v;
    std::memcpy(&v, depth.data.data() + i, 4);
    n += std::isfinite(v) ? 1 : 0;
  }
  return n;
}

void expect_bit_identical(const Image & live, const Image & played, const std::string & what)
{
  EXPECT_EQ(live.header.stamp.sec, played.header.stamp.sec) << what;
  EXPECT_EQ(live.header.stamp.nanosec, played.header.stamp.nanosec) << what;
  EXPECT_EQ(live.header.frame_id, played.header.frame_id) << what;
  EXPECT_EQ(live.encoding, played.encoding) << what;
  ASSERT_EQ(live.width, played.width) << what;
  ASSERT_EQ(live.height, played.height) << what;
  ASSERT_EQ(live.data.size(), played.data.size()) << what;
  size_t differing = 0;
  for (size_t i = 0; i < live.data.size(); ++i) {differing += live.data[i] != played.data[i] ? 1 : 0;}
  EXPECT_EQ(std::memcmp(live.data.data(), played.data.data(), live.data.size()), 0)
    << what << ": " << differing << " of " << live.data.size() << " bytes differ";
}

/// The CDR bytes of a message: equal bytes = the same message, field by field.
template<class T>
std::vector<uint8_t> cdr(const T & msg)
{
  std::vector<uint8_t> bytes;
  const auto status = mantis_interfaces::serialize(msg, bytes);
  EXPECT_TRUE(status.ok()) << status.message();
  return bytes;
}

/// Records `sweeps` live sweeps and plays them back; returns both runs' outputs (of the last scan).
void live_and_playback(bool with_detector, size_t sweeps, RunOutput & live, RunOutput & played)
{
  // ~140 MB of uncompressed frames: removed when the test ends, passed or not.
  const std::filesystem::path bag = std::filesystem::path(MANTIS_TEST_BINARY_DIR) / "playback_bag";
  std::filesystem::remove_all(bag);
  struct RemoveBag
  {
    std::filesystem::path path;
    ~RemoveBag() {std::filesystem::remove_all(path);}
  } remove_bag{bag};

  // ---- live: simulator, driver, fusion, and the recorder on its own executor
  {
    Chain chain(/*with_simulator=*/true, with_detector);
    auto rec_node = std::make_shared<mantis::Node>("playback_recorder",
        mantis::NodeOptions().context(chain.ctx));
    mantis_bag::RecorderOptions ro;
    ro.topics = kRecorded;
    ro.writer.uri = bag;
    ro.discovery_period = 100ms;
    mantis_bag::Recorder recorder(rec_node, ro);
    mantis_system_tests::BackgroundSpin rec_spin(chain.ctx);
    rec_spin.add(rec_node);
    recorder.start();
    rec_spin.start();
    chain.spin->start();
    ASSERT_TRUE(eventually([&] {return recorder.subscribed_topics().size() == kRecorded.size();}, 20s))
      << "the recorder subscribed to " << recorder.subscribed_topics().size() << " of "
      << kRecorded.size() << " topics";
    // tf flowing into the bag shows the recorder's readers are matched before the sweep starts.
    ASSERT_TRUE(eventually([&] {
        const auto c = recorder.message_counts();
        return c.count("/tf") && c.at("/tf") > 0 && c.count("/tf_static") && c.at("/tf_static") > 0;
      }, 20s));

    auto scan = chain.probe->create_client<mantis_msgs::srv::Scan>("/scanner_driver/scan");
    ASSERT_TRUE(scan->wait_for_service(10s));
    for (size_t i = 1; i <= sweeps; ++i) {
      auto reply = scan->async_send_request(mantis_msgs::srv::Scan::Request{});
      ASSERT_EQ(reply.wait_for(20s), std::future_status::ready);
      ASSERT_TRUE(reply.get()->success) << reply.get()->message;
      ASSERT_TRUE(eventually([&] {return chain.fused(i);}, 90s)) << "the live run did not fuse scan " << i;
    }
    ASSERT_TRUE(eventually([&] {return chain.complete(sweeps);}, 60s))
      << "the live run did not complete its last scan";
    ASSERT_TRUE(eventually([&] {
        const auto c = recorder.message_counts();
        return c.count("/scanner/stripe_frames") &&
        c.at("/scanner/stripe_frames") == sweeps * (kSweepFrames + 1) &&
        c.count("/camera/image_raw") && c.at("/camera/image_raw") == sweeps;
      }, 20s)) << "the bag does not hold every sweep";
    recorder.stop();
    EXPECT_EQ(recorder.write_errors(), 0u);
    live = chain.result();
    rec_spin.stop();
  }
  ASSERT_EQ(live.stripe_frames_received, kSweepFrames + 1);
  ASSERT_GT(finite_pixels(*live.scanner_depth), 20000u) << "the live sweep measured too little to compare";

  // The bag as written: the whole sweep and the camera image of it.
  {
    mantis_bag::BagReader reader;
    reader.open(bag);
    std::map<std::string, uint64_t> counts;
    for (const auto & t : reader.metadata().topics_with_message_count) {
      counts[t.topic_metadata.name] = t.message_count;
    }
    EXPECT_EQ(counts["/scanner/stripe_frames"], sweeps * (kSweepFrames + 1));
    EXPECT_EQ(counts["/camera/image_raw"], sweeps);
    EXPECT_GE(counts["/tf_static"], 1u);
  }

  // ---- playback: no simulator; the player feeds the driver
  {
    Chain chain(/*with_simulator=*/false, with_detector);
    auto player_node = std::make_shared<mantis::Node>("playback_player",
        mantis::NodeOptions().context(chain.ctx));
    mantis_bag::PlayerOptions po;
    po.uri = bag;
    po.topics = kPlayed;
    po.rate = 0.5;   // headroom for a busy machine: every frame must reach the driver
    po.wait_for_subscribers = 1;
    mantis_bag::Player player(player_node, po);
    chain.spin->start();
    const mantis_bag::PlaybackStats stats = player.play();
    EXPECT_EQ(stats.per_topic.count("/scanner/stripe_frames") ?
      stats.per_topic.at("/scanner/stripe_frames") : 0u, sweeps * (kSweepFrames + 1));
    ASSERT_TRUE(eventually([&] {return chain.complete(sweeps);}, 90s))
      << "playback did not complete " << sweeps << " scan(s)";
    played = chain.result();
  }
  ASSERT_EQ(played.stripe_frames_received, kSweepFrames + 1);
}

}  // namespace

TEST(BagPlayback, PlayingTheRecordedSweepGivesBitIdenticalDepth)
{
  mantis_system_tests::isolate_domain(90);
  RunOutput live, played;
  ASSERT_NO_FATAL_FAILURE(live_and_playback(/*with_detector=*/false, /*sweeps=*/1, live, played));
  expect_bit_identical(*live.camera_image, *played.camera_image, "/camera/image_raw");
  expect_bit_identical(*live.scanner_depth, *played.scanner_depth, "/scanner/depth");
  expect_bit_identical(*live.fusion_depth, *played.fusion_depth, "/fusion/depth");
}

TEST(BagPlayback, PlayingTheRecordedSweepGivesTheSameDetections)
{
  if (mantis_system_tests::detector_models_dir().empty()) {
    GTEST_SKIP() << "no trained detector models (manifest.yaml in " MANTIS_WORKSPACE_MODELS_DIR " or "
      MANTIS_INSTALLED_MODELS_DIR "; or set MANTIS_TEST_MODELS_DIR)";
  }
  mantis_system_tests::isolate_domain(90);
  RunOutput live, played;
  // Two scans, the second compared: the comparison holds whether or not the detector handles the
  // first scene of a fresh pipeline (test_zero_copy_chain checks that separately).
  ASSERT_NO_FATAL_FAILURE(live_and_playback(/*with_detector=*/true, /*sweeps=*/2, live, played));
  expect_bit_identical(*live.fusion_depth, *played.fusion_depth, "/fusion/depth");
  ASSERT_TRUE(live.detections && played.detections);
  EXPECT_EQ(cdr(*live.detections), cdr(*played.detections)) << "/detections differ";
  EXPECT_EQ(cdr(*live.detections_3d), cdr(*played.detections_3d)) << "/detections_3d differ";
  EXPECT_EQ(cdr(*live.detections_baseline), cdr(*played.detections_baseline))
    << "/detections_baseline differ";
  // Something was detected, so the comparison is not between two empty arrays.
  EXPECT_GT(live.detections->detections.size() + live.detections_baseline->detections.size(), 0u);
  std::cout << "detections: " << live.detections->detections.size() << " (baseline "
            << live.detections_baseline->detections.size() << ", 3-D "
            << live.detections_3d->detections.size() << ")\n";
}
