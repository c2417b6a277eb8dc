// Recorder / Player against the live runtime (loopback only, domain from the pid).
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "mantis_bag/bag_reader.hpp"
#include "mantis_bag/player.hpp"
#include "mantis_bag/recorder.hpp"
#include "mantis_bag/recorder_node.hpp"
#include "mantis_container/component.hpp"
#include "mantis_runtime/context.hpp"
#include "mantis_runtime/executor.hpp"
#include "mantis_runtime/node.hpp"
#include "sensor_msgs/msg/image.hpp"
#include "std_msgs/msg/string.hpp"
#include "tf2_msgs/msg/tf_message.hpp"

extern char ** environ;

namespace fs = std::filesystem;
using namespace std::chrono_literals;

namespace
{

std::uint32_t test_domain()
{
  return 1 + static_cast<std::uint32_t>(getpid()) % 200;
}

std::shared_ptr<mantis::Context> make_context()
{
  mantis::InitOptions o;
  o.domain_id = test_domain();
  o.localhost_only = true;
  o.install_signal_handlers = false;
  return mantis::Context::make({"test_record_play"}, o);
}

std::shared_ptr<mantis::Node> make_node(const std::shared_ptr<mantis::Context> & ctx,
  const std::string & name)
{
  return std::make_shared<mantis::Node>(name, mantis::NodeOptions().context(ctx)
           .enable_rosout(false).start_parameter_event_publisher(false)
           .start_parameter_services(false));
}

/// Spins one node on its own thread until destroyed.
struct Spinner
{
  Spinner(const std::shared_ptr<mantis::Context> & ctx, std::shared_ptr<mantis::Node> n)
  : node(std::move(n)), executor(ctx)
  {
    executor.add_node(node);
    thread = std::thread([this] {executor.spin();});
  }
  ~Spinner()
  {
    executor.cancel();
    thread.join();
    executor.remove_node(node);
  }
  std::shared_ptr<mantis::Node> node;
  mantis::SingleThreadedExecutor executor;
  std::thread thread;
};

fs::path fresh_dir(const std::string & name)
{
  fs::path p = fs::path(MANTIS_TEST_BINARY_DIR) / "record_play" / std::to_string(getpid()) / name;
  fs::remove_all(p);
  fs::create_directories(p.parent_path());
  return p;
}

template<class Pred>
bool wait_until(Pred pred, std::chrono::milliseconds timeout)
{
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    if (pred()) {return true;}
    std::this_thread::sleep_for(5ms);
  }
  return pred();
}

/// p95 of how far a 2 ms sleep overshoots on this machine now (ms): a measure of CPU load.
mantis_bag::RecorderOptions recorder_options(
  std::vector<std::string> topics, const std::string & regex, const fs::path & uri)
{
  mantis_bag::RecorderOptions o;
  o.topics = std::move(topics);
  o.regex = regex;
  o.writer.uri = uri;
  o.progress = [](const std::string & line) {std::fprintf(stderr, "%s\n", line.c_str());};
  return o;
}

struct Stored
{
  std::string topic;
  std::vector<std::byte> data;
  std::uint64_t log_time;
  std::uint64_t publish_time;
};

std::vector<Stored> read_all(const fs::path & dir)
{
  mantis_bag::BagReader reader;
  reader.open(dir);
  auto cursor = reader.messages();
  std::vector<Stored> out;
  mantis_bag::MessageView m;
  while (true) {
    mantis_bag::Status st = cursor.next(&m);
    if (st.code() == mantis_bag::Status::Code::kEndOfData) {break;}
    EXPECT_TRUE(st.is_ok()) << st.message();
    if (!st) {break;}
    out.push_back({m.channel->topic, std::vector<std::byte>(m.data.begin(), m.data.end()),
        m.log_time, m.publish_time});
  }
  return out;
}

std::uint64_t total(const std::map<std::string, std::uint64_t> & counts)
{
  std::uint64_t n = 0;
  for (const auto & [t, c] : counts) {n += c;}
  return n;
}

const mantis_bag::TopicMetadata * find_topic(const mantis_bag::BagMetadata & meta,
  const std::string & name)
{
  for (const auto & t : meta.topics_with_message_count) {
    if (t.topic_metadata.name == name) {return &t.topic_metadata;}
  }
  return nullptr;
}

