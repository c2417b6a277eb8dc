// Time and clocks: system time, steady time and ROS time (system time, or
// the simulation time received on /clock when use_sim_time is true).
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <mutex>

#include "builtin_interfaces/msg/time.hpp"

namespace mantis {

enum class ClockType : std::uint8_t { system_time, steady_time, ros_time };

/// A point in time on one clock, in nanoseconds.
class Time {
 public:
  constexpr Time() = default;
  constexpr explicit Time(std::int64_t ns, ClockType type = ClockType::ros_time)
      : ns_(ns), type_(type) {}
  explicit Time(const builtin_interfaces::msg::Time& msg, ClockType type = ClockType::ros_time);

  constexpr std::int64_t nanoseconds() const { return ns_; }
  constexpr double seconds() const { return static_cast<double>(ns_) * 1e-9; }
  constexpr ClockType get_clock_type() const { return type_; }
  builtin_interfaces::msg::Time to_msg() const;

  constexpr auto operator<=>(const Time& o) const { return ns_ <=> o.ns_; }
  constexpr bool operator==(const Time& o) const { return ns_ == o.ns_; }
  constexpr Time operator+(std::chrono::nanoseconds d) const { return Time(ns_ + d.count(), type_); }
  constexpr Time operator-(std::chrono::nanoseconds d) const { return Time(ns_ - d.count(), type_); }
  constexpr std::chrono::nanoseconds operator-(const Time& o) const {
    return std::chrono::nanoseconds(ns_ - o.ns_);
  }

 private:
  std::int64_t ns_ = 0;
  ClockType type_ = ClockType::ros_time;
};

class Clock {
 public:
  explicit Clock(ClockType type = ClockType::system_time) : type_(type) {}

  Time now() const;
  ClockType get_clock_type() const { return type_; }

  /// ROS clocks only: while active, now() is the last time given to
  /// set_ros_time_override (0 until the first /clock message).
  bool ros_time_is_active() const { return override_active_.load(); }
  void set_ros_time_override_active(bool active);
  void set_ros_time_override(std::int64_t ns);

 private:
  ClockType type_;
  std::atomic<bool> override_active_{false};
  std::atomic<std::int64_t> override_ns_{0};
};

}  // namespace mantis
