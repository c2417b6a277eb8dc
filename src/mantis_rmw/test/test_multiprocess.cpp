// Two processes on loopback: this test and mantis_rmw_test_peer (an echo).
// Built once per pair of backends: MANTIS_RMW_TEST_BACKEND is this process's
// middleware, MANTIS_RMW_TEST_PEER_BACKEND the peer's, so the same tests
// cover Cyclone <-> Cyclone, Fast DDS <-> Fast DDS and both cross-vendor pairs
// (each echo test moves 4 MB samples in both directions).
#include <gtest/gtest.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "mantis_rmw/loader.hpp"
#include "test_support.hpp"

extern char** environ;

namespace mantis::rmw {
namespace {

using namespace std::chrono_literals;

constexpr const char* kType = "mantis_msgs::msg::dds_::Blob_";

// Runs the peer; the destructor kills it if the test did not wait for it.
class Peer {
 public:
  Peer(const std::string& in_topic, const std::string& out_topic, int count, bool best_effort = false) {
    args_ = {MANTIS_RMW_TEST_PEER, std::to_string(test::test_domain_id()), in_topic, out_topic,
             std::to_string(count), "60", MANTIS_RMW_TEST_PEER_BACKEND};
    if (best_effort) args_.emplace_back("best_effort");
    std::vector<char*> argv;
    for (auto& a : args_) {
      argv.push_back(a.data());
    }
    argv.push_back(nullptr);
    if (posix_spawn(&pid_, MANTIS_RMW_TEST_PEER, nullptr, nullptr, argv.data(), environ) != 0) {
      pid_ = -1;
    }
  }
  ~Peer() {
    if (pid_ > 0) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
  }
  bool started() const { return pid_ > 0; }
  // Exit status, or nullopt if it has not exited within the timeout.
  std::optional<int> wait(std::chrono::milliseconds timeout) {
    std::optional<int> result;
    test::wait_until(
        [&] {
          int status = 0;
          if (waitpid(pid_, &status, WNOHANG) == pid_) {
            result = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
            pid_ = -1;
            return true;
          }
          return false;
        },
        timeout);
    return result;
  }

