// The process-wide state of the runtime: one DDS participant shared by every
// node, the intra-process manager, the graph cache, and the shutdown flag.
//
//   int main(int argc, char** argv) {
//     auto context = mantis::init(argc, argv);   // parses --ros-args, SIGINT/SIGTERM -> shutdown
//     auto node = std::make_shared<mantis::Node>("talker");
//     mantis::spin(node);                        // returns after Ctrl-C
//   }
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "mantis_runtime/names.hpp"

namespace mantis::rmw {
class Participant;
}

namespace mantis {

namespace detail {
class Waker;
class IntraProcessManager;
class GraphCache;
}  // namespace detail

struct InitOptions {
  /// DDS domain; default ROS_DOMAIN_ID (0 when unset).
  std::optional<std::uint32_t> domain_id;
  /// Loopback only; default from ROS_LOCALHOST_ONLY / ROS_AUTOMATIC_DISCOVERY_RANGE.
  std::optional<bool> localhost_only;
  /// SIGINT and SIGTERM shut down every context (only for init()).
  bool install_signal_handlers = true;
};

class Context : public std::enable_shared_from_this<Context> {
 public:
  /// Creates a context and its DDS participant. `args` is a full argument
  /// vector (argv[0] first); its --ros-args part applies to every node.
  /// Throws std::invalid_argument for bad arguments, std::runtime_error when
  /// the middleware cannot start.
  static std::shared_ptr<Context> make(const std::vector<std::string>& args = {},
                                       const InitOptions& options = {});
  ~Context();
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;

  bool ok() const;
  /// Idempotent. Wakes every executor spinning nodes of this context.
  void shutdown(const std::string& reason = "user request");
  const std::string& shutdown_reason() const;
  /// Blocks for `d` or until shutdown; false if shut down.
  bool sleep_for(std::chrono::nanoseconds d);

  const RosArguments& arguments() const { return arguments_; }
  /// The DDS Security enclave of this context's participant: `--ros-args
  /// --enclave`, default "/".
  const std::string& enclave() const { return enclave_; }
  std::uint32_t domain_id() const { return domain_id_; }

  rmw::Participant& participant() { return *participant_; }
  detail::IntraProcessManager& intra_process() { return *intra_process_; }
  detail::GraphCache& graph() { return *graph_; }

  /// Executors register their waker so that shutdown wakes them.
  void add_waker(const std::shared_ptr<detail::Waker>& waker);

 private:
  Context() = default;
  void wake_all();

  RosArguments arguments_;
  std::uint32_t domain_id_ = 0;
  std::string enclave_ = "/";
  std::unique_ptr<rmw::Participant> participant_;
  std::unique_ptr<detail::IntraProcessManager> intra_process_;
  std::unique_ptr<detail::GraphCache> graph_;
  mutable std::mutex mutex_;
  bool ok_ = true;
  std::string shutdown_reason_;
  std::vector<std::weak_ptr<detail::Waker>> wakers_;
};

/// Creates the default context from the process arguments (strips nothing:
/// use Context::arguments().unparsed for the non-ROS ones). Calling it twice
/// throws std::logic_error unless the previous default context was shut down.
std::shared_ptr<Context> init(int argc, const char* const* argv, const InitOptions& options = {});
/// The default context; created with no arguments on first use if init() was not called.
std::shared_ptr<Context> default_context();
/// ok() / shutdown() of the default context (ok() is false before init()).
bool ok();
void shutdown();

}  // namespace mantis
