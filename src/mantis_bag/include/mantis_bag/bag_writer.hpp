#pragma once
/// @file
/// rosbag2-layout bag directory writer: DIR/metadata.yaml plus DIR/<name>_<N>.mcap, split by size
/// or duration. A recorder feeds it serialised messages (bytes + topic + timestamps); topics are
/// declared first with type, schema text, QoS and type hash.
///
/// @code
///   mantis_bag::BagWriter bag;
///   bag.open({.uri = "run1", .compression = mantis_bag::Compression::kZstd});
///   auto chatter = bag.create_topic({.name = "/chatter", .type = "std_msgs/msg/String",
///                                    .schema_text = "string data"});
///   if (auto st = bag.write(chatter, cdr_bytes, recv_ns, send_ns); !st) { ... }
///   bag.close();   // writes the summary and metadata.yaml
/// @endcode

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "mantis_bag/mcap_types.hpp"
#include "mantis_bag/metadata.hpp"
#include "mantis_bag/qos_yaml.hpp"
#include "mantis_bag/status.hpp"

namespace mantis_bag
{

struct BagWriterOptions
{
  std::filesystem::path uri;              ///< bag directory, created; must not exist unless overwrite
  Compression compression = Compression::kNone;
  int compression_level = 0;              ///< 0: library default
  std::uint64_t chunk_size = 4u << 20;    ///< bytes of uncompressed records per chunk
  std::uint64_t max_bagfile_size = 0;     ///< bytes; 0 = no size split
  std::uint64_t max_bagfile_duration_ns = 0;  ///< 0 = no duration split
  bool overwrite = false;                 ///< remove an existing directory first
  std::string ros_distro = "jazzy";
  std::map<std::string, std::string> custom_data;

  /// Throws std::invalid_argument naming the bad field.
  void validate() const;
};

/// A topic to record.
struct TopicInfo
{
  std::string name;
  std::string type;                        ///< "pkg/msg/Type"
  std::string serialization_format = "cdr";
  std::vector<QosProfile> offered_qos_profiles;
  std::string type_description_hash;       ///< "RIHS01_..." or empty
  std::string schema_text;                 ///< ros2msg text (with dependencies appended)
  std::string schema_encoding = "ros2msg";
};

/// Handle returned by create_topic; cheap to pass on the hot path.
struct TopicHandle
{
  std::size_t index = SIZE_MAX;
};

class BagWriter
{
public:
  BagWriter();
  ~BagWriter();  ///< closes; errors are logged, call close() to see them
  BagWriter(const BagWriter &) = delete;
  BagWriter & operator=(const BagWriter &) = delete;

  /// Creates the directory and the first file. Throws std::invalid_argument / BagError.
  void open(const BagWriterOptions & options);

  /// Declares a topic (idempotent for an identical name+type). Throws std::invalid_argument on
  /// a name reused with a different type.
  TopicHandle create_topic(const TopicInfo & topic);

  /// Writes one serialised message; `receive_time_ns` becomes log_time, `send_time_ns`
  /// publish_time. Splits files before the message when a limit is reached.
  Status write(
    TopicHandle topic, std::span<const std::byte> data, std::uint64_t receive_time_ns,
    std::uint64_t send_time_ns);
  /// Same for a buffer the writer may keep a reference to: large payloads in uncompressed
  /// chunks are written from it without a copy (the recorder path for received messages).
  Status write(
    TopicHandle topic, std::shared_ptr<const std::vector<std::byte>> data,
    std::uint64_t receive_time_ns, std::uint64_t send_time_ns);
  /// Same for bytes inside any object `owner` keeps alive (e.g. a received serialised
  /// message): the writer holds `owner` instead of copying large payloads.
  Status write(
    TopicHandle topic, std::span<const std::byte> data, std::shared_ptr<const void> owner,
    std::uint64_t receive_time_ns, std::uint64_t send_time_ns);
  /// Same by topic name (one map lookup); kInvalidArgument for an undeclared topic.
  Status write(
    const std::string & topic_name, std::span<const std::byte> data,
    std::uint64_t receive_time_ns, std::uint64_t send_time_ns);

  /// Closes the current file and writes metadata.yaml. Safe to call twice.
  void close();

  /// Metadata as it stands (files closed so far plus the open one).
  BagMetadata metadata() const;
  const std::filesystem::path & directory() const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mantis_bag
