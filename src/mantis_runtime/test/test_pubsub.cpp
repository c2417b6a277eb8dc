// Publishers and subscriptions: zero-copy intra-process delivery, serialisation
// counts, QoS depth and durability, malformed samples, generic endpoints.
#include <gtest/gtest.h>

#include <atomic>
#include <mutex>
#include <set>
#include <thread>

#include "mantis_runtime/mantis.hpp"
#include "sensor_msgs/msg/image.hpp"
#include "std_msgs/msg/string.hpp"
#include "test_support.hpp"

using namespace std::chrono_literals;
using mantis::test::unique;
using Image = sensor_msgs::msg::Image;

namespace {

std::unique_ptr<Image> make_image(std::uint32_t id, std::size_t bytes = 64) {
  auto img = std::make_unique<Image>();
  img->width = id;
  img->height = 1;
  img->encoding = "mono8";
  img->step = static_cast<std::uint32_t>(bytes);
  img->data.assign(bytes, static_cast<std::uint8_t>(id));
  return img;
}

bool spin_until(mantis::Executor& exec, const std::function<bool()>& pred,
                std::chrono::milliseconds timeout = 5000ms) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!pred()) {
    if (std::chrono::steady_clock::now() >= deadline) return false;
    exec.spin_once(10ms);
  }
  return true;
}

class PubSub : public ::testing::Test {
 protected:
  void SetUp() override {
    ctx_ = mantis::Context::make();
    node_ = std::make_shared<mantis::Node>("pubsub", mantis::NodeOptions().context(ctx_));
    exec_ = std::make_unique<mantis::SingleThreadedExecutor>(ctx_);
    exec_->add_node(node_);
  }
  std::shared_ptr<mantis::Context> ctx_;
  std::shared_ptr<mantis::Node> node_;
  std::unique_ptr<mantis::SingleThreadedExecutor> exec_;
};

}  // namespace

TEST_F(PubSub, ReadOnlySubscribersShareThePublishedObject) {
  const std::string topic = unique("identity");
  auto pub = node_->create_publisher<Image>(topic, 10);
  std::vector<const Image*> seen(3, nullptr);
  std::vector<std::shared_ptr<mantis::Subscription<Image>>> subs;
  for (int i = 0; i < 3; ++i) {
    subs.push_back(node_->create_subscription<Image>(
        topic, 10, [&seen, i](std::shared_ptr<const Image> m) { seen[i] = m.get(); }));
  }
  auto img = make_image(7, 1 << 20);
  const Image* raw = img.get();
  pub->publish(std::move(img));
  ASSERT_TRUE(spin_until(*exec_, [&] { return seen[0] && seen[1] && seen[2]; }));
  for (const Image* p : seen) EXPECT_EQ(p, raw);
  EXPECT_EQ(pub->serialization_count(), 0u);
  EXPECT_EQ(pub->intra_process_deliveries(), 3u);
}

TEST_F(PubSub, SharedPtrPublishKeepsIdentity) {
  const std::string topic = unique("shared_publish");
  auto pub = node_->create_publisher<Image>(topic, 10);
  const Image* seen = nullptr;
  auto sub = node_->create_subscription<Image>(
      topic, 10, [&](const std::shared_ptr<const Image>& m) { seen = m.get(); });
  std::shared_ptr<const Image> img = make_image(1);
  pub->publish(img);
  ASSERT_TRUE(spin_until(*exec_, [&] { return seen != nullptr; }));
  EXPECT_EQ(seen, img.get());
  EXPECT_EQ(pub->serialization_count(), 0u);
}

TEST_F(PubSub, OwningSubscribersGetCopiesAndTheLastTheOriginal) {
  const std::string topic = unique("owning");
  auto pub = node_->create_publisher<Image>(topic, 10);
  std::vector<const Image*> seen;
  std::vector<std::unique_ptr<Image>> kept;
  auto owning = [&](std::unique_ptr<Image> m) {
    seen.push_back(m.get());
    kept.push_back(std::move(m));
  };
  auto s1 = node_->create_subscription<Image>(topic, 10, owning);
  auto s2 = node_->create_subscription<Image>(topic, 10, owning);
  auto img = make_image(3);
  const Image* raw = img.get();
  pub->publish(std::move(img));
  ASSERT_TRUE(spin_until(*exec_, [&] { return seen.size() == 2; }));
  EXPECT_EQ(std::count(seen.begin(), seen.end(), raw), 1);
  EXPECT_NE(seen[0], seen[1]);
  EXPECT_EQ(kept[0]->width, 3u);
  EXPECT_EQ(kept[1]->width, 3u);
}

