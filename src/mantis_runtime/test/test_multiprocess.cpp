// Two processes over UDP loopback (helper: mantis_runtime_test_peer).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include "mantis_rmw/loader.hpp"
#include "mantis_runtime/mantis.hpp"
#include "sensor_msgs/msg/image.hpp"
#include "std_msgs/msg/string.hpp"
#include "std_srvs/srv/set_bool.hpp"
#include "test_support.hpp"

using namespace std::chrono_literals;
using Image = sensor_msgs::msg::Image;

namespace {

class Peer {
 public:
  Peer(const std::string& ns, const std::string& name) {
    pid_ = ::fork();
    if (pid_ == 0) {
      ::execl(MANTIS_RUNTIME_TEST_PEER, MANTIS_RUNTIME_TEST_PEER, ns.c_str(), name.c_str(),
              static_cast<char*>(nullptr));
      ::_exit(127);
    }
  }
  ~Peer() { stop(SIGTERM); }
  /// Returns the wait status.
  int stop(int sig) {
    if (pid_ <= 0) return -1;
    ::kill(pid_, sig);
    int status = 0;
    ::waitpid(pid_, &status, 0);
    pid_ = -1;
    return status;
  }

 private:
  pid_t pid_ = -1;
};

class MultiProcess : public ::testing::Test {
 protected:
  void SetUp() override {
    ns_ = "/" + mantis::test::unique("peer");
    ctx_ = mantis::Context::make();
    node_ = std::make_shared<mantis::Node>("tester", mantis::NodeOptions().context(ctx_));
    exec_ = std::make_unique<mantis::SingleThreadedExecutor>(ctx_);
    exec_->add_node(node_);
  }
  bool spin_until(const std::function<bool()>& pred, std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (!pred()) {
      if (std::chrono::steady_clock::now() >= deadline) return false;
      exec_->spin_once(10ms);
    }
    return true;
  }
  // A publisher on ns_/ping and a subscription on ns_/pong that collects into echoed_, both
  // matched with the echo peer (nullptr, with a test failure, when discovery does not happen).
  std::shared_ptr<mantis::Publisher<Image>> echo_publisher(const mantis::QoS& qos,
                                                           const mantis::PublisherOptions& options = {}) {
    auto pub = node_->create_publisher<Image>(ns_ + "/ping", qos, options);
    echo_sub_ = node_->create_subscription<Image>(ns_ + "/pong", 10,
                                                  [this](std::shared_ptr<const Image> m) { echoed_.push_back(m); });
    const bool matched = pub->wait_for_matched(1, 10s) && echo_sub_->wait_for_matched(1, 10s);
    EXPECT_TRUE(matched) << "echo peer not discovered";
    return matched ? pub : nullptr;
  }
  std::string ns_;
  std::vector<std::shared_ptr<const Image>> echoed_;
  std::shared_ptr<mantis::Subscription<Image>> echo_sub_;
  std::shared_ptr<mantis::Context> ctx_;
  std::shared_ptr<mantis::Node> node_;
  std::unique_ptr<mantis::SingleThreadedExecutor> exec_;
};

}  // namespace

TEST_F(MultiProcess, FourMegabyteImagesRoundTrip) {
  Peer peer(ns_, "echo");
  auto pub = echo_publisher(10);
  ASSERT_TRUE(pub);
  const auto& back = echoed_;
  std::vector<Image> sent;
  for (std::uint32_t i = 0; i < 3; ++i) {
    Image img;
    img.width = 1024;
    img.height = 1024;
    img.encoding = "rgba8";
    img.step = 4096;
    img.header.frame_id = "frame" + std::to_string(i);
    img.data.resize(4u << 20);
    for (std::size_t k = 0; k < img.data.size(); ++k) img.data[k] = static_cast<std::uint8_t>(k * 7 + i);
    sent.push_back(img);
    pub->publish(img);
    ASSERT_TRUE(spin_until([&] { return back.size() == i + 1; }, 10s)) << "image " << i;
  }
  for (std::size_t i = 0; i < sent.size(); ++i) EXPECT_EQ(*back[i], sent[i]);
  EXPECT_EQ(pub->serialization_count(), 3u);
}

