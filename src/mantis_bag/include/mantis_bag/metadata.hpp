#pragma once
/// @file
/// rosbag2 `metadata.yaml` (rosbag2_bagfile_information, version 9) as a plain struct, with
/// emit and parse. The same text goes into each MCAP file as Metadata record `rosbag2`, key
/// `serialized_metadata`.

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "mantis_bag/qos_yaml.hpp"

namespace mantis_bag
{

struct TopicMetadata
{
  std::string name;                      ///< "/chatter"
  std::string type;                      ///< "std_msgs/msg/String"
  std::string serialization_format = "cdr";
  std::vector<QosProfile> offered_qos_profiles;
  std::string type_description_hash;     ///< "RIHS01_<64 hex>" or empty

  bool operator==(const TopicMetadata &) const = default;
};

struct TopicWithMessageCount
{
  TopicMetadata topic_metadata;
  std::uint64_t message_count = 0;

  bool operator==(const TopicWithMessageCount &) const = default;
};

struct FileInformation
{
  std::string path;                      ///< relative to the bag directory
  std::uint64_t starting_time_ns = 0;    ///< ns since epoch
  std::uint64_t duration_ns = 0;
  std::uint64_t message_count = 0;

  bool operator==(const FileInformation &) const = default;
};

struct BagMetadata
{
  int version = 9;
  std::string storage_identifier = "mcap";
  std::uint64_t duration_ns = 0;
  std::uint64_t starting_time_ns = 0;
  std::uint64_t message_count = 0;
  std::vector<TopicWithMessageCount> topics_with_message_count;
  std::string compression_format;        ///< rosbag2 file/message compression; "" for MCAP chunks
  std::string compression_mode;
  std::vector<std::string> relative_file_paths;
  std::vector<FileInformation> files;
  std::map<std::string, std::string> custom_data;
  std::string ros_distro = "jazzy";

  bool operator==(const BagMetadata &) const = default;
};

/// The YAML text of metadata.yaml (top-level key rosbag2_bagfile_information).
std::string metadata_to_yaml(const BagMetadata & metadata);
/// Parses metadata.yaml text; throws std::invalid_argument naming `source` and the bad field.
BagMetadata metadata_from_yaml(const std::string & yaml_text, const std::string & source);

/// Reads DIR/metadata.yaml (throws std::invalid_argument / BagError naming the file).
BagMetadata read_metadata_file(const std::filesystem::path & bag_dir);
/// Writes DIR/metadata.yaml atomically (temp file + rename). Throws BagError.
void write_metadata_file(const std::filesystem::path & bag_dir, const BagMetadata & metadata);

inline constexpr const char * kMetadataFileName = "metadata.yaml";
inline constexpr const char * kRosbag2MetadataName = "rosbag2";
inline constexpr const char * kRosbag2MetadataKey = "serialized_metadata";

}  // namespace mantis_bag