sensor_msgs::msg::Image make_image(int i)
{
  sensor_msgs::msg::Image img;
  img.header.frame_id = "camera";
  img.height = 120;
  img.width = 160;
  img.encoding = "rgb8";
  img.step = 160 * 3;
  img.data.resize(120 * 160 * 3);
  for (std::size_t k = 0; k < img.data.size(); ++k) {
    img.data[k] = static_cast<std::uint8_t>((k * 7 + static_cast<std::size_t>(i)) & 0xff);
  }
  return img;
}

}  // namespace

TEST(RecordingQos, MatchesEveryPublisher)
{
  mantis::QosProfile rel = mantis::QosProfile::default_profile();
  mantis::QosProfile be = mantis::QosProfile::sensor_data();
  mantis::QosProfile tl = rel;
  tl.durability = mantis::Durability::transient_local;
  tl.depth = 7;
  EXPECT_EQ(mantis_bag::recording_qos({rel, be}).profile().reliability,
    mantis::Reliability::best_effort);
  EXPECT_EQ(mantis_bag::recording_qos({rel}).profile().reliability, mantis::Reliability::reliable);
  EXPECT_EQ(mantis_bag::recording_qos({tl, rel}).profile().durability,
    mantis::Durability::volatile_);
  const auto q = mantis_bag::recording_qos({tl, tl}, 5).profile();
  EXPECT_EQ(q.durability, mantis::Durability::transient_local);
  EXPECT_EQ(q.depth, 7);
  // Round trip through the bag's QoS form.
  EXPECT_EQ(mantis_bag::from_bag_qos(mantis_bag::to_bag_qos(tl)), tl);
  EXPECT_EQ(mantis_bag::from_bag_qos(mantis_bag::to_bag_qos(be)), be);
}