TEST_F(PubSub, MixedSubscribersReadOnlyShareOwningCopy) {
  const std::string topic = unique("mixed");
  auto pub = node_->create_publisher<Image>(topic, 10);
  const Image* shared_seen = nullptr;
  const Image* owned_seen = nullptr;
  std::unique_ptr<Image> owned;
  auto s1 = node_->create_subscription<Image>(
      topic, 10, [&](std::shared_ptr<const Image> m) { shared_seen = m.get(); });
  auto s2 = node_->create_subscription<Image>(topic, 10, [&](std::unique_ptr<Image> m) {
    owned_seen = m.get();
    owned = std::move(m);
  });
  auto img = make_image(4);
  const Image* raw = img.get();
  pub->publish(std::move(img));
  ASSERT_TRUE(spin_until(*exec_, [&] { return shared_seen && owned_seen; }));
  EXPECT_EQ(shared_seen, raw);
  EXPECT_NE(owned_seen, raw);
  EXPECT_EQ(owned->width, 4u);
}

TEST_F(PubSub, NoSerialisationWithoutRemoteReaders) {
  const std::string topic = unique("no_serialise");
  auto pub = node_->create_publisher<Image>(topic, 10);
  int got = 0;
  auto sub = node_->create_subscription<Image>(topic, 10, [&](const Image&) { ++got; });
  for (int i = 0; i < 5; ++i) pub->publish(*make_image(i));
  for (int i = 0; i < 5; ++i) pub->publish(make_image(i));
  ASSERT_TRUE(spin_until(*exec_, [&] { return got == 10; }));
  EXPECT_EQ(pub->serialization_count(), 0u);
  EXPECT_EQ(pub->intra_process_deliveries(), 10u);
  EXPECT_EQ(node_->serialization_counts().count(pub->get_topic_name()), 0u);
}

TEST_F(PubSub, SerialisedExactlyOncePerPublishWithGenericAndRemoteReaders) {
  const std::string topic = unique("once");
  auto pub = node_->create_publisher<Image>(topic, 10);
  std::vector<const Image*> local;
  auto sub = node_->create_subscription<Image>(
      topic, 10, [&](std::shared_ptr<const Image> m) { local.push_back(m.get()); });
  int generic = 0;
  auto gsub = node_->create_generic_subscription(
      topic, "sensor_msgs/msg/Image", 10,
      [&](std::shared_ptr<const mantis::SerializedMessage> m) {
        Image back;
        ASSERT_TRUE(mantis_interfaces::deserialize(m->data.data(), m->data.size(), back).ok());
        EXPECT_EQ(back.data.size(), 1000u);
        ++generic;
      });
  // A second context is another DDS participant: a "remote" reader.
  auto ctx2 = mantis::Context::make();
  auto node2 = std::make_shared<mantis::Node>("remote", mantis::NodeOptions().context(ctx2));
  mantis::SingleThreadedExecutor exec2(ctx2);
  exec2.add_node(node2);
  int remote = 0;
  auto rsub = node2->create_subscription<Image>(topic, 10, [&](const Image&) { ++remote; });
  ASSERT_TRUE(pub->wait_for_matched(3, 5s));

  std::vector<const Image*> raws;
  for (int i = 0; i < 3; ++i) {
    auto img = make_image(i, 1000);
    raws.push_back(img.get());
    pub->publish(std::move(img));
  }
  ASSERT_TRUE(spin_until(*exec_, [&] {
    exec2.spin_some();
    return local.size() == 3 && generic == 3 && remote == 3;
  }));
  EXPECT_EQ(pub->serialization_count(), 3u);
  EXPECT_EQ(node_->serialization_counts().at(pub->get_topic_name()), 3u);  // the node's tally
  EXPECT_EQ(local, raws);
  EXPECT_EQ(sub->received_count(), 3u);  // not twice (DDS does not deliver local samples to it)
}

TEST_F(PubSub, KeepLastDepthDropsOldest) {
  const std::string topic = unique("depth");
  auto pub = node_->create_publisher<Image>(topic, 10);
  std::vector<std::uint32_t> got;
  auto sub = node_->create_subscription<Image>(topic, 3, [&](const Image& m) { got.push_back(m.width); });
  for (std::uint32_t i = 0; i < 10; ++i) pub->publish(make_image(i));
  exec_->spin_some();
  EXPECT_EQ(got, (std::vector<std::uint32_t>{7, 8, 9}));
}

