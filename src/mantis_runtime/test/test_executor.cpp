// Executors, callback groups, timers, exceptions, node removal while spinning.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <string>
#include <thread>

#include "mantis_runtime/mantis.hpp"
#include "rosgraph_msgs/msg/clock.hpp"
#include "std_msgs/msg/string.hpp"
#include "test_support.hpp"

using namespace std::chrono_literals;
using mantis::test::unique;

namespace {
class Exec : public ::testing::Test {
 protected:
  void SetUp() override {
    ctx_ = mantis::Context::make();
    node_ = std::make_shared<mantis::Node>("exec", mantis::NodeOptions().context(ctx_));
  }
  std::shared_ptr<mantis::Context> ctx_;
  std::shared_ptr<mantis::Node> node_;
};
}  // namespace

TEST_F(Exec, ThrowingCallbackIsCountedAndSpinningContinues) {
  int calls = 0;
  auto t = node_->create_wall_timer(1ms, [&] {
    ++calls;
    if (calls <= 2) throw std::runtime_error("boom");
  });
  mantis::SingleThreadedExecutor exec(ctx_);
  exec.add_node(node_);
  while (calls < 5) exec.spin_once(100ms);
  EXPECT_EQ(node_->callback_exception_count(), 2u);
}

TEST_F(Exec, WallTimerFiresRepeatedlyAndCancelStopsIt) {
  std::atomic<int> calls{0};
  auto t = node_->create_wall_timer(5ms, [&] { ++calls; });
  mantis::SingleThreadedExecutor exec(ctx_);
  exec.add_node(node_);
  while (calls < 3) exec.spin_once(1s);
  EXPECT_EQ(t->call_count(), 3u);
  t->cancel();
  const int before = calls;
  exec.spin_once(30ms);
  EXPECT_EQ(calls, before);
  EXPECT_THROW(node_->create_wall_timer(0ms, [] {}), std::invalid_argument);
}

TEST_F(Exec, SpinReturnsOnCancelAndShutdown) {
  mantis::SingleThreadedExecutor exec(ctx_);
  exec.add_node(node_);
  std::thread th([&] { exec.spin(); });
  std::this_thread::sleep_for(20ms);
  exec.cancel();
  th.join();
  std::thread th2([&] { exec.spin(); });
  std::this_thread::sleep_for(20ms);
  ctx_->shutdown();
  th2.join();
  EXPECT_FALSE(ctx_->ok());
  EXPECT_THROW(mantis::Node("late", mantis::NodeOptions().context(ctx_)), std::runtime_error);
}

namespace {
// Runs two timer callbacks in `group` on a 4-thread executor and reports the
// maximum number seen running at once.
int max_concurrency(mantis::Node& node, const std::shared_ptr<mantis::Context>& ctx,
                    const std::shared_ptr<mantis::CallbackGroup>& group) {
  std::atomic<int> running{0}, max_running{0}, done{0};
  auto body = [&] {
    const int now = ++running;
    int m = max_running.load();
    while (now > m && !max_running.compare_exchange_weak(m, now)) {
    }
    std::this_thread::sleep_for(20ms);
    --running;
    ++done;
  };
  auto t1 = node.create_wall_timer(1ms, body, group);
  auto t2 = node.create_wall_timer(1ms, body, group);
  mantis::MultiThreadedExecutor exec(4, ctx);
  exec.add_node(node);
  std::thread th([&] { exec.spin(); });
  mantis::test::eventually([&] { return done >= 10; }, 10s);
  exec.cancel();
  th.join();
  t1->cancel();
  t2->cancel();
  exec.remove_node(node);
  return max_running.load();
}
}  // namespace

TEST_F(Exec, MutuallyExclusiveGroupNeverRunsTwoCallbacksAtOnce) {
  auto g = node_->create_callback_group(mantis::CallbackGroupType::MutuallyExclusive);
  EXPECT_EQ(max_concurrency(*node_, ctx_, g), 1);
}

TEST_F(Exec, ReentrantGroupRunsCallbacksConcurrently) {
  auto g = node_->create_callback_group(mantis::CallbackGroupType::Reentrant);
  EXPECT_GE(max_concurrency(*node_, ctx_, g), 2);
}

TEST_F(Exec, NodeCanBeRemovedAndDestroyedWhileSpinning) {
  mantis::MultiThreadedExecutor exec(2, ctx_);
  exec.add_node(node_);
  std::thread th([&] { exec.spin(); });
  for (int round = 0; round < 5; ++round) {
    auto n = std::make_shared<mantis::Node>("transient_" + std::to_string(round),
                                            mantis::NodeOptions().context(ctx_));
    std::atomic<int> calls{0};
    const std::string topic = unique("churn");
    auto sub = n->create_subscription<std_msgs::msg::String>(topic, 10,
                                                             [&](const std_msgs::msg::String&) {
                                                               std::this_thread::sleep_for(2ms);
                                                               ++calls;
                                                             });
    auto t = n->create_wall_timer(1ms, [&] { ++calls; });
    auto pub = node_->create_publisher<std_msgs::msg::String>(topic, 10);
    exec.add_node(n);
    for (int i = 0; i < 20; ++i) pub->publish(std_msgs::msg::String());
    ASSERT_TRUE(mantis::test::eventually([&] { return calls > 5; }));
    exec.remove_node(n);
    const int after = calls;
    std::this_thread::sleep_for(10ms);
    EXPECT_EQ(calls, after);  // nothing of the removed node runs any more
    sub.reset();
    t.reset();
    n.reset();
  }
  exec.cancel();
  th.join();
}

