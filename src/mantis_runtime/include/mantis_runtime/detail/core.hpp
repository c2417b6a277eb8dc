// Internals shared by nodes, entities and executors. Not API.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <map>
#include <mutex>
#include <optional>
#include <thread>
#include <string>
#include <vector>

#include "mantis_rmw/gid.hpp"
#include "mantis_runtime/callback_group.hpp"
#include "mantis_runtime/context.hpp"
#include "mantis_runtime/logging.hpp"
#include "mantis_runtime/names.hpp"

namespace mantis {
class Clock;
}

namespace mantis::detail {

using SteadyTime = std::chrono::steady_clock::time_point;

/// What an executor sleeps on: data, timers, intra-process pushes, service
/// traffic and shutdown all notify it.
///
/// With a spin time set, wait() first polls for a notification for up to that
/// long, yielding the core between polls, and only then blocks on the
/// condition variable: work that comes within the spin is picked up without a
/// futex sleep and wake-up (which is most of an inter-process hop's latency),
/// at the price of a busy core while it spins.
class Waker {
 public:
  void notify() {
    {
      std::lock_guard lock(mutex_);
      pending_.store(true);
    }
    cv_.notify_all();
  }
  void clear() {
    std::lock_guard lock(mutex_);
    pending_.store(false);
  }
  /// Waits until notified or `deadline` (none: no limit).
  void wait(std::optional<SteadyTime> deadline) {
    if (const auto spin = std::chrono::nanoseconds(spin_ns_.load(std::memory_order_relaxed)); spin.count() > 0) {
      auto until = std::chrono::steady_clock::now() + spin;
      if (deadline && *deadline < until) until = *deadline;
      while (!pending_.load()) {
        if (std::chrono::steady_clock::now() >= until) break;
        std::this_thread::yield();
      }
      if (pending_.load() || (deadline && std::chrono::steady_clock::now() >= *deadline)) return;
    }
    std::unique_lock lock(mutex_);
    if (deadline) {
      cv_.wait_until(lock, *deadline, [&] { return pending_.load(); });
    } else {
      cv_.wait(lock, [&] { return pending_.load(); });
    }
  }
  /// How long wait() polls before it blocks (0: blocks at once).
  void set_spin(std::chrono::nanoseconds spin) { spin_ns_.store(spin.count(), std::memory_order_relaxed); }
  std::chrono::nanoseconds spin() const { return std::chrono::nanoseconds(spin_ns_.load(std::memory_order_relaxed)); }

 private:
  std::mutex mutex_;
  std::condition_variable cv_;
  std::atomic<bool> pending_{false};  // written under mutex_, read by the spin without it
  std::atomic<std::int64_t> spin_ns_{0};
};

class NodeBase;

/// Something an executor runs: subscription, timer, service, client.
class Executable {
 public:
  Executable(std::shared_ptr<NodeBase> node, std::shared_ptr<CallbackGroup> group);
  virtual ~Executable() = default;
  Executable(const Executable&) = delete;
  Executable& operator=(const Executable&) = delete;

  /// Called by the executor while it picks work (serialised per executor):
  /// true when there is work and it is now reserved for one execute() call.
  virtual bool try_claim() = 0;
  /// Runs the reserved work (outside the executor's lock; may run
  /// concurrently with itself in a reentrant group).
  virtual void execute() = 0;
  /// Steady-clock time of the next timer expiry, if any.
  virtual std::optional<SteadyTime> next_deadline() const { return std::nullopt; }

  const std::shared_ptr<CallbackGroup>& callback_group() const { return group_; }
  NodeBase& node() const { return *node_; }
  const std::shared_ptr<NodeBase>& node_ptr() const { return node_; }

 protected:
  std::shared_ptr<NodeBase> node_;
  std::shared_ptr<CallbackGroup> group_;
};

/// The state of a node that entities and executors share. Kept alive by the
/// Node and by its entities; executors hold it weakly.
class NodeBase : public std::enable_shared_from_this<NodeBase> {
 public:
  NodeBase(std::shared_ptr<Context> context, std::string name, std::string ns,
           std::vector<RemapRule> local_remaps, bool use_intra_process);
  ~NodeBase();

