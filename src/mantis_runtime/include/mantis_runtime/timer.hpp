// Timers run by executors: wall timers on the steady clock, and timers on
// the node's ROS clock that follow simulation time when use_sim_time is true.
#pragma once

#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <mutex>

#include "mantis_runtime/clock.hpp"
#include "mantis_runtime/detail/core.hpp"

namespace mantis {

class TimerBase : public detail::Executable {
 public:
  using Callback = std::function<void()>;
  /// `clock` null: steady (wall) timer.
  TimerBase(std::shared_ptr<detail::NodeBase> node, std::shared_ptr<CallbackGroup> group,
            std::chrono::nanoseconds period, Callback callback, std::shared_ptr<Clock> clock);

  std::chrono::nanoseconds period() const { return period_; }
  void cancel();
  bool is_canceled() const { return canceled_.load(); }
  /// Restarts the period from now (and un-cancels).
  void reset();
  /// How often the callback has run.
  std::uint64_t call_count() const { return calls_.load(); }
  /// Time until the next expiry (negative when overdue).
  std::chrono::nanoseconds time_until_trigger() const;

  bool try_claim() override;
  void execute() override;
  std::optional<detail::SteadyTime> next_deadline() const override;

 private:
  std::int64_t clock_now() const;

  std::chrono::nanoseconds period_;
  Callback callback_;
  std::shared_ptr<Clock> clock_;  // null: steady
  mutable std::mutex mutex_;
  std::int64_t next_ns_ = 0;      // on the timer's clock
  bool sim_ = false;              // next_ns_ is in simulation time
  std::atomic<int> claimed_{0};
  std::atomic<bool> canceled_{false};
  std::atomic<std::uint64_t> calls_{0};
};

using Timer = TimerBase;

}  // namespace mantis