TEST_F(PubSub, TransientLocalLateJoinerInProcess) {
  const std::string topic = unique("latched");
  auto pub = node_->create_publisher<Image>(topic, mantis::QoS(2).transient_local());
  for (std::uint32_t i = 0; i < 5; ++i) pub->publish(make_image(i));
  std::vector<std::uint32_t> got;
  auto sub = node_->create_subscription<Image>(topic, mantis::QoS(10).transient_local(),
                                               [&](const Image& m) { got.push_back(m.width); });
  ASSERT_TRUE(spin_until(*exec_, [&] { return got.size() >= 2; }));
  exec_->spin_some();
  EXPECT_EQ(got, (std::vector<std::uint32_t>{3, 4}));
}

TEST_F(PubSub, BestEffortPublisherDoesNotFeedReliableSubscription) {
  const std::string topic = unique("rxo");
  auto pub = node_->create_publisher<Image>(topic, mantis::SensorDataQoS());
  int got = 0;
  auto sub = node_->create_subscription<Image>(topic, mantis::QoS(10).reliable(),
                                               [&](const Image&) { ++got; });
  pub->publish(make_image(1));
  exec_->spin_some();
  EXPECT_EQ(got, 0);
  EXPECT_EQ(pub->intra_process_deliveries(), 0u);
}

TEST_F(PubSub, MessageInfoCarriesPublisherGid) {
  const std::string topic = unique("info");
  auto pub = node_->create_publisher<Image>(topic, 10);
  mantis::MessageInfo info;
  bool got = false;
  auto sub = node_->create_subscription<Image>(topic, 10,
                                               [&](const Image&, const mantis::MessageInfo& i) {
                                                 info = i;
                                                 got = true;
                                               });
  pub->publish(make_image(1));
  ASSERT_TRUE(spin_until(*exec_, [&] { return got; }));
  EXPECT_EQ(info.publisher_gid, pub->get_gid());
  EXPECT_TRUE(info.from_intra_process);
  EXPECT_GT(info.source_timestamp_ns, 0);
}

TEST_F(PubSub, MalformedSampleIsDroppedAndCounted) {
  const std::string topic = unique("malformed");
  int got = 0;
  auto sub = node_->create_subscription<std_msgs::msg::String>(
      topic, 10, [&](const std_msgs::msg::String& m) {
        EXPECT_EQ(m.data, "fine");
        ++got;
      });
  auto ctx2 = mantis::Context::make();
  auto writer = ctx2->participant().create_writer(
      "rt" + sub->get_topic_name(), "std_msgs::msg::dds_::String_", mantis::QosProfile());
  ASSERT_TRUE(mantis::test::eventually([&] { return writer->matched_readers() == 1; }));
  // A string whose length field claims 2 GB.
  const std::vector<std::uint8_t> bad = {0x00, 0x01, 0x00, 0x00, 0xff, 0xff, 0xff, 0x7f, 'x', 0, 0, 0};
  ASSERT_TRUE(writer->write(bad.data(), bad.size()).ok());
  std_msgs::msg::String good;
  good.data = "fine";
  std::vector<std::uint8_t> bytes;
  ASSERT_TRUE(mantis_interfaces::serialize(good, bytes).ok());
  ASSERT_TRUE(writer->write(bytes.data(), bytes.size()).ok());
  ASSERT_TRUE(spin_until(*exec_, [&] { return got == 1 && sub->dropped_samples() == 1; }));
  EXPECT_EQ(sub->dropped_samples(), 1u);
}

TEST_F(PubSub, GenericPublisherFeedsTypedSubscriptionInProcess) {
  const std::string topic = unique("generic_pub");
  std::string got;
  auto sub = node_->create_subscription<std_msgs::msg::String>(
      topic, 10, [&](const std_msgs::msg::String& m) { got = m.data; });
  auto gpub = node_->create_generic_publisher(topic, "std_msgs/msg/String", 10);
  std_msgs::msg::String m;
  m.data = "hello";
  mantis::SerializedMessage s;
  ASSERT_TRUE(mantis_interfaces::serialize(m, s.data).ok());
  gpub->publish(s);
  ASSERT_TRUE(spin_until(*exec_, [&] { return !got.empty(); }));
  EXPECT_EQ(got, "hello");
  EXPECT_THROW(node_->create_generic_publisher(topic, "no_pkg/msg/Nope", 10), std::invalid_argument);
}

