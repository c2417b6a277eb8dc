#pragma once
/// @file
/// QoS profile of a recorded topic and its YAML form as rosbag2 writes it (metadata version 9):
/// a list of maps with history, depth, reliability, durability, deadline {sec, nsec}, lifespan,
/// liveliness, liveliness_lease_duration and avoid_ros_namespace_conventions; policies as their
/// rmw names ("keep_last", "reliable", "transient_local", ...). Numeric policy values (older
/// rosbag2 versions) are accepted when parsing.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace mantis_bag
{

enum class HistoryPolicy : std::uint8_t { kSystemDefault, kKeepLast, kKeepAll, kUnknown };
enum class ReliabilityPolicy : std::uint8_t
{ kSystemDefault, kReliable, kBestEffort, kUnknown, kBestAvailable };
enum class DurabilityPolicy : std::uint8_t
{ kSystemDefault, kTransientLocal, kVolatile, kUnknown, kBestAvailable };
enum class LivelinessPolicy : std::uint8_t
{ kSystemDefault, kAutomatic, kManualByNode, kManualByTopic, kUnknown, kBestAvailable };

/// A duration as rmw writes it. {0, 0} is "default"; kInfinite is RMW_DURATION_INFINITE.
struct QosDuration
{
  std::int64_t sec = 0;
  std::uint64_t nsec = 0;

  static QosDuration infinite() {return {9223372036, 854775807};}
  bool operator==(const QosDuration &) const = default;
};

struct QosProfile
{
  HistoryPolicy history = HistoryPolicy::kKeepLast;
  std::uint64_t depth = 10;
  ReliabilityPolicy reliability = ReliabilityPolicy::kReliable;
  DurabilityPolicy durability = DurabilityPolicy::kVolatile;
  QosDuration deadline;
  QosDuration lifespan;
  LivelinessPolicy liveliness = LivelinessPolicy::kSystemDefault;
  QosDuration liveliness_lease_duration;
  bool avoid_ros_namespace_conventions = false;

  bool operator==(const QosProfile &) const = default;
};

std::string_view to_string(HistoryPolicy policy);
std::string_view to_string(ReliabilityPolicy policy);
std::string_view to_string(DurabilityPolicy policy);
std::string_view to_string(LivelinessPolicy policy);

/// The YAML list as it goes into MCAP channel metadata `offered_qos_profiles`.
std::string qos_profiles_to_yaml(const std::vector<QosProfile> & profiles);

/// Parses a YAML list of profiles (the string form). An empty string gives an empty list.
/// Throws std::invalid_argument naming `source`, the entry index and the bad field.
std::vector<QosProfile> qos_profiles_from_yaml(
  const std::string & yaml_text, const std::string & source = "offered_qos_profiles");

}  // namespace mantis_bag
