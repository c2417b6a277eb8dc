// Copyright 2026 Mantis developers. Apache-2.0.
// Loads a talker and a listener into a component manager, lets one image pass between them,
// and unloads both, CYCLES times after a warm-up. Driven by test_reload_leaks.sh under
// heaptrack: with --no-teardown the process ends with _exit() right after the last cycle, so
// every allocation still live at that moment is reported and two runs with different cycle
// counts show what grows per cycle; without it the process tears down normally and heaptrack
// reports what was never freed.
#include <malloc.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>

#include "components/test_components.hpp"
#include "mantis_container/component_manager.hpp"
#include "mantis_runtime/context.hpp"
#include "mantis_runtime/executor.hpp"
#include "mantis_runtime/logging.hpp"

namespace
{

struct Options
{
  int warmup = 50;
  int cycles = 1000;
  bool teardown = true;
};

Options parse(int argc, char ** argv)
{
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--no-teardown") {
      o.teardown = false;
    } else if ((a == "--cycles" || a == "--warmup") && i + 1 < argc) {
      (a == "--cycles" ? o.cycles : o.warmup) = std::stoi(argv[++i]);
    } else {
      throw std::invalid_argument("unknown argument '" + a +
              "' (usage: component_reload_cycles [--warmup N] [--cycles N] [--no-teardown])");
    }
  }
  return o;
}

mantis::components::LoadRequest request(const std::string & cls, const std::string & name)
{
  mantis::components::LoadRequest r;
  r.package = "mantis_container_test";
  r.plugin = "mantis_container_test::" + cls;
  r.node_name = name;
  return r;
}

// One cycle: both components loaded, one image from the talker reaches the listener, both
// unloaded; their instances must be gone afterwards.
void cycle(mantis::components::ComponentManager & manager)
{
  auto & p = mantis_container_test::probe();
  const int received = p.received.load();
  const auto listener = manager.load(request("Listener", "cycled_listener"));
  auto talker_req = request("Talker", "cycled_talker");
  talker_req.parameters = {mantis::Parameter{"size", mantis::ParameterValue(int64_t{1024})},
    mantis::Parameter{"period_ms", mantis::ParameterValue(int64_t{1})}};
  const auto talker = manager.load(talker_req);
  if (!listener.success || !talker.success) {
    throw std::runtime_error("load failed: " + listener.error_message + talker.error_message);
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (p.received.load() == received) {
    if (std::chrono::steady_clock::now() > deadline) {
      throw std::runtime_error("no image reached the listener within 10 s");
    }
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  std::string error;
  if (!manager.unload(talker.unique_id, error) || !manager.unload(listener.unique_id, error)) {
    throw std::runtime_error("unload failed: " + error);
  }
  if (p.live_listeners.load() != 0 || !manager.list().empty()) {
    throw std::runtime_error("a component outlived its unload");
  }
}

}  // namespace

int main(int argc, char ** argv)
{
  try {
    const Options o = parse(argc, argv);
    ::setenv("MANTIS_PREFIX_PATH", MANTIS_TEST_PREFIX, 0);
    mantis::init(argc, argv);
    auto node = std::make_shared<mantis::Node>("reload_manager");
    // The manager logs each load and unload at info level into /rosout, whose history is
    // 1,000 samples deep (transient-local, as in ROS 2); those lines carry growing ids, so
    // the retained text would change length between runs. Growth is measured without them.
    node->get_logger().set_level(mantis::LogSeverity::warn);
    auto executor = std::make_shared<mantis::SingleThreadedExecutor>();
    executor->add_node(node);
    auto manager = std::make_unique<mantis::components::ComponentManager>(node, executor, false);
    std::thread spinner([&] {executor->spin();});
    while (!executor->is_spinning()) {std::this_thread::yield();}

    for (int i = 0; i < o.warmup; ++i) {cycle(*manager);}
    malloc_trim(0);
    const std::size_t start = mallinfo2().uordblks;
    for (int i = 0; i < o.cycles; ++i) {
      cycle(*manager);
      if ((i + 1) % 250 == 0) {std::fprintf(stderr, "  %d/%d cycles\n", i + 1, o.cycles);}
    }
    // Let middleware threads finish with the last cycle's entities before anything is counted.
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    malloc_trim(0);
    const std::size_t end = mallinfo2().uordblks;
    std::printf("cycles %d heap_growth_bytes_per_cycle %.1f\n", o.cycles,
      o.cycles > 0 ? (static_cast<double>(end) - static_cast<double>(start)) / o.cycles : 0.0);
    std::fflush(stdout);
    if (!o.teardown) {_exit(0);}

    manager.reset();
    executor->cancel();
    spinner.join();
    executor->remove_node(node);
    node.reset();
    mantis::shutdown();
    return 0;
  } catch (const std::exception & e) {
    std::fprintf(stderr, "component_reload_cycles: %s\n", e.what());
    return 1;
  }
}