TEST_F(PubSub, NonIntraProcessNodeStillReceivesThroughDds) {
  const std::string topic = unique("no_ipc");
  auto plain = std::make_shared<mantis::Node>(
      "plain", mantis::NodeOptions().context(ctx_).use_intra_process_comms(false));
  exec_->add_node(plain);
  int got = 0;
  auto sub = plain->create_subscription<Image>(topic, 10, [&](const Image&) { ++got; });
  auto pub = node_->create_publisher<Image>(topic, 10);
  ASSERT_TRUE(pub->wait_for_matched(1, 5s));
  pub->publish(make_image(1));
  ASSERT_TRUE(spin_until(*exec_, [&] { return got == 1; }));
  EXPECT_EQ(pub->serialization_count(), 1u);
}

// deliver_on_middleware_thread: DDS samples reach the callback with no executor spinning, in
// order, each once; an exception from the callback loses that sample only; after the
// subscription is gone nothing more is delivered.
TEST_F(PubSub, MiddlewareThreadDeliveryNeedsNoExecutor) {
  const std::string topic = unique("mw_thread");
  mantis::SubscriptionOptions so;
  so.deliver_on_middleware_thread = true;
  so.use_intra_process_comms = false;  // through DDS although the publisher is in this process
  std::mutex mutex;
  std::vector<std::uint32_t> ids;
  std::atomic<int> calls{0};
  auto sub = node_->create_subscription<Image>(
      topic, mantis::QoS(50).reliable(),
      [&](std::unique_ptr<Image> m) {
        ++calls;
        if (m->width == 3) throw std::runtime_error("bad sample 3");
        std::lock_guard<std::mutex> lock(mutex);
        ids.push_back(m->width);
      },
      so);
  auto pub = node_->create_publisher<Image>(topic, mantis::QoS(50).reliable());
  ASSERT_TRUE(pub->wait_for_matched(1, 5s));
  for (std::uint32_t i = 1; i <= 20; ++i) pub->publish(make_image(i));
  const auto deadline = std::chrono::steady_clock::now() + 5s;
  while (calls < 20 && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(1ms);
  EXPECT_EQ(calls.load(), 20);
  {
    std::lock_guard<std::mutex> lock(mutex);
    std::vector<std::uint32_t> expected;
    for (std::uint32_t i = 1; i <= 20; ++i) {
      if (i != 3) expected.push_back(i);
    }
    EXPECT_EQ(ids, expected);
  }
  EXPECT_EQ(sub->received_count(), 20u);
  // The executor has nothing of it to run.
  exec_->spin_some();
  EXPECT_EQ(calls.load(), 20);
  sub.reset();
  pub->publish(make_image(21));
  std::this_thread::sleep_for(50ms);
  EXPECT_EQ(calls.load(), 20);
}

TEST_F(PubSub, TopicNamesAreResolvedAndRemapped) {
  auto n = std::make_shared<mantis::Node>(
      "cam", "robot",
      mantis::NodeOptions().context(ctx_).arguments({"-r", "image:=/camera/image_raw"}));
  EXPECT_EQ(n->get_fully_qualified_name(), "/robot/cam");
  auto p1 = n->create_publisher<Image>("image", 1);
  auto p2 = n->create_publisher<Image>("~/debug", 1);
  auto p3 = n->create_publisher<Image>("info", 1);
  EXPECT_EQ(p1->get_topic_name(), "/camera/image_raw");
  EXPECT_EQ(p2->get_topic_name(), "/robot/cam/debug");
  EXPECT_EQ(p3->get_topic_name(), "/robot/info");
  EXPECT_THROW(n->create_publisher<Image>("bad name", 1), std::invalid_argument);
  auto renamed = std::make_shared<mantis::Node>(
      "orig", mantis::NodeOptions().context(ctx_).arguments({"-r", "__node:=renamed", "-r", "__ns:=/x"}));
  EXPECT_EQ(renamed->get_fully_qualified_name(), "/x/renamed");
  EXPECT_THROW(mantis::Node("bad-node", mantis::NodeOptions().context(ctx_)), std::invalid_argument);
}
