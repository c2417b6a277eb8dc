// QoS of publishers and subscriptions: the middleware's QosProfile with
// rclcpp-style builders and the ROS 2 presets.
#pragma once

#include <cstddef>

#include "mantis_rmw/qos.hpp"

namespace mantis {

using rmw::Durability;
using rmw::History;
using rmw::Reliability;
using QosProfile = rmw::QosProfile;

/// A QoS profile with fluent setters. Converts implicitly from a depth
/// (`create_publisher<T>("x", 10)` = reliable, volatile, keep_last 10) and
/// from an rmw profile.
class QoS {
 public:
  QoS(std::size_t depth) { profile_.depth = static_cast<std::int32_t>(depth); }  // NOLINT
  QoS(const QosProfile& profile) : profile_(profile) {}                           // NOLINT

  QoS& keep_last(std::size_t depth) {
    profile_.history = History::keep_last;
    profile_.depth = static_cast<std::int32_t>(depth);
    return *this;
  }
  QoS& keep_all() { profile_.history = History::keep_all; return *this; }
  QoS& reliable() { profile_.reliability = Reliability::reliable; return *this; }
  QoS& best_effort() { profile_.reliability = Reliability::best_effort; return *this; }
  QoS& durability_volatile() { profile_.durability = Durability::volatile_; return *this; }
  QoS& transient_local() { profile_.durability = Durability::transient_local; return *this; }
  QoS& deadline(rmw::DurationNs ns) { profile_.deadline = ns; return *this; }
  QoS& lifespan(rmw::DurationNs ns) { profile_.lifespan = ns; return *this; }

  const QosProfile& profile() const { return profile_; }
  QosProfile& profile() { return profile_; }
  operator const QosProfile&() const { return profile_; }  // NOLINT
  bool operator==(const QoS&) const = default;

 private:
  QosProfile profile_;
};

/// best effort, volatile, keep_last 5 (rmw_qos_profile_sensor_data).
inline QoS SensorDataQoS() { return QoS(QosProfile::sensor_data()); }
/// reliable, volatile, keep_last 10.
inline QoS SystemDefaultsQoS() { return QoS(QosProfile::system_default()); }
inline QoS ServicesQoS() { return QoS(QosProfile::services()); }
inline QoS ParametersQoS() { return QoS(QosProfile::parameters()); }
inline QoS ParameterEventsQoS() { return QoS(QosProfile::parameter_events()); }
/// /clock: best effort, keep_last 1 (rclcpp::ClockQoS).
inline QoS ClockQoS() { return QoS(1).best_effort(); }
/// /rosout: reliable, transient_local, keep_last 1000.
inline QoS RosoutQoS() { return QoS(1000).transient_local(); }

}  // namespace mantis
