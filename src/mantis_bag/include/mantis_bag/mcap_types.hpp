#pragma once
/// @file
/// Plain record types of the MCAP format (https://mcap.dev/spec) as the library exposes them.

#include <cstddef>
#include <cstdint>
#include <map>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace mantis_bag
{

/// Chunk compression. MCAP names: "" (none), "lz4" (LZ4 frame format), "zstd".
enum class Compression : std::uint8_t { kNone, kLz4, kZstd };

/// The MCAP name of a compression ("", "lz4", "zstd").
std::string_view compression_name(Compression compression);
/// Parses "", "none", "lz4" or "zstd"; throws std::invalid_argument naming the value otherwise.
Compression parse_compression(std::string_view name);

/// Record opcodes (MCAP specification, "Records").
namespace opcode
{
inline constexpr std::uint8_t kHeader = 0x01;
inline constexpr std::uint8_t kFooter = 0x02;
inline constexpr std::uint8_t kSchema = 0x03;
inline constexpr std::uint8_t kChannel = 0x04;
inline constexpr std::uint8_t kMessage = 0x05;
inline constexpr std::uint8_t kChunk = 0x06;
inline constexpr std::uint8_t kMessageIndex = 0x07;
inline constexpr std::uint8_t kChunkIndex = 0x08;
inline constexpr std::uint8_t kAttachment = 0x09;
inline constexpr std::uint8_t kAttachmentIndex = 0x0A;
inline constexpr std::uint8_t kStatistics = 0x0B;
inline constexpr std::uint8_t kMetadata = 0x0C;
inline constexpr std::uint8_t kMetadataIndex = 0x0D;
inline constexpr std::uint8_t kSummaryOffset = 0x0E;
inline constexpr std::uint8_t kDataEnd = 0x0F;
}  // namespace opcode

/// The 8-byte magic at both ends of an MCAP file.
inline constexpr std::byte kMcapMagic[8] = {
  std::byte{0x89}, std::byte{'M'}, std::byte{'C'}, std::byte{'A'},
  std::byte{'P'}, std::byte{'0'}, std::byte{'\r'}, std::byte{'\n'}};

struct Header
{
  std::string profile;
  std::string library;
};

struct Schema
{
  std::uint16_t id = 0;
  std::string name;       ///< e.g. "std_msgs/msg/String"
  std::string encoding;   ///< "ros2msg" in the ROS 2 profile
  std::string data;       ///< schema text
};

struct Channel
{
  std::uint16_t id = 0;
  std::uint16_t schema_id = 0;
  std::string topic;
  std::string message_encoding;  ///< "cdr" in the ROS 2 profile
  std::map<std::string, std::string> metadata;
};

struct Statistics
{
  std::uint64_t message_count = 0;
  std::uint16_t schema_count = 0;
  std::uint32_t channel_count = 0;
  std::uint32_t attachment_count = 0;
  std::uint32_t metadata_count = 0;
  std::uint32_t chunk_count = 0;
  std::uint64_t message_start_time = 0;
  std::uint64_t message_end_time = 0;
  std::map<std::uint16_t, std::uint64_t> channel_message_counts;
};

struct ChunkIndex
{
  std::uint64_t message_start_time = 0;
  std::uint64_t message_end_time = 0;
  std::uint64_t chunk_start_offset = 0;   ///< file offset of the Chunk record's opcode
  std::uint64_t chunk_length = 0;         ///< whole record, opcode and length included
  std::map<std::uint16_t, std::uint64_t> message_index_offsets;
  std::uint64_t message_index_length = 0;
  std::string compression;
  std::uint64_t compressed_size = 0;
  std::uint64_t uncompressed_size = 0;
};

struct MetadataIndex
{
  std::uint64_t offset = 0;
  std::uint64_t length = 0;
  std::string name;
};

/// One message as handed out by a reader. `data` and the pointers stay valid until the next call
/// on the cursor that produced it.
struct MessageView
{
  const Channel * channel = nullptr;
  const Schema * schema = nullptr;   ///< nullptr for schema id 0 (schemaless channel)
  std::uint32_t sequence = 0;
  std::uint64_t log_time = 0;        ///< receive time, ns since epoch
  std::uint64_t publish_time = 0;    ///< send time, ns since epoch
  std::span<const std::byte> data;
  std::size_t file_index = 0;        ///< which file of a split bag it came from
};

/// What is needed to copy a Chunk record verbatim (McapReader::read_chunk ->
/// McapWriter::write_chunk_record).
struct ChunkRecordInfo
{
  struct Message
  {
    std::uint16_t channel_id = 0;
    std::uint64_t log_time = 0;
    std::uint64_t offset = 0;   ///< of the Message record within the uncompressed records
  };
  std::uint64_t message_start_time = 0;
  std::uint64_t message_end_time = 0;
  std::string compression;
  std::uint64_t compressed_size = 0;
  std::uint64_t uncompressed_size = 0;
  std::vector<Message> messages;   ///< in record order
};

}  // namespace mantis_bag
