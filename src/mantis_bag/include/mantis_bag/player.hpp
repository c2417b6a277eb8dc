#pragma once
/// @file
/// Playing a bag back onto live topics (library `mantis_bag_ros`). Messages are published as
/// stored (CDR bytes, never decoded) with their original timing: each message goes out when the
/// steady clock has advanced (log_time - first log_time) / rate since playback started. Each
/// topic's publisher uses the recorded offered QoS (reliable / transient-local only when every
/// recorded publisher offered it), unless overridden. With clock_hz, /clock
/// (rosgraph_msgs/Clock) carries the bag time for nodes with use_sim_time.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "mantis_bag/qos_yaml.hpp"
#include "mantis_runtime/node.hpp"
#include "mantis_runtime/qos.hpp"

namespace mantis_bag
{

struct PlayerOptions
{
  std::filesystem::path uri;                      ///< bag directory or .mcap file
  double rate = 1.0;                              ///< > 0
  bool loop = false;
  std::uint64_t start_offset_ns = 0;              ///< skip this much of the bag's start
  std::vector<std::string> topics;                ///< empty: all
  std::map<std::string, std::string> remaps;      ///< recorded name -> published name
  std::optional<double> clock_hz;                 ///< publish /clock at this rate
  std::map<std::string, QosProfile> qos_overrides;  ///< by recorded topic name
  /// Before the first message, wait until every publisher has this many subscriptions
  /// (or wait_timeout passes).
  std::size_t wait_for_subscribers = 0;
  std::chrono::milliseconds wait_timeout{5000};
  /// One line per event (publishers created, loop, done); empty: spdlog info.
  std::function<void(const std::string &)> progress;

  /// Throws std::invalid_argument naming the bad field.
  void validate() const;
};

/// Parses a rosbag2-style QoS override file: a map topic -> profile fields (history, depth,
/// reliability, durability, deadline, lifespan, liveliness, liveliness_lease_duration). Throws
/// std::invalid_argument naming the file, topic and field.
std::map<std::string, QosProfile> load_qos_overrides(const std::filesystem::path & file);

/// The QoS the player offers for a topic recorded with `offered`.
mantis::QoS playback_qos(const std::vector<QosProfile> & offered);

struct PlaybackStats
{
  std::uint64_t messages_published = 0;
  std::uint64_t loops = 0;
  std::map<std::string, std::uint64_t> per_topic;
  /// |actual - scheduled| send time of every message, ns (for jitter statistics).
  std::vector<std::int64_t> lateness_ns;
};

class Player
{
public:
  /// Opens the bag (throws BagError / std::invalid_argument naming the file or option).
  Player(std::shared_ptr<mantis::Node> node, PlayerOptions options);
  ~Player();
  Player(const Player &) = delete;
  Player & operator=(const Player &) = delete;

  /// Publishes the bag (again and again with loop) until done, stop() or context shutdown.
  PlaybackStats play();
  /// Makes play() return soon; thread-safe.
  void stop();

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mantis_bag
