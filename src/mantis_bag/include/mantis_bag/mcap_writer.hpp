#pragma once
/// @file
/// Chunked MCAP writer for the ROS 2 profile.
///
/// Layout written: magic, Header, Schema/Channel records (data section, outside chunks, written
/// when added so that a killed writer leaves them ahead of the chunks that use them), Chunks each
/// followed by its Message Index records, Metadata records, Data End (with data-section CRC), a
/// summary (Schemas, Channels, Statistics, Chunk Indexes, Metadata Indexes, Summary Offsets),
/// Footer (with summary CRC) and magic.
///
/// Throughput: messages are copied once into a reusable chunk buffer (no per-message
/// allocation once buffers have grown); uncompressed chunks are written straight from that buffer
/// and the data-section CRC is derived from the chunk CRC with crc32_combine, so every byte is
/// checksummed once.
///
/// @code
///   mantis_bag::McapWriter writer;
///   writer.open("out.mcap", {});
///   auto s = writer.add_schema("std_msgs/msg/String", "ros2msg", "string data");
///   auto c = writer.add_channel(s, "/chatter", "cdr", {{"offered_qos_profiles", yaml}});
///   if (auto st = writer.write({c, 0, recv_ns, send_ns, bytes}); !st) { ... }
///   writer.close();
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
#include "mantis_bag/status.hpp"

namespace mantis_bag
{

struct McapWriterOptions
{
  std::string profile = "ros2";
  std::string library = "mantis_bag 0.1.0";
  Compression compression = Compression::kNone;
  /// 0 picks the library default (lz4: fast default, zstd: level 1).
  int compression_level = 0;
  /// A chunk is closed once its uncompressed records reach this size (bytes, > 0).
  std::uint64_t chunk_size = 4u << 20;
  /// Compute chunk, data-section and summary CRCs (0 is written when off, meaning "absent").
  bool enable_crcs = true;
  /// Size of the file write buffer for small records (bytes, >= 4096).
  std::size_t write_buffer_size = 1u << 20;

  /// Throws std::invalid_argument naming the bad field.
  void validate() const;
};

/// One message to write. `data` is the serialised payload (CDR with its 4-byte header).
struct MessageRecord
{
  std::uint16_t channel_id = 0;
  std::uint32_t sequence = 0;
  std::uint64_t log_time = 0;
  std::uint64_t publish_time = 0;
  std::span<const std::byte> data;
};

/// Not thread-safe: one thread calls write(); the writer runs its own background thread for
/// the write() system calls.
class McapWriter
{
public:
  McapWriter();
  ~McapWriter();  ///< closes an open file; errors are logged, call close() to see them
  McapWriter(const McapWriter &) = delete;
  McapWriter & operator=(const McapWriter &) = delete;

  /// Creates (truncates) `path` and writes magic and Header. Throws BagError / invalid_argument.
  void open(const std::filesystem::path & path, const McapWriterOptions & options);

  /// Adds a schema and returns its id (>= 1). Throws BagError if not open.
  std::uint16_t add_schema(
    const std::string & name, const std::string & encoding, const std::string & data);

  /// Adds a channel and returns its id. `schema_id` 0 means schemaless. Throws if the schema id
  /// is unknown or the writer is not open.
  std::uint16_t add_channel(
    std::uint16_t schema_id, const std::string & topic, const std::string & message_encoding,
    const std::map<std::string, std::string> & metadata);

  /// Same with an explicit id (keeps the ids of a file being rewritten). Throws
  /// std::invalid_argument when the id is 0 or already used.
  std::uint16_t add_schema(
    std::uint16_t id, const std::string & name, const std::string & encoding,
    const std::string & data);
  /// Same with an explicit channel id; throws std::invalid_argument when the id is used.
  std::uint16_t add_channel(
    std::uint16_t id, std::uint16_t schema_id, const std::string & topic,
    const std::string & message_encoding, const std::map<std::string, std::string> & metadata);

  /// Copies a complete Chunk record (opcode to end, as read from another file) verbatim,
  /// after closing the open chunk; writes its Message Index records and indexes it. The
  /// channels its messages use must be registered with the same ids.
  Status write_chunk_record(std::span<const std::byte> record, const ChunkRecordInfo & info);

  /// Appends a message to the current chunk (closing and writing the chunk when it is full).
  Status write(const MessageRecord & message);
  /// Same, for a payload kept alive by `owner` (e.g. a received serialised message). For
  /// uncompressed chunks, payloads of 64 KiB and more are not copied: the writer holds `owner`
  /// until the bytes are written. `message.data` must point into memory `owner` keeps alive and
  /// must not change afterwards.
  Status write(const MessageRecord & message, std::shared_ptr<const void> owner);

  /// Writes a Metadata record (outside chunks) and indexes it in the summary.
  void add_metadata(const std::string & name, const std::map<std::string, std::string> & values);

  /// Flushes the open chunk, writes Data End, summary, Footer and magic, and closes the file.
  /// Throws BagError on I/O failure. Safe to call twice.
  void close();

  bool is_open() const;
  /// Bytes in the file so far plus the bytes pending in the open chunk (uncompressed).
  std::uint64_t bytes_written() const;
  /// Statistics of what was written so far.
  const Statistics & statistics() const;
  const std::filesystem::path & path() const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mantis_bag