 private:
  std::vector<std::string> args_;
  pid_t pid_ = -1;
};

std::unique_ptr<Participant> make_participant() {
  ParticipantOptions po;
  po.localhost_only = true;
  return load_middleware(MANTIS_RMW_TEST_BACKEND).create_participant(test::test_domain_id(), po);
}

TEST(MultiProcess, FourMegabyteSamplesEchoByteIdentical) {
  const std::string ping = test::unique_topic("ping");
  const std::string pong = test::unique_topic("pong");
  constexpr int kCount = 5;
  auto participant = make_participant();
  QosProfile qos = QosProfile::default_profile();
  qos.depth = 2;
  // A sample written before the remote reader has matched our writer (discovery
  // is not symmetric in time, notably across vendors) still reaches it.
  qos.durability = Durability::transient_local;
  WriterOptions wo;
  wo.max_blocking_time = 5'000'000'000;
  auto writer = participant->create_writer(ping, kType, qos, wo);
  auto reader = participant->create_reader(pong, kType, qos);

  Peer peer(ping, pong, kCount);
  ASSERT_TRUE(peer.started());
  ASSERT_TRUE(test::wait_until([&] { return writer->matched_readers() == 1 && reader->matched_writers() == 1; }, 20s))
      << "peer process not discovered on loopback";

  SerializedSample s;
  for (int i = 0; i < kCount; ++i) {
    const auto payload = test::make_payload(4 * 1024 * 1024 + static_cast<std::size_t>(i), 50 + i);
    const std::int64_t stamp = 1'000'000'000LL * (i + 1);
    ASSERT_TRUE(writer->write(payload.data(), payload.size(), stamp).ok()) << "sample " << i;
    ASSERT_TRUE(test::wait_until([&] { return reader->take(s); }, 20s)) << "no echo of sample " << i;
    // Sizes 4 MB + i travel padded to a multiple of 4; the header counts the padding.
    ASSERT_EQ(s.data.size(), (payload.size() + 3) / 4 * 4) << "sample " << i;
    EXPECT_TRUE(s.data == test::as_transmitted(payload)) << "sample " << i;
    EXPECT_EQ(s.info.source_timestamp_ns, stamp);
    EXPECT_FALSE(s.info.publication_gid.same_participant(participant->gid()));
  }
  EXPECT_EQ(peer.wait(20s), std::optional<int>(0));
}

// Best-effort, so that nothing but a flush sends a queued sample (a reliable
// writer's heartbeats would let the reader ask for it).
TEST(MultiProcess, BatchedSamplesLeaveOnFlushOrWithinTheFlushPeriod) {
  if (std::string(MANTIS_RMW_TEST_BACKEND) != "cyclonedds") {
    GTEST_SKIP() << "write batching is a Cyclone DDS feature";
  }
  const std::string ping = test::unique_topic("batch_ping");
  const std::string pong = test::unique_topic("batch_pong");
  auto participant = make_participant();
  QosProfile qos = QosProfile::sensor_data();
  qos.depth = 10;
  WriterOptions held;
  held.batch_writes = true;
  held.batch_flush_period = 60'000'000'000;  // longer than the test
  WriterOptions prompt;
  prompt.batch_writes = true;
  prompt.batch_flush_period = 2'000'000;
  auto held_writer = participant->create_writer(ping, kType, qos, held);
  auto prompt_writer = participant->create_writer(ping, kType, qos, prompt);
  // Created while batching is on in this process: must still send at once.
  auto plain_writer = participant->create_writer(ping, kType, qos);
  auto reader = participant->create_reader(pong, kType, qos);

  Peer peer(ping, pong, 4, /*best_effort=*/true);
  ASSERT_TRUE(peer.started());
  ASSERT_TRUE(test::wait_until(
      [&] {
        return held_writer->matched_readers() == 1 && prompt_writer->matched_readers() == 1 &&
               plain_writer->matched_readers() == 1 && reader->matched_writers() == 1;
      },
      20s))
      << "peer process not discovered on loopback";

  SerializedSample s;
  const auto echo_of = [&](const std::vector<std::uint8_t>& payload) {
    return test::wait_until([&] { return reader->take(s); }, 10s) && s.data == test::as_transmitted(payload);
  };
  const auto small = test::make_payload(100, 1);
  ASSERT_TRUE(held_writer->write(small.data(), small.size()).ok());
  std::this_thread::sleep_for(500ms);
  EXPECT_FALSE(reader->take(s)) << "a batched sample left before its flush";
  held_writer->flush();
  EXPECT_TRUE(echo_of(small)) << "flush() did not send the queued sample";

  const auto second = test::make_payload(200, 2);
  ASSERT_TRUE(prompt_writer->write(second.data(), second.size()).ok());
  EXPECT_TRUE(echo_of(second)) << "the flush period did not send the queued sample";

  const auto third = test::make_payload(300, 3);
  ASSERT_TRUE(plain_writer->write(third.data(), third.size()).ok());
  EXPECT_TRUE(echo_of(third)) << "a writer without batch_writes queued its sample";

  // Too large to batch: sent at once, even with the long flush period.
  const auto large = test::make_payload(64 * 1024, 4);
  ASSERT_TRUE(held_writer->write(large.data(), large.size()).ok());
  EXPECT_TRUE(echo_of(large)) << "a sample over the batching limit was queued";
  EXPECT_EQ(peer.wait(20s), std::optional<int>(0));
}

TEST(MultiProcess, BatchingNeedsAFlushPeriod) {
  if (std::string(MANTIS_RMW_TEST_BACKEND) != "cyclonedds") {
    GTEST_SKIP() << "write batching is a Cyclone DDS feature";
  }
  auto participant = make_participant();
  WriterOptions wo;
  wo.batch_writes = true;
  wo.batch_flush_period = 0;
  try {
    participant->create_writer(test::unique_topic("batch_bad"), kType, QosProfile::default_profile(), wo);
    FAIL() << "no error for batch_flush_period 0";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("batch_flush_period must be > 0"), std::string::npos) << e.what();
  }
}

TEST(MultiProcess, RemoteWriterAppearsAndDisappearsInGraph) {
  const std::string ping = test::unique_topic("graph_ping");
  const std::string pong = test::unique_topic("graph_pong");
  auto participant = make_participant();
  std::mutex m;
  std::vector<GraphEvent> events;
  participant->set_graph_listener([&](const GraphEvent& e) {
    if (e.topic == pong) {
      std::lock_guard<std::mutex> lock(m);
      events.push_back(e);
    }
  });
  auto count = [&](bool alive) {
    std::lock_guard<std::mutex> lock(m);
    int n = 0;
    for (const auto& e : events) {
      n += (e.kind == EntityKind::writer && e.alive == alive && !e.own) ? 1 : 0;
    }
    return n;
  };
  QosProfile qos = QosProfile::default_profile();
  qos.durability = Durability::transient_local;  // what the peer's reader requests
  auto writer = participant->create_writer(ping, kType, qos);
  Peer peer(ping, pong, 1);
  ASSERT_TRUE(peer.started());
  ASSERT_TRUE(test::wait_until([&] { return count(true) == 1; }, 20s));
  Gid peer_participant;
  {
    std::lock_guard<std::mutex> lock(m);
    EXPECT_EQ(events.front().type, kType);
    EXPECT_NE(events.front().participant_gid, participant->gid());
    peer_participant = events.front().participant_gid;
  }
  // The peer's participant USER_DATA crosses over too (also between vendors).
  std::string peer_user_data;
  EXPECT_TRUE(test::wait_until(
      [&] {
        for (const auto& e : participant->graph_snapshot()) {
          if (e.kind == EntityKind::participant && e.gid == peer_participant) {
            peer_user_data = e.user_data;
            return true;
          }
        }
        return false;
      },
      20s));
  EXPECT_EQ(peer_user_data, "enclave=/;");
  ASSERT_TRUE(test::wait_until([&] { return writer->matched_readers() == 1; }, 20s));
  const auto p = test::make_payload(16, 9);
  ASSERT_TRUE(writer->write(p.data(), p.size()).ok());
  EXPECT_EQ(peer.wait(20s), std::optional<int>(0));
  EXPECT_TRUE(test::wait_until([&] { return count(false) == 1; }, 20s)) << "peer's writer never reported gone";
  participant->set_graph_listener({});
}

}  // namespace
}  // namespace mantis::rmw
