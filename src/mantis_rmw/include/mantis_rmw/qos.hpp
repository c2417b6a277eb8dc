// Quality-of-service profiles as the runtime sees them, independent of any DDS
// vendor, with the ROS 2 presets and the DDS "requested vs offered" (RxO)
// compatibility rules.
#pragma once

#include <cstdint>
#include <limits>
#include <string>

namespace mantis::rmw {

/// A duration in nanoseconds; kInfiniteDuration means "no limit" (DDS_INFINITY).
using DurationNs = std::int64_t;
inline constexpr DurationNs kInfiniteDuration = std::numeric_limits<std::int64_t>::max();

enum class Reliability : std::uint8_t { best_effort, reliable };
enum class Durability : std::uint8_t { volatile_, transient_local };
enum class History : std::uint8_t { keep_last, keep_all };
/// Ordered as in DDS: a stronger kind satisfies a weaker request. ROS 2 uses
/// automatic and manual_by_topic; manual_by_participant is only reported for
/// remote endpoints of other DDS applications.
enum class Liveliness : std::uint8_t { automatic, manual_by_participant, manual_by_topic };

/// QoS of one reader or writer. `avoid_ros_namespace_conventions` is a
/// naming concern and lives in the runtime, not here.
struct QosProfile {
  Reliability reliability = Reliability::reliable;
  Durability durability = Durability::volatile_;
  History history = History::keep_last;
  std::int32_t depth = 10;  ///< used with keep_last only; must be >= 1 then
  DurationNs deadline = kInfiniteDuration;
  DurationNs lifespan = kInfiniteDuration;
  Liveliness liveliness = Liveliness::automatic;
  DurationNs liveliness_lease_duration = kInfiniteDuration;

  /// Throws std::invalid_argument naming the field when depth (keep_last) is
  /// below 1 or a duration is not positive.
  void validate() const;

  bool operator==(const QosProfile&) const = default;

  /// ROS 2 presets (rmw_qos_profile_*).
  static QosProfile sensor_data();       ///< best effort, volatile, keep_last 5
  static QosProfile default_profile();   ///< reliable, volatile, keep_last 10
  static QosProfile services();          ///< reliable, volatile, keep_last 10
  static QosProfile parameters();        ///< reliable, volatile, keep_last 1000
  static QosProfile parameter_events();  ///< reliable, volatile, keep_last 1000
  /// What ROS calls "system default"; here the same as default_profile(),
  /// since the middleware's own defaults are not exposed.
  static QosProfile system_default();
};

/// Human-readable one-line form, e.g.
/// "reliable, transient_local, keep_last(1), deadline=inf, lifespan=inf, liveliness=automatic(inf)".
std::string to_string(const QosProfile& qos);
const char* to_string(Reliability v);
const char* to_string(Durability v);
const char* to_string(History v);
const char* to_string(Liveliness v);

/// Result of matching an offered (writer) profile against a requested (reader) one.
struct QosCompatibility {
  bool compatible = true;
  /// Empty when compatible; otherwise every failing policy, "; "-separated,
  /// e.g. "reliability: offered best_effort, requested reliable".
  std::string reason;
};

/// DDS RxO rules: reliability, durability, deadline (offered period <= requested),
/// liveliness kind (offered >= requested) and lease (offered <= requested).
/// History, depth and lifespan never make endpoints incompatible.
QosCompatibility check_qos_compatibility(const QosProfile& offered, const QosProfile& requested);

}  // namespace mantis::rmw