  Context& context() const { return *context_; }
  const std::shared_ptr<Context>& context_ptr() const { return context_; }
  const std::string& name() const { return name_; }
  const std::string& ns() const { return ns_; }
  const std::string& fqn() const { return fqn_; }
  bool use_intra_process() const { return use_intra_process_; }
  const Logger& logger() const { return logger_; }
  void set_logger(Logger l) { logger_ = std::move(l); }

  /// Expands and remaps a topic/service name. Throws std::invalid_argument.
  std::string resolve(const std::string& name, std::string_view what) const;

  const std::shared_ptr<CallbackGroup>& default_group() const { return default_group_; }
  std::shared_ptr<CallbackGroup> group_or_default(std::shared_ptr<CallbackGroup> g) const {
    return g ? g : default_group_;
  }
  void add_executable(const std::shared_ptr<Executable>& e);
  /// Live executables (expired ones are pruned).
  void collect(std::vector<std::shared_ptr<Executable>>& out);
  /// The node is being destroyed: executors get no more work from it.
  void close() { closing_.store(true); }

  /// Wakes the executor the node is attached to.
  void notify();
  /// Executor attachment (one executor per node). Throws std::runtime_error
  /// when already attached to another.
  void attach(const std::shared_ptr<Waker>& waker);
  void detach(const Waker* waker);

  /// In-flight callback accounting, so that removing/destroying a node waits
  /// for its running callbacks.
  void enter_callback();
  void leave_callback();
  /// Waits until no callback of this node runs (except one on this thread).
  void wait_idle();

  void count_exception() { exceptions_.fetch_add(1, std::memory_order_relaxed); }
  std::uint64_t exception_count() const { return exceptions_.load(); }
  /// The count of messages this node's publishers of `topic` serialised: one counter per
  /// topic, handed to each publisher at construction so a publish only increments it.
  std::shared_ptr<std::atomic<std::uint64_t>> serialization_counter(const std::string& topic) {
    std::lock_guard lock(serializations_mutex_);
    auto& c = serializations_[topic];
    if (!c) c = std::make_shared<std::atomic<std::uint64_t>>(0);
    return c;
  }
  /// Topics with at least one serialised message, and their counts (for zero-copy checks).
  std::map<std::string, std::uint64_t> serialization_counts() const {
    std::lock_guard lock(serializations_mutex_);
    std::map<std::string, std::uint64_t> out;
    for (const auto& [topic, c] : serializations_) {
      if (const std::uint64_t n = c->load(); n > 0) out.emplace(topic, n);
    }
    return out;
  }

  /// Graph registration of this node's endpoints.
  void add_endpoint(const rmw::Gid& gid, bool is_writer);
  void remove_endpoint(const rmw::Gid& gid);

  std::shared_ptr<Clock> clock;

 private:
  std::shared_ptr<Context> context_;
  std::string name_, ns_, fqn_;
  std::vector<RemapRule> remaps_;
  bool use_intra_process_;
  Logger logger_;
  std::shared_ptr<CallbackGroup> default_group_;
  std::uint64_t graph_id_ = 0;

  mutable std::mutex mutex_;
  std::vector<std::weak_ptr<Executable>> executables_;
  std::weak_ptr<Waker> waker_;
  bool attached_ = false;

  std::mutex idle_mutex_;
  std::condition_variable idle_cv_;
  int in_flight_ = 0;
  std::vector<std::thread::id> running_threads_;
  std::atomic<std::uint64_t> exceptions_{0};
  mutable std::mutex serializations_mutex_;
  std::map<std::string, std::shared_ptr<std::atomic<std::uint64_t>>> serializations_;
  std::atomic<bool> closing_{false};
};

/// The wall clock in ns since the Unix epoch.
std::int64_t system_now_ns();

}  // namespace mantis::detail
