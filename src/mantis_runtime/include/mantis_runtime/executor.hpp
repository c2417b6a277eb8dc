// Executors run the callbacks of nodes: subscriptions, timers, services,
// clients. They sleep on a condition variable that data arrival, timers,
// intra-process pushes, service traffic and shutdown notify.
//
// Waiting can start with a spin (set_wait_spin(), or MANTIS_EXECUTOR_SPIN_US
// in the environment when the executor is made): the waiting thread polls for
// new work for that long, yielding between polls, before it sleeps. Work that
// arrives within the spin then runs without the sleep/wake-up of a thread
// (on the development VM about 12 us per inter-process hop), at the cost of a
// core kept busy for up to the spin after each wake-up. Off (0) by default.
//
// A callback that throws std::exception is caught, logged with the node name
// and counted (Node::callback_exception_count()); spinning goes on.
#pragma once

#include <atomic>
#include <chrono>
#include <future>
#include <memory>
#include <mutex>
#include <vector>

#include "mantis_runtime/context.hpp"
#include "mantis_runtime/detail/core.hpp"

namespace mantis {

class Node;

enum class FutureReturnCode { SUCCESS, INTERRUPTED, TIMEOUT };

class Executor {
 public:
  explicit Executor(std::shared_ptr<Context> context = nullptr);
  virtual ~Executor();
  Executor(const Executor&) = delete;
  Executor& operator=(const Executor&) = delete;

  /// A node belongs to at most one executor (std::runtime_error otherwise).
  void add_node(Node& node);
  void add_node(const std::shared_ptr<Node>& node) { add_node(*node); }
  /// Safe while spinning on another thread: returns once no callback of the
  /// node runs any more (unless called from one of its callbacks).
  void remove_node(Node& node);
  void remove_node(const std::shared_ptr<Node>& node) { remove_node(*node); }

  /// Runs callbacks until cancel() or shutdown of the context.
  virtual void spin();
  /// Runs the work that is ready now (bounded by max_duration when > 0), then returns.
  void spin_some(std::chrono::nanoseconds max_duration = std::chrono::nanoseconds(0));
  /// Waits up to `timeout` (negative: no limit) for one callback and runs it.
  /// Returns true when one ran.
  bool spin_once(std::chrono::nanoseconds timeout = std::chrono::nanoseconds(-1));

  template <class FutureT>
  FutureReturnCode spin_until_future_complete(
      const FutureT& future, std::chrono::nanoseconds timeout = std::chrono::nanoseconds(-1)) {
    const auto start = std::chrono::steady_clock::now();
    while (true) {
      if (future.wait_for(std::chrono::seconds(0)) == std::future_status::ready) {
        return FutureReturnCode::SUCCESS;
      }
      if (!context_->ok() || canceled_.load()) return FutureReturnCode::INTERRUPTED;
      auto slice = std::chrono::nanoseconds(std::chrono::milliseconds(50));
      if (timeout >= std::chrono::nanoseconds(0)) {
        const auto left = timeout - (std::chrono::steady_clock::now() - start);
        if (left <= std::chrono::nanoseconds(0)) return FutureReturnCode::TIMEOUT;
        slice = std::min(slice, std::chrono::duration_cast<std::chrono::nanoseconds>(left));
      }
      // The slice bounds the wait when another thread completes the future.
      spin_once(slice);
    }
  }

  /// Makes spin() return (and spin_once stop waiting). Spinning again resets it.
  void cancel();
  /// How long a thread waiting for work polls before it sleeps (0: sleep at
  /// once). Throws std::invalid_argument when negative or over 1 s. Safe while
  /// spinning; takes effect at the next wait.
  void set_wait_spin(std::chrono::microseconds spin);
  std::chrono::microseconds wait_spin() const;
  bool is_spinning() const { return spinning_.load(); }
  const std::shared_ptr<Context>& context() const { return context_; }

 protected:
  /// Picks one ready executable (claimed, group entered) and runs it.
  /// Waits until `deadline` (none: no limit); false when nothing ran.
  bool run_one(std::optional<detail::SteadyTime> deadline, bool wait);
  void execute(const std::shared_ptr<detail::Executable>& e);

  std::shared_ptr<Context> context_;
  std::shared_ptr<detail::Waker> waker_;
  std::atomic<bool> canceled_{false};
  std::atomic<bool> spinning_{false};
  bool multi_threaded_ = false;

 private:
  std::shared_ptr<detail::Executable> pick(std::optional<detail::SteadyTime>& next_timer);

  std::mutex pick_mutex_;
  std::vector<std::weak_ptr<detail::NodeBase>> nodes_;
  std::vector<std::shared_ptr<detail::Executable>> scratch_;
  std::size_t rotation_ = 0;
};

class SingleThreadedExecutor : public Executor {
 public:
  using Executor::Executor;
};

class MultiThreadedExecutor : public Executor {
 public:
  /// n_threads 0: std::thread::hardware_concurrency() (at least 2).
  explicit MultiThreadedExecutor(std::size_t n_threads = 0, std::shared_ptr<Context> context = nullptr);
  void spin() override;
  std::size_t number_of_threads() const { return n_threads_; }

 private:
  std::size_t n_threads_;
};

/// Spins `node` on a SingleThreadedExecutor until shutdown.
void spin(const std::shared_ptr<Node>& node);
void spin(Node& node);
/// Runs what is ready now for `node`.
void spin_some(const std::shared_ptr<Node>& node);
void spin_some(Node& node);

}  // namespace mantis
