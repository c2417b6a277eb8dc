#pragma once
/// @file
/// Recording live topics into a bag (library `mantis_bag_ros`, which links the runtime; the core
/// `mantis_bag` library stays middleware-free). The Recorder subscribes with generic (byte)
/// subscriptions on a node that the caller spins, so messages are never decoded. It polls the
/// graph (default every 200 ms) and subscribes to matching topics as their publishers appear,
/// with a QoS that matches every publisher: reliable only when all publishers are reliable,
/// transient-local only when all offer it. Each message is written with its receive time as
/// log_time and the publisher's source time as publish_time.
///
/// @code
///   auto node = std::make_shared<mantis::Node>("recorder");
///   mantis_bag::Recorder rec(node, {.topics = {"/chatter"}, .writer = {.uri = "run1"}});
///   rec.start();
///   mantis::spin(node);   // until Ctrl-C
///   rec.stop();           // closes the bag: summary + metadata.yaml
/// @endcode

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "mantis_bag/bag_writer.hpp"
#include "mantis_bag/qos_yaml.hpp"
#include "mantis_runtime/node.hpp"
#include "mantis_runtime/qos.hpp"

namespace mantis_bag
{

struct RecorderOptions
{
  std::vector<std::string> topics;        ///< fully qualified names; used when !all and no regex
  bool all = false;                       ///< every topic of the graph
  std::string regex;                      ///< ECMAScript regex on the full topic name
  std::vector<std::string> exclude;       ///< topics never recorded (with all / regex)
  BagWriterOptions writer;
  std::chrono::milliseconds discovery_period{200};
  /// Write (and compress) on a dedicated writer thread: the subscription callbacks only queue the
  /// received message (no copy), so recording does not hold up the executor that runs them. The
  /// bag's records are the same, in the same order (one FIFO queue); message_counts() counts
  /// written messages, so it lags the callbacks by the queue.
  bool background_writer = false;
  /// Linux nice increment of the writer thread (0..19; background_writer only): the scheduler
  /// then gives the cores to the perception pipeline first and the writer catches up when they
  /// are idle.
  int writer_nice = 0;
  /// SCHED_IDLE for the writer thread (background_writer only): it runs only on otherwise idle
  /// cores. With a loaded machine the queue can then fill up to max_queued_bytes.
  bool writer_idle = false;
  /// Bytes of message payload the writer queue may hold; a callback that would exceed it waits
  /// until the writer has caught up (back-pressure, as without background_writer).
  std::size_t max_queued_bytes = std::size_t{256} << 20;
  /// One line per event (topic subscribed, skipped); empty: spdlog info.
  std::function<void(const std::string &)> progress;

  /// Throws std::invalid_argument naming the bad field.
  void validate() const;
};

/// rmw QoS <-> bag metadata QoS (durations in ns; infinite maps to rosbag2's infinite).
QosProfile to_bag_qos(const mantis::QosProfile & qos);
mantis::QosProfile from_bag_qos(const QosProfile & qos);

/// The QoS a recorder uses for a topic offered with `offered` (one per publisher): reliable
/// when every publisher is reliable, transient_local when every publisher offers it (depth =
/// the largest publisher depth then), keep_last `depth` otherwise. Empty `offered`: reliable,
/// volatile.
mantis::QoS recording_qos(const std::vector<mantis::QosProfile> & offered, std::size_t depth = 100);

/// "zstd" / "lz4" / "" or "none"; throws std::invalid_argument naming `what`.
Compression parse_compression(const std::string & name, const std::string & what);
/// rosbag2_YYYY_MM_DD-HH_MM_SS (UTC).
std::string default_bag_name();

class Recorder
{
public:
  /// Validates options; nothing is opened until start().
  Recorder(std::shared_ptr<mantis::Node> node, RecorderOptions options);
  ~Recorder();  ///< stop()
  Recorder(const Recorder &) = delete;
  Recorder & operator=(const Recorder &) = delete;

  /// Opens the bag, subscribes to what the graph offers now and starts the discovery timer.
  void start();
  /// Drops subscriptions and closes the bag (summary + metadata.yaml). Idempotent.
  void stop();
  /// One graph poll (the timer calls it); returns the topics subscribed by this call.
  std::vector<std::string> poll_graph();

  bool recording() const;
  std::map<std::string, std::uint64_t> message_counts() const;
  std::vector<std::string> subscribed_topics() const;
  std::uint64_t write_errors() const;
  const std::filesystem::path & directory() const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mantis_bag
