// Copyright 2026 Mantis developers. Apache-2.0.
// The component manager in-process: loading by package/class through the component index,
// zero-copy between composed components, failures that leave the container running,
// and load/unload cycles that do not leak.
#include <gtest/gtest.h>
#include <malloc.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <memory>
#include <string>
#include <thread>

#include "components/test_components.hpp"
#include "mantis_container/component_manager.hpp"
#include "mantis_runtime/context.hpp"
#include "mantis_runtime/executor.hpp"

using mantis::components::ComponentManager;
using mantis::components::LoadRequest;

namespace
{

class ComponentManagerTest : public ::testing::Test
{
protected:
  static void SetUpTestSuite()
  {
    ::setenv("MANTIS_PREFIX_PATH", MANTIS_TEST_PREFIX, 1);
    ::setenv("ROS_DOMAIN_ID", std::to_string(100 + ::getpid() % 100).c_str(), 1);
    ::setenv("ROS_LOCALHOST_ONLY", "1", 1);
  }
  void SetUp() override {start(false);}
  void start(bool isolated)
  {
    node = std::make_shared<mantis::Node>("test_manager");
    executor = std::make_shared<mantis::SingleThreadedExecutor>();
    executor->add_node(node);
    manager = std::make_unique<ComponentManager>(node, executor, isolated);
    spinner = std::thread([this] {executor->spin();});
    // stop() may follow at once: its cancel() must reach a spin that has begun.
    while (!executor->is_spinning()) {std::this_thread::yield();}
  }
  void TearDown() override {stop();}
  void stop()
  {
    mantis_container_test::probe().release = true;   // a Blocker's callback returns
    manager.reset();
    executor->cancel();
    spinner.join();
    executor->remove_node(node);
  }
  LoadRequest request(const std::string & cls, const std::string & name = "")
  {
    LoadRequest r;
    r.package = "mantis_container_test";
    r.plugin = "mantis_container_test::" + cls;
    r.node_name = name;
    return r;
  }
  template<class F>
  static bool wait_for(F && cond, std::chrono::milliseconds timeout = std::chrono::seconds(10))
  {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < end) {
      if (cond()) {return true;}
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return cond();
  }

  std::shared_ptr<mantis::Node> node;
  std::shared_ptr<mantis::Executor> executor;
  std::unique_ptr<ComponentManager> manager;
  std::thread spinner;
};

}  // namespace

TEST_F(ComponentManagerTest, ComposedComponentsShareA4MBImageByPointer)
{
  auto & p = mantis_container_test::probe();
  p.received = 0;
  const auto listener = manager->load(request("Listener"));
  ASSERT_TRUE(listener.success) << listener.error_message;
  auto talker_req = request("Talker", "camera");
  talker_req.node_namespace = "/sensors";
  talker_req.remap_rules = {"image:=/listener/../image"};
  talker_req.remap_rules = {"/sensors/image:=/image"};
  const auto talker = manager->load(talker_req);
  ASSERT_TRUE(talker.success) << talker.error_message;
  EXPECT_EQ(talker.full_node_name, "/sensors/camera");
  ASSERT_TRUE(wait_for([&] {return p.received.load() >= 3;}));
  // The same object the talker handed over reached the listener.
  ASSERT_TRUE(wait_for([&] {return p.last_received.load() == p.last_published.load();}));
  EXPECT_EQ(manager->list().size(), 2u);
}

TEST_F(ComponentManagerTest, FailuresNameLibraryAndClassAndTheContainerGoesOn)
{
  auto r = manager->load(request("Throwing"));
  EXPECT_FALSE(r.success);
  EXPECT_NE(r.error_message.find("constructor of 'mantis_container_test::Throwing'"),
    std::string::npos) << r.error_message;
  EXPECT_NE(r.error_message.find("laser stage not connected"), std::string::npos);
  EXPECT_NE(r.error_message.find("libmantis_container_test_components.so"), std::string::npos);

  r = manager->load(request("NoSuchClass"));
  EXPECT_FALSE(r.success);
  EXPECT_NE(r.error_message.find("plugin 'mantis_container_test::NoSuchClass' is not registered "
    "by package 'mantis_container_test' (it registers: "), std::string::npos) << r.error_message;

  LoadRequest missing = request("Talker");
  missing.library = "/nonexistent/libghost.so";
  r = manager->load(missing);
  EXPECT_FALSE(r.success);
  EXPECT_NE(r.error_message.find("cannot load library '/nonexistent/libghost.so'"),
    std::string::npos) << r.error_message;

  LoadRequest pkg = request("Talker");
  pkg.package = "ghost_pkg";
  EXPECT_FALSE(manager->load(pkg).success);

  std::string error;
  EXPECT_FALSE(manager->unload(999, error));
  EXPECT_EQ(error, "no component with unique id 999");
  // Still serving.
  const auto ok = manager->load(request("Listener", "still_here"));
  EXPECT_TRUE(ok.success) << ok.error_message;
}