// A batching publisher's small messages leave within the flush period with
// nobody calling flush(), in order and intact (Cyclone batches; other
// middlewares send each at once).
TEST_F(MultiProcess, BatchingPublisherDeliversSmallMessagesInOrder) {
  Peer peer(ns_, "echo");
  mantis::PublisherOptions batching;
  batching.batch_writes = true;
  batching.batch_flush_period = 5ms;
  auto pub = echo_publisher(mantis::QoS(10).reliable(), batching);
  ASSERT_TRUE(pub);
  const auto& back = echoed_;
  std::vector<Image> sent;
  for (std::uint32_t i = 0; i < 8; ++i) {  // fewer than the peer's depth: none may be replaced
    Image img;
    img.width = 16;
    img.height = 4;
    img.encoding = "mono8";
    img.step = 16;
    img.header.frame_id = "small" + std::to_string(i);
    img.data.assign(64, static_cast<std::uint8_t>(i));
    sent.push_back(img);
    pub->publish(img);
  }
  ASSERT_TRUE(spin_until([&] { return back.size() == sent.size(); }, 10s)) << back.size() << " echoed";
  for (std::size_t i = 0; i < sent.size(); ++i) EXPECT_EQ(*back[i], sent[i]) << "message " << i;
}

TEST_F(MultiProcess, BatchingNeedsAPositiveFlushPeriod) {
  mantis::PublisherOptions batching;
  batching.batch_writes = true;
  batching.batch_flush_period = 0ns;
  if (mantis::rmw::load_middleware().name() != std::string_view("cyclonedds")) {
    GTEST_SKIP() << "write batching is a Cyclone DDS feature";
  }
  EXPECT_THROW(
      {
        try {
          node_->create_publisher<Image>(ns_ + "/bad", 10, batching);
        } catch (const std::invalid_argument& e) {
          EXPECT_NE(std::string(e.what()).find("batch_flush_period"), std::string::npos) << e.what();
          throw;
        }
      },
      std::invalid_argument);
}

TEST_F(MultiProcess, ServiceAcrossProcesses) {
  Peer peer(ns_, "server");
  auto client = node_->create_client<std_srvs::srv::SetBool>(ns_ + "/toggle");
  ASSERT_TRUE(client->wait_for_service(10s));
  std_srvs::srv::SetBool::Request req;
  req.data = true;
  auto f = client->async_send_request(req);
  ASSERT_EQ(exec_->spin_until_future_complete(f, 5s), mantis::FutureReturnCode::SUCCESS);
  EXPECT_TRUE(f.get()->success);
  EXPECT_EQ(f.get()->message, "peer");
}

TEST_F(MultiProcess, RemoteNodesAndTopicsAppearInTheGraph) {
  Peer peer(ns_, "visible");
  const std::string fqn = ns_ + "/visible";
  ASSERT_TRUE(node_->wait_for_graph(
      [&] {
        auto names = node_->get_node_names();
        return std::find(names.begin(), names.end(), fqn) != names.end();
      },
      5s));
  ASSERT_TRUE(node_->wait_for_graph(
      [&] { return node_->get_topic_names_and_types().count(ns_ + "/chatter") == 1; }, 5s));
  EXPECT_EQ(node_->get_topic_names_and_types()[ns_ + "/chatter"],
            std::vector<std::string>{"std_msgs/msg/String"});
  ASSERT_TRUE(node_->wait_for_graph(
      [&] {
        auto infos = node_->get_publishers_info_by_topic(ns_ + "/chatter");
        return infos.size() == 1 && infos[0].node_name == "visible";
      },
      5s));
  EXPECT_EQ(node_->get_publishers_info_by_topic(ns_ + "/chatter")[0].node_namespace, ns_);
  EXPECT_TRUE(node_->wait_for_graph(
      [&] { return node_->get_service_names_and_types().count(ns_ + "/toggle") == 1; }, 5s));
  // SIGTERM shuts the peer's context down: spin() returns and it exits with 0.
  const int status = peer.stop(SIGTERM);
  EXPECT_TRUE(WIFEXITED(status)) << "status " << status;
  EXPECT_EQ(WEXITSTATUS(status), 0);
  EXPECT_TRUE(node_->wait_for_graph(
      [&] {
        auto names = node_->get_node_names();
        return std::find(names.begin(), names.end(), fqn) == names.end();
      },
      10s));
}

TEST_F(MultiProcess, SubscriberResumesAfterPublisherRestart) {
  int got = 0;
  auto sub = node_->create_subscription<std_msgs::msg::String>(
      ns_ + "/chatter", 10, [&](const std_msgs::msg::String& m) {
        EXPECT_EQ(m.data.rfind("tick ", 0), 0u);
        ++got;
      });
  {
    Peer first(ns_, "talker");
    ASSERT_TRUE(spin_until([&] { return got >= 3; }, 10s));
    first.stop(SIGKILL);
  }
  exec_->spin_some();
  const int before = got;
  Peer second(ns_, "talker");
  ASSERT_TRUE(spin_until([&] { return got >= before + 3; }, 10s));
}