TEST(RecordPlay, RoundTripKeepsBytesOrderAndPacing)
{
  const fs::path bag1 = fresh_dir("roundtrip_1");
  const std::vector<std::string> topics = {"/cam/image", "/chatter", "/tf"};

  // ---- first recording, from a scripted publisher in another context
  auto ctx_pub = make_context();
  auto ctx_rec = make_context();
  auto pub_node = make_node(ctx_pub, "scripted_publisher");
  auto rec_node = make_node(ctx_rec, "recorder1");
  auto img_pub = pub_node->create_publisher<sensor_msgs::msg::Image>("/cam/image", 10);
  auto str_pub = pub_node->create_publisher<std_msgs::msg::String>("/chatter", 10);
  auto tf_pub = pub_node->create_publisher<tf2_msgs::msg::TFMessage>("/tf", 100);
  Spinner rec_spin(ctx_rec, rec_node);
  mantis_bag::Recorder rec1(rec_node, recorder_options(topics, "", bag1));
  rec1.start();
  ASSERT_TRUE(img_pub->wait_for_matched(1, 10s));
  ASSERT_TRUE(str_pub->wait_for_matched(1, 10s));
  ASSERT_TRUE(tf_pub->wait_for_matched(1, 10s));

  // Events: chatter every 10 ms, tf every 20 ms (+3 ms), image every 50 ms (+7 ms), 1.2 s.
  struct Event { std::int64_t at_ms; int kind; int index; };
  std::vector<Event> events;
  for (int i = 0; i < 120; ++i) {events.push_back({10 * i, 1, i});}
  for (int i = 0; i < 60; ++i) {events.push_back({20 * i + 3, 2, i});}
  for (int i = 0; i < 24; ++i) {events.push_back({50 * i + 7, 0, i});}
  std::sort(events.begin(), events.end(), [](const Event & a, const Event & b) {
      return a.at_ms < b.at_ms;
    });
  const auto start = std::chrono::steady_clock::now() + 20ms;
  for (const auto & e : events) {
    std::this_thread::sleep_until(start + std::chrono::milliseconds(e.at_ms));
    if (e.kind == 0) {
      img_pub->publish(make_image(e.index));
    } else if (e.kind == 1) {
      std_msgs::msg::String s;
      s.data = "hello " + std::to_string(e.index);
      str_pub->publish(s);
    } else {
      tf2_msgs::msg::TFMessage tf;
      tf.transforms.resize(1);
      tf.transforms[0].header.frame_id = "odom";
      tf.transforms[0].child_frame_id = "base_link";
      tf.transforms[0].transform.translation.x = 0.01 * e.index;
      tf.transforms[0].transform.rotation.w = 1.0;
      tf_pub->publish(tf);
    }
  }
  ASSERT_TRUE(wait_until([&] {return total(rec1.message_counts()) >= events.size();}, 10s))
    << "recorded " << total(rec1.message_counts()) << " of " << events.size();
  rec1.stop();

  const auto first = read_all(bag1);
  ASSERT_EQ(first.size(), events.size());
  const std::string kind_topic[3] = {"/cam/image", "/chatter", "/tf"};
  for (std::size_t i = 0; i < events.size(); ++i) {
    EXPECT_EQ(first[i].topic, kind_topic[events[i].kind]) << "message " << i << " out of order";
  }
  {
    mantis_bag::BagReader r;
    r.open(bag1);
    const auto & meta = r.metadata();
    EXPECT_EQ(meta.message_count, events.size());
    const auto * img = find_topic(meta, "/cam/image");
    const auto * tf = find_topic(meta, "/tf");
    const auto * chat = find_topic(meta, "/chatter");
    ASSERT_TRUE(img && tf && chat);
    EXPECT_EQ(img->type, "sensor_msgs/msg/Image");
    EXPECT_EQ(tf->type, "tf2_msgs/msg/TFMessage");
    EXPECT_EQ(chat->type, "std_msgs/msg/String");
    ASSERT_EQ(tf->offered_qos_profiles.size(), 1u);
    EXPECT_EQ(tf->offered_qos_profiles[0].reliability, mantis_bag::ReliabilityPolicy::kReliable);
    EXPECT_EQ(tf->offered_qos_profiles[0].depth, 100u);
    EXPECT_EQ(tf->offered_qos_profiles[0].durability, mantis_bag::DurabilityPolicy::kVolatile);
  }

  // ---- play it back and record again: same bytes, same order, and paced by the bag's clock.
  // Pacing is checked as behaviour, not as a timing figure: sleeping never ends early, so a
  // player that follows the log times spreads the messages over (about) the recorded 1.2 s,
  // where one that bursts them out sends all of them in a few milliseconds; 90 % of the span
  // leaves room for a late first delivery on a loaded machine. How closely the replay keeps the
  // schedule is measured by mantis-bench-bag (playback lateness), not asserted here.
  auto ctx_play = make_context();
  const fs::path bag2 = fresh_dir("roundtrip_2");
  auto play_node = make_node(ctx_play, "player");
  auto rec_node2 = make_node(ctx_rec, "recorder2");
  Spinner rec_spin2(ctx_rec, rec_node2);
  mantis_bag::Recorder rec2(rec_node2, recorder_options(topics, "", bag2));
  rec2.start();
  mantis_bag::PlayerOptions po;
  po.uri = bag1;
  po.wait_for_subscribers = 1;
  po.wait_timeout = 10s;
  mantis_bag::Player player(play_node, po);
  const auto stats = player.play();
  EXPECT_EQ(stats.messages_published, events.size());
  ASSERT_TRUE(wait_until([&] {return total(rec2.message_counts()) >= events.size();}, 10s))
    << "re-recorded " << total(rec2.message_counts()) << " of " << events.size();
  rec2.stop();

  const auto second = read_all(bag2);
  ASSERT_EQ(second.size(), first.size());
  std::vector<double> diff_ms;
  for (std::size_t i = 0; i < first.size(); ++i) {
    EXPECT_EQ(second[i].topic, first[i].topic) << "message " << i;
    EXPECT_TRUE(second[i].data == first[i].data) << "message " << i << " bytes differ";
    if (i > 0) {
      const double d1 = static_cast<double>(first[i].log_time - first[i - 1].log_time);
      const double d2 = static_cast<double>(second[i].log_time - second[i - 1].log_time);
      diff_ms.push_back(std::abs(d2 - d1) / 1e6);
    }
  }
  const double span1_ms = static_cast<double>(first.back().log_time - first.front().log_time) / 1e6;
  const double span2_ms =
    static_cast<double>(second.back().log_time - second.front().log_time) / 1e6;
  EXPECT_GE(span2_ms, 0.9 * span1_ms) << "replay of a " << span1_ms << " ms recording took "
                                      << span2_ms << " ms: messages not paced by their log times";
  std::sort(diff_ms.begin(), diff_ms.end());
  std::printf("replay: span %.1f ms (recorded %.1f ms); |delta difference| over %zu deltas: "
    "p50 %.3f ms, p95 %.3f ms, max %.3f ms (printed, not asserted)\n", span2_ms, span1_ms,
    diff_ms.size(), diff_ms[diff_ms.size() / 2],
    diff_ms[static_cast<std::size_t>(0.95 * static_cast<double>(diff_ms.size() - 1))],
    diff_ms.back());
}