TEST_F(ComponentManagerTest, ThrowingCallbacksAreCountedAndSurvived)
{
  const auto bad = manager->load(request("BadCallback"));
  ASSERT_TRUE(bad.success) << bad.error_message;
  const auto good = manager->load(request("Listener", "neighbour"));
  ASSERT_TRUE(good.success);
  ASSERT_TRUE(wait_for([&] {return manager->callback_exceptions(bad.unique_id) >= 3;}));
  EXPECT_EQ(manager->callback_exceptions(good.unique_id), 0u);
  std::string error;
  EXPECT_TRUE(manager->unload(bad.unique_id, error)) << error;
  EXPECT_EQ(manager->list().size(), 1u);
}

TEST_F(ComponentManagerTest, UnloadDestroysTheComponentOverAThousandCycles)
{
  auto & p = mantis_container_test::probe();
  const int before = p.live_listeners.load();
  auto cycle = [&] {
      const auto r = manager->load(request("Listener", "cycled"));
      ASSERT_TRUE(r.success) << r.error_message;
      EXPECT_EQ(p.live_listeners.load(), before + 1);
      std::string error;
      ASSERT_TRUE(manager->unload(r.unique_id, error)) << error;
      EXPECT_EQ(p.live_listeners.load(), before);   // the instance is gone right after unload
    };
  for (int i = 0; i < 50; ++i) {cycle();}
  malloc_trim(0);
  const std::size_t start = mallinfo2().uordblks;
  for (int i = 0; i < 1000; ++i) {cycle();}
  malloc_trim(0);
  const std::size_t end = mallinfo2().uordblks;
  EXPECT_TRUE(manager->list().empty());
  // Heap growth is reported, not asserted here: the middleware's discovery bookkeeping grows
  // per created-and-deleted endpoint (Cyclone DDS 0.10.2: ~13 kB per cycle of two
  // components). component_reload_leak_test attributes the growth with heaptrack and
  // asserts that none of it comes from Mantis code, and runs 1,000 cycles under valgrind.
  RecordProperty("heap_growth_bytes_per_cycle", std::to_string((static_cast<double>(end) -
    static_cast<double>(start)) / 1000.0));
}

// A component stuck in a callback starves its neighbours on the container's shared
// single-threaded executor; with --isolated each component has its own executor and the
// others keep running.
TEST_F(ComponentManagerTest, IsolatedExecutorsKeepNeighboursOfAStuckComponentRunning)
{
  auto & p = mantis_container_test::probe();
  for (const bool isolated : {false, true}) {
    SCOPED_TRACE(isolated ? "isolated" : "shared executor");
    stop();
    start(isolated);
    p.release = false;
    p.blocked = false;
    auto talker_req = request("Talker");
    talker_req.parameters = {mantis::Parameter{"size", mantis::ParameterValue(int64_t{1024})},
      mantis::Parameter{"period_ms", mantis::ParameterValue(int64_t{10})}};
    ASSERT_TRUE(manager->load(talker_req).success);
    ASSERT_TRUE(manager->load(request("Listener")).success);
    ASSERT_TRUE(manager->load(request("Blocker")).success);
    ASSERT_TRUE(wait_for([&] {return p.blocked.load();}));
    const int before = p.received.load();
    if (isolated) {
      EXPECT_TRUE(wait_for([&] {return p.received.load() >= before + 5;}))
        << "the listener stopped while another component was stuck";
    } else {
      // The only executor thread is inside the Blocker's callback: nothing else can run.
      std::this_thread::sleep_for(std::chrono::milliseconds(300));
      EXPECT_LE(p.received.load(), before + 1);
    }
    p.release = true;
  }
}
