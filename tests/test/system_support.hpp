// Shared by the system tests: DDS isolation per test process, an executor spinning on its own
// thread, polling helpers and the pipeline's components built in one Context.
#pragma once

#include <dlfcn.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "mantis_container/component.hpp"
#include "mantis_container/component_manager.hpp"
#include "mantis_runtime/context.hpp"
#include "mantis_runtime/executor.hpp"
#include "mantis_runtime/node.hpp"

namespace mantis_system_tests
{

/// Puts this process in its own ROS domain on loopback (from the pid; `base` separates the test
/// executables), so parallel ctest runs never see each other. Call before any Context is made.
inline unsigned isolate_domain(unsigned base)
{
  const unsigned domain = base + static_cast<unsigned>(::getpid()) % 20;
  ::setenv("ROS_DOMAIN_ID", std::to_string(domain).c_str(), 1);
  ::setenv("ROS_LOCALHOST_ONLY", "1", 1);
  return domain;
}

/// Polls `pred` every 10 ms until it holds or `timeout` passes.
inline bool eventually(const std::function<bool()> & pred, std::chrono::milliseconds timeout)
{
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!pred()) {
    if (std::chrono::steady_clock::now() >= deadline) {return false;}
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}

/// Constructs component `plugin` of `package` from its library in the component index, as the
/// container does (the library stays loaded). For components whose library exports no CMake
/// target. Throws std::runtime_error naming package, plugin and library when it cannot.
inline mantis::components::NodeInstance load_component(const std::string & package,
  const std::string & plugin, const mantis::NodeOptions & options)
{
  std::string error;
  const std::string library = mantis::components::find_component_library(package, plugin, error);
  if (library.empty()) {throw std::runtime_error(error);}
  if (::dlopen(library.c_str(), RTLD_NOW | RTLD_GLOBAL) == nullptr) {
    throw std::runtime_error("cannot load " + library + ": " + ::dlerror());
  }
  const mantis::components::Factory * factory = mantis::components::find_factory(plugin);
  if (factory == nullptr) {throw std::runtime_error(library + " does not register " + plugin);}
  return (*factory)(options);
}

/// The trained detector model set to use: $MANTIS_TEST_MODELS_DIR when set, else the installed
/// share/mantis_detection/models or the workspace's config/models (the first with a
/// manifest.yaml); "" when there is none.
inline std::string detector_models_dir()
{
  if (const char * env = std::getenv("MANTIS_TEST_MODELS_DIR"); env != nullptr && *env != '\0') {
    return env;
  }
  for (const char * dir : {MANTIS_INSTALLED_MODELS_DIR, MANTIS_WORKSPACE_MODELS_DIR}) {
    if (std::filesystem::exists(std::filesystem::path(dir) / "manifest.yaml")) {return dir;}
  }
  return {};
}

/// An executor spinning its nodes on a background thread until destroyed.
class BackgroundSpin
{
public:
  explicit BackgroundSpin(const std::shared_ptr<mantis::Context> & ctx)
  : exec_(std::make_unique<mantis::SingleThreadedExecutor>(ctx)) {}
  ~BackgroundSpin() {stop();}
  BackgroundSpin(const BackgroundSpin &) = delete;
  BackgroundSpin & operator=(const BackgroundSpin &) = delete;

  void add(const std::shared_ptr<mantis::Node> & node)
  {
    exec_->add_node(node);
    nodes_.push_back(node);
  }
  void start() {thread_ = std::thread([this] {exec_->spin();});}
  void stop()
  {
    if (thread_.joinable()) {
      exec_->cancel();
      thread_.join();
    }
  }

private:
  std::unique_ptr<mantis::SingleThreadedExecutor> exec_;
  std::vector<std::shared_ptr<mantis::Node>> nodes_;
  std::thread thread_;
};

}  // namespace mantis_system_tests