TEST(RecordPlay, TransientLocalTopicKeepsItsQos)
{
  const fs::path bag = fresh_dir("transient_local");
  auto ctx_pub = make_context();
  auto ctx_rec = make_context();
  auto pub_node = make_node(ctx_pub, "latcher");
  auto pub = pub_node->create_publisher<std_msgs::msg::String>("/latched",
      mantis::QoS(3).reliable().transient_local());
  for (int i = 0; i < 5; ++i) {
    std_msgs::msg::String s;
    s.data = "latched " + std::to_string(i);
    pub->publish(s);
  }
  auto rec_node = make_node(ctx_rec, "recorder_tl");
  Spinner spin(ctx_rec, rec_node);
  mantis_bag::Recorder rec(rec_node, recorder_options({"/latched"}, "", bag));
  rec.start();
  ASSERT_TRUE(wait_until([&] {return total(rec.message_counts()) >= 3;}, 10s));
  std::this_thread::sleep_for(200ms);
  rec.stop();
  EXPECT_EQ(rec.message_counts().at("/latched"), 3u);
  const auto msgs = read_all(bag);
  ASSERT_EQ(msgs.size(), 3u);
  mantis_bag::BagReader r;
  r.open(bag);
  const auto * t = find_topic(r.metadata(), "/latched");
  ASSERT_NE(t, nullptr);
  ASSERT_EQ(t->offered_qos_profiles.size(), 1u);
  EXPECT_EQ(t->offered_qos_profiles[0].durability, mantis_bag::DurabilityPolicy::kTransientLocal);
  EXPECT_EQ(t->offered_qos_profiles[0].depth, 3u);
  const auto play_qos = mantis_bag::playback_qos(t->offered_qos_profiles).profile();
  EXPECT_EQ(play_qos.durability, mantis::Durability::transient_local);
  EXPECT_EQ(play_qos.reliability, mantis::Reliability::reliable);
}

TEST(RecordPlay, TopicAppearingLaterIsRecorded)
{
  const fs::path bag = fresh_dir("late_topic");
  auto ctx_pub = make_context();
  auto ctx_rec = make_context();
  auto rec_node = make_node(ctx_rec, "recorder_late");
  Spinner spin(ctx_rec, rec_node);
  mantis_bag::Recorder rec(rec_node, recorder_options({}, "^/late", bag));
  rec.start();
  std::this_thread::sleep_for(500ms);
  EXPECT_TRUE(rec.subscribed_topics().empty());
  auto pub_node = make_node(ctx_pub, "late_publisher");
  auto pub = pub_node->create_publisher<std_msgs::msg::String>("/late_topic", 10);
  auto other = pub_node->create_publisher<std_msgs::msg::String>("/not_matching", 10);
  ASSERT_TRUE(pub->wait_for_matched(1, 10s));
  for (int i = 0; i < 5; ++i) {
    std_msgs::msg::String s;
    s.data = "late " + std::to_string(i);
    pub->publish(s);
    other->publish(s);
    std::this_thread::sleep_for(20ms);
  }
  ASSERT_TRUE(wait_until([&] {return total(rec.message_counts()) >= 5;}, 10s));
  rec.stop();
  EXPECT_EQ(rec.subscribed_topics().size(), 0u);  // dropped on stop
  const auto msgs = read_all(bag);
  ASSERT_EQ(msgs.size(), 5u);
  for (const auto & m : msgs) {EXPECT_EQ(m.topic, "/late_topic");}
}