TEST_F(Exec, NodeBelongsToOneExecutor) {
  mantis::SingleThreadedExecutor a(ctx_), b(ctx_);
  a.add_node(node_);
  EXPECT_THROW(b.add_node(node_), std::runtime_error);
  a.remove_node(node_);
  EXPECT_NO_THROW(b.add_node(node_));
}

TEST_F(Exec, RosTimerFollowsSimulationTime) {
  auto sim = std::make_shared<mantis::Node>(
      "sim", mantis::NodeOptions().context(ctx_).parameter_overrides({{"use_sim_time", true}}));
  EXPECT_TRUE(sim->get_clock()->ros_time_is_active());
  int calls = 0;
  auto t = sim->create_timer(100ms, [&] { ++calls; });
  auto clock_pub = node_->create_publisher<rosgraph_msgs::msg::Clock>("/clock", mantis::ClockQoS());
  mantis::SingleThreadedExecutor exec(ctx_);
  exec.add_node(sim);
  auto publish_time = [&](std::int64_t ns) {
    rosgraph_msgs::msg::Clock c;
    c.clock = mantis::Time(ns).to_msg();
    clock_pub->publish(c);
  };
  publish_time(1'000'000'000);
  ASSERT_TRUE(mantis::test::eventually([&] {
    exec.spin_some();
    return sim->now().nanoseconds() == 1'000'000'000;
  }));
  // The timer was scheduled in the sim time base at the switch; advance sim time 1 s in 50 ms steps.
  const int before = calls;
  for (int i = 1; i <= 20; ++i) {
    publish_time(1'000'000'000 + i * 50'000'000LL);
    for (int k = 0; k < 3; ++k) exec.spin_some();
  }
  // 1 s of sim time at 100 ms: about ten calls, regardless of wall time.
  EXPECT_GE(calls - before, 5);
  EXPECT_LE(calls - before, 11);
  // Switching back to the system clock at run time.
  ASSERT_TRUE(sim->set_parameter({"use_sim_time", false}).successful);
  EXPECT_FALSE(sim->get_clock()->ros_time_is_active());
  EXPECT_GT(sim->now().nanoseconds(), 1'000'000'000'000'000'000LL);  // system time (after 2001)
  ASSERT_TRUE(sim->set_parameter({"use_sim_time", true}).successful);
  EXPECT_TRUE(sim->get_clock()->ros_time_is_active());
}

TEST_F(Exec, SpinUntilFutureCompleteTimesOut) {
  mantis::SingleThreadedExecutor exec(ctx_);
  exec.add_node(node_);
  std::promise<int> p;
  std::shared_future<int> f = p.get_future().share();
  EXPECT_EQ(exec.spin_until_future_complete(f, 30ms), mantis::FutureReturnCode::TIMEOUT);
  p.set_value(1);
  EXPECT_EQ(exec.spin_until_future_complete(f, 30ms), mantis::FutureReturnCode::SUCCESS);
}

// ---- waiting: blocking at once (spin 0) and spinning first (spin > 0) ----

namespace {
class ExecWait : public ::testing::TestWithParam<int> {
 protected:
  void SetUp() override {
    ctx_ = mantis::Context::make();
    // Intra-process off for the DDS path: the sample takes the middleware's
    // listener -> waker route into the blocked executor.
    node_ = std::make_shared<mantis::Node>(
        "exec_wait", mantis::NodeOptions().context(ctx_).use_intra_process_comms(false));
  }
  std::chrono::microseconds spin() const { return std::chrono::microseconds(GetParam()); }
  std::shared_ptr<mantis::Context> ctx_;
  std::shared_ptr<mantis::Node> node_;
};
}  // namespace

TEST_P(ExecWait, SampleArrivingWhileBlockedIsDelivered) {
  const std::string topic = unique("wait_sample");
  std::atomic<int> got{0};
  std::string last;
  auto sub = node_->create_subscription<std_msgs::msg::String>(
      topic, mantis::QoS(10).reliable(), [&](const std_msgs::msg::String& m) {
        last = m.data;
        ++got;
      });
  auto pub = node_->create_publisher<std_msgs::msg::String>(topic, mantis::QoS(10).reliable());
  ASSERT_TRUE(pub->wait_for_matched(1, 5s));
  mantis::SingleThreadedExecutor exec(ctx_);
  exec.set_wait_spin(spin());
  EXPECT_EQ(exec.wait_spin(), spin());
  exec.add_node(node_);
  exec.spin_some();  // whatever the set-up left
  for (int i = 0; i < 3; ++i) {
    // Published by another thread once this one is (most likely) blocked in
    // spin_once; delivered either way.
    std::thread writer([&, i] {
      std::this_thread::sleep_for(20ms);
      std_msgs::msg::String m;
      m.data = "sample " + std::to_string(i);
      pub->publish(m);
    });
    const int before = got;
    while (got == before && exec.spin_once(5s)) {
    }
    writer.join();
    ASSERT_EQ(got, before + 1);
    EXPECT_EQ(last, "sample " + std::to_string(i));
  }
  EXPECT_EQ(sub->received_count(), 3u);
}

TEST_P(ExecWait, CancelWakesABlockedSpin) {
  mantis::SingleThreadedExecutor exec(ctx_);
  exec.set_wait_spin(spin());
  exec.add_node(node_);
  std::atomic<bool> returned{false};
  std::thread th([&] {
    exec.spin();
    returned = true;
  });
  ASSERT_TRUE(mantis::test::eventually([&] { return exec.is_spinning(); }));
  std::this_thread::sleep_for(20ms);  // well past the spin: asleep on the condition variable
  EXPECT_FALSE(returned);
  exec.cancel();
  th.join();
  EXPECT_TRUE(returned);
  EXPECT_FALSE(exec.is_spinning());
}

TEST_P(ExecWait, TimerAndSubscriptionShareOneWait) {
  const std::string topic = unique("wait_mixed");
  std::atomic<int> samples{0}, ticks{0};
  auto sub = node_->create_subscription<std_msgs::msg::String>(
      topic, mantis::QoS(10).reliable(), [&](const std_msgs::msg::String&) { ++samples; });
  auto pub = node_->create_publisher<std_msgs::msg::String>(topic, mantis::QoS(10).reliable());
  ASSERT_TRUE(pub->wait_for_matched(1, 5s));
  auto timer = node_->create_wall_timer(10ms, [&] { ++ticks; });
  mantis::SingleThreadedExecutor exec(ctx_);
  exec.set_wait_spin(spin());
  exec.add_node(node_);
  std::thread th([&] { exec.spin(); });
  for (int i = 0; i < 5; ++i) {
    pub->publish(std_msgs::msg::String());
    std::this_thread::sleep_for(15ms);
  }
  EXPECT_TRUE(mantis::test::eventually([&] { return samples == 5 && ticks >= 3; }));
  exec.cancel();
  th.join();
  timer->cancel();
  EXPECT_EQ(samples, 5);
  EXPECT_GE(ticks, 3);
}

TEST_P(ExecWait, ShutdownWakesAMultiThreadedSpin) {
  mantis::MultiThreadedExecutor exec(3, ctx_);
  exec.set_wait_spin(spin());
  exec.add_node(node_);
  std::thread th([&] { exec.spin(); });
  ASSERT_TRUE(mantis::test::eventually([&] { return exec.is_spinning(); }));
  ctx_->shutdown();
  th.join();
  EXPECT_FALSE(exec.is_spinning());
}

INSTANTIATE_TEST_SUITE_P(Spin, ExecWait, ::testing::Values(0, 200),
                         [](const ::testing::TestParamInfo<int>& p) {
                           return "spin_" + std::to_string(p.param) + "us";
                         });

TEST_F(Exec, WaitSpinIsValidatedAndReadFromTheEnvironment) {
  mantis::SingleThreadedExecutor exec(ctx_);
  EXPECT_EQ(exec.wait_spin(), 0us);
  EXPECT_THROW(exec.set_wait_spin(-1us), std::invalid_argument);
  EXPECT_THROW(exec.set_wait_spin(1'000'001us), std::invalid_argument);
  exec.set_wait_spin(1'000'000us);
  EXPECT_EQ(exec.wait_spin(), 1'000'000us);

  ::setenv("MANTIS_EXECUTOR_SPIN_US", "75", 1);
  EXPECT_EQ(mantis::SingleThreadedExecutor(ctx_).wait_spin(), 75us);
  for (const char* bad : {"-3", "fast", "12us", "2000000"}) {
    ::setenv("MANTIS_EXECUTOR_SPIN_US", bad, 1);
    try {
      mantis::SingleThreadedExecutor e(ctx_);
      ADD_FAILURE() << "accepted MANTIS_EXECUTOR_SPIN_US=" << bad;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("MANTIS_EXECUTOR_SPIN_US"), std::string::npos) << e.what();
    }
  }
  ::unsetenv("MANTIS_EXECUTOR_SPIN_US");
  EXPECT_EQ(mantis::SingleThreadedExecutor(ctx_).wait_spin(), 0us);
}