TEST(RecordPlay, KilledRecorderIsReindexedAndPlays)
{
  const fs::path bag = fresh_dir("killed");
  setenv("ROS_DOMAIN_ID", std::to_string(test_domain()).c_str(), 1);
  setenv("ROS_LOCALHOST_ONLY", "1", 1);
  auto ctx_pub = make_context();
  auto pub_node = make_node(ctx_pub, "kill_publisher");
  auto pub = pub_node->create_publisher<std_msgs::msg::String>("/chatter", 100);

  const std::string cli = MANTIS_BAG_CLI;
  std::vector<std::string> args = {cli, "record", "/chatter", "-o", bag.string(),
    "--chunk-size", "4096"};
  std::vector<char *> argv;
  for (auto & a : args) {argv.push_back(a.data());}
  argv.push_back(nullptr);
  pid_t child = 0;
  ASSERT_EQ(posix_spawn(&child, cli.c_str(), nullptr, nullptr, argv.data(), environ), 0);
  const bool matched = pub->wait_for_matched(1, 15s);
  if (!matched) {
    kill(child, SIGKILL);
    waitpid(child, nullptr, 0);
    FAIL() << "the recorder process never subscribed to /chatter";
  }
  const int sent = 400;
  for (int i = 0; i < sent; ++i) {
    std_msgs::msg::String s;
    s.data = std::to_string(i) + std::string(100, 'x');
    pub->publish(s);
    std::this_thread::sleep_for(2ms);
  }
  std::this_thread::sleep_for(300ms);
  ASSERT_EQ(kill(child, SIGKILL), 0);
  int status = 0;
  waitpid(child, &status, 0);
  EXPECT_TRUE(WIFSIGNALED(status));

  const auto result = mantis_bag::reindex_bag(bag);
  ASSERT_FALSE(result.files.empty());
  const auto msgs = read_all(bag);
  std::printf("killed recorder: %zu of %d messages recovered\n", msgs.size(), sent);
  // Every complete 4 KiB chunk survives: at most the open chunk (< 40 messages of ~110 B) is lost.
  EXPECT_GE(msgs.size(), static_cast<std::size_t>(sent - 40));
  EXPECT_EQ(result.metadata.message_count, msgs.size());
  for (std::size_t i = 0; i < msgs.size(); ++i) {
    // CDR: 4-byte header, uint32 length, then the text starting with the index.
    std::string text(reinterpret_cast<const char *>(msgs[i].data.data()) + 8,
      msgs[i].data.size() - 8);
    EXPECT_EQ(text.rfind(std::to_string(i), 0), 0u) << "message " << i;
  }

  auto play_node = make_node(ctx_pub, "kill_player");
  mantis_bag::PlayerOptions po;
  po.uri = bag;
  po.rate = 20.0;
  mantis_bag::Player player(play_node, po);
  const auto stats = player.play();
  EXPECT_EQ(stats.messages_published, msgs.size());
}

TEST(RecordPlay, RecorderComponentRecordsInProcess)
{
  const fs::path bag = fresh_dir("component");
  auto ctx = make_context();
  const auto * factory = mantis::components::find_factory("mantis_bag::RecorderNode");
  ASSERT_NE(factory, nullptr) << "mantis_bag::RecorderNode is not registered";
  mantis::NodeOptions options;
  options.context(ctx).enable_rosout(false).start_parameter_event_publisher(false)
  .start_parameter_services(false)
  .append_parameter_override("uri", mantis::ParameterValue(bag.string()))
  .append_parameter_override("topics",
    mantis::ParameterValue(std::vector<std::string>{"/in_process"}));
  auto instance = (*factory)(options);
  auto recorder_node = std::dynamic_pointer_cast<mantis_bag::RecorderNode>(instance.node);
  ASSERT_NE(recorder_node, nullptr);
  {
    Spinner spin(ctx, instance.node);
    auto pub_node = make_node(ctx, "in_process_publisher");
    auto pub = pub_node->create_publisher<std_msgs::msg::String>("/in_process", 10);
    ASSERT_TRUE(wait_until([&] {
        return !recorder_node->recorder().subscribed_topics().empty();
      }, 10s));
    ASSERT_TRUE(pub->wait_for_matched(1, 10s));
    for (int i = 0; i < 4; ++i) {
      std_msgs::msg::String m;
      m.data = "same process " + std::to_string(i);
      pub->publish(m);
    }
    ASSERT_TRUE(wait_until([&] {
        return total(recorder_node->recorder().message_counts()) >= 4;
      }, 10s));
  }
  instance = {};          // unloading the component closes the bag
  recorder_node.reset();
  const auto msgs = read_all(bag);
  ASSERT_EQ(msgs.size(), 4u);
  EXPECT_EQ(msgs[0].topic, "/in_process");
}

TEST(RecordPlay, BackgroundWriterKeepsEveryMessageInOrder)
{
  // The writer thread at the lowest priority, zstd, and a queue limit far below the recorded
  // payload (callbacks wait for the writer): every message is written, in publish order, with
  // its bytes.
  const fs::path bag = fresh_dir("background");
  auto ctx = make_context();
  const auto * factory = mantis::components::find_factory("mantis_bag::RecorderNode");
  ASSERT_NE(factory, nullptr) << "mantis_bag::RecorderNode is not registered";
  mantis::NodeOptions options;
  options.context(ctx).enable_rosout(false).start_parameter_event_publisher(false)
  .start_parameter_services(false)
  .append_parameter_override("uri", mantis::ParameterValue(bag.string()))
  .append_parameter_override("topics", mantis::ParameterValue(std::vector<std::string>{"/bulk"}))
  .append_parameter_override("compression", mantis::ParameterValue(std::string("zstd")))
  .append_parameter_override("background_writer", mantis::ParameterValue(true))
  .append_parameter_override("writer_nice", mantis::ParameterValue(std::int64_t{19}))
  .append_parameter_override("writer_idle", mantis::ParameterValue(true))
  .append_parameter_override("max_queued_mb", mantis::ParameterValue(std::int64_t{1}));
  auto instance = (*factory)(options);
  auto recorder_node = std::dynamic_pointer_cast<mantis_bag::RecorderNode>(instance.node);
  ASSERT_NE(recorder_node, nullptr);
  constexpr int kMessages = 40;
  const std::string padding(200000, 'x');
  {
    Spinner spin(ctx, instance.node);
    auto pub_node = make_node(ctx, "bulk_publisher");
    auto pub = pub_node->create_publisher<std_msgs::msg::String>("/bulk", mantis::QoS(kMessages).reliable());
    ASSERT_TRUE(wait_until([&] {
        return !recorder_node->recorder().subscribed_topics().empty();
      }, 10s));
    ASSERT_TRUE(pub->wait_for_matched(1, 10s));
    for (int i = 0; i < kMessages; ++i) {
      std_msgs::msg::String m;
      m.data = "bulk " + std::to_string(i) + " " + padding;
      pub->publish(m);
    }
    ASSERT_TRUE(wait_until([&] {
        return total(recorder_node->recorder().message_counts()) >= kMessages;
      }, 30s)) << "written " << total(recorder_node->recorder().message_counts());
  }
  EXPECT_EQ(recorder_node->recorder().write_errors(), 0u);
  instance = {};
  recorder_node.reset();
  const auto msgs = read_all(bag);
  ASSERT_EQ(msgs.size(), static_cast<std::size_t>(kMessages));
  for (int i = 0; i < kMessages; ++i) {
    const auto & d = msgs[static_cast<std::size_t>(i)].data;
    const std::string expected = "bulk " + std::to_string(i) + " " + padding;
    // CDR: 4-byte encapsulation, 4-byte length (with the terminating NUL), the characters,
    // padding to 4 bytes.
    ASSERT_EQ(d.size(), (8 + expected.size() + 1 + 3) / 4 * 4) << "message " << i;
    EXPECT_EQ(std::string(reinterpret_cast<const char *>(d.data()) + 8, expected.size()), expected)
      << "message " << i << " is out of order or altered";
  }
}

TEST(RecordPlay, RecorderComponentRejectsBadWriterNice)
{
  auto ctx = make_context();
  const auto * factory = mantis::components::find_factory("mantis_bag::RecorderNode");
  ASSERT_NE(factory, nullptr);
  mantis::NodeOptions options;
  options.context(ctx).enable_rosout(false).start_parameter_event_publisher(false)
  .start_parameter_services(false)
  .append_parameter_override("uri", mantis::ParameterValue(fresh_dir("bad_nice").string()))
  .append_parameter_override("topics", mantis::ParameterValue(std::vector<std::string>{"/x"}))
  .append_parameter_override("writer_nice", mantis::ParameterValue(std::int64_t{25}));
  try {
    (void)(*factory)(options);
    FAIL() << "writer_nice 25 was accepted";
  } catch (const std::exception & e) {
    EXPECT_NE(std::string(e.what()).find("writer_nice"), std::string::npos) << e.what();
  }
}

namespace
{
/// Removes this run's bags (record_play/<pid>) when every test passed.
class CleanupEnvironment : public ::testing::Environment
{
public:
  void TearDown() override
  {
    if (::testing::UnitTest::GetInstance()->Passed()) {
      std::error_code ec;
      fs::remove_all(fs::path(MANTIS_TEST_BINARY_DIR) / "record_play" / std::to_string(getpid()),
        ec);
    }
  }
};
const auto * const kCleanup = ::testing::AddGlobalTestEnvironment(new CleanupEnvironment);
}  // namespace
