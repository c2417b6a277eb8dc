#pragma once
/// @file
/// MCAP reader: summary fast path, linear-scan fallback, log-time ordered message iteration,
/// CRC verification and a tolerant recovery scan used by reindex.
///
/// Safety: every length field is checked against the bytes that actually exist before anything
/// is read or allocated; decompression output grows with the data actually produced, bounded by
/// the declared size. Malformed input raises BagError("<file>: <what> at offset <n>"), never a
/// crash or an out-of-bounds read.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "mantis_bag/mcap_types.hpp"
#include "mantis_bag/status.hpp"

namespace mantis_bag
{

struct McapReaderOptions
{
  /// Check chunk CRCs when chunks are decompressed, and the summary CRC on open.
  bool verify_crcs = true;
  /// Upper bound for one chunk's uncompressed size (bytes); larger declared sizes are rejected.
  std::uint64_t max_chunk_size = std::uint64_t{4} << 30;
  /// Recovery mode (reindex): ignore the summary, scan from the start and keep every complete,
  /// CRC-valid record up to the first truncated or corrupt one instead of throwing. Only a file
  /// without a valid start (magic + Header) still throws.
  bool recover = false;
};

/// Where a group of messages lives: a Chunk record, or one message record outside chunks.
struct ChunkRef
{
  enum class Kind : std::uint8_t { kChunk, kLooseMessage };
  Kind kind = Kind::kChunk;
  std::uint64_t offset = 0;       ///< record start (opcode) in the file
  std::uint64_t length = 0;       ///< record length including opcode and length field
  std::uint64_t start_time = 0;
  std::uint64_t end_time = 0;
  std::string compression;        ///< chunks only
  std::uint64_t compressed_size = 0;
  std::uint64_t uncompressed_size = 0;
  std::vector<std::uint16_t> channels;  ///< channels present, when known (empty = unknown)
};

/// What a reader knows about a file after open().
struct McapSummary
{
  Header header;
  std::vector<Schema> schemas;
  std::vector<Channel> channels;
  Statistics statistics;
  bool has_statistics = false;
  std::vector<ChunkRef> chunks;              ///< chunks and loose messages, in file order
  std::vector<MetadataIndex> metadata_indexes;
  /// True when the Footer/summary was used; false when a linear scan built this summary.
  bool from_summary = false;
  std::uint32_t data_section_crc = 0;        ///< 0 when unknown
  std::uint64_t file_size = 0;
  /// Problems that did not stop reading (e.g. summary CRC mismatch, scan fallback).
  std::vector<std::string> warnings;
  /// Offset just past the last record the scan accepted (recovery mode), else the file size.
  std::uint64_t valid_end = 0;
  /// Recovery mode: why the scan stopped early (empty when it reached a clean end).
  std::string stop_reason;
};

class McapReader;

/// Filters for message iteration.
struct ReadOptions
{
  /// Topics to read; empty reads all.
  std::vector<std::string> topics;
  /// Inclusive log-time window, ns since epoch.
  std::uint64_t start_time = 0;
  std::uint64_t end_time = UINT64_MAX;
};

/// Iterates the messages of one or more files in log-time order (ties: file order, then file
/// position). Chunks are loaded lazily and merged, so memory holds only the chunks that overlap
/// in time.
class MessageCursor
{
public:
  /// The readers must outlive the cursor.
  MessageCursor(std::vector<const McapReader *> readers, const ReadOptions & options);
  ~MessageCursor();
  MessageCursor(MessageCursor &&) noexcept;
  MessageCursor & operator=(MessageCursor &&) noexcept;

  /// Sets `*out` to the next message. Returns kEndOfData at the end, kCorrupt/kIoError on a bad
  /// file (the message names the file and offset).
  Status next(MessageView * out);

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

class McapReader
{
public:
  McapReader();
  ~McapReader();
  McapReader(McapReader &&) noexcept;
  McapReader & operator=(McapReader &&) noexcept;

  /// Opens a file: uses the summary when it is present and valid, else scans the file.
  /// Throws BagError naming the file and offset when the file is unreadable or malformed.
  void open(const std::filesystem::path & path, const McapReaderOptions & options = {});
  /// Same over bytes in memory (the bytes are copied); `name` is used in error messages.
  void open_memory(
    std::span<const std::byte> bytes, const std::string & name,
    const McapReaderOptions & options = {});

  const McapSummary & summary() const;
  const std::string & name() const;
  const Channel * channel(std::uint16_t id) const;
  const Schema * schema(std::uint16_t id) const;

  /// Reads all Metadata records with this name (through the metadata index, or a scan).
  std::vector<std::map<std::string, std::string>> read_metadata(const std::string & name) const;

  /// Reads the whole file strictly: every record parses, chunk and data-section CRCs match,
  /// message counts agree with the summary. Throws BagError on the first problem.
  void verify() const;

  MessageCursor messages(const ReadOptions & options = {}) const;

  /// Reads one chunk of summary().chunks: the whole record as stored, plus its messages'
  /// channel, log time and offset, after checking decompression and CRC. Throws BagError.
  void read_chunk(
    const ChunkRef & chunk, std::vector<std::byte> * record, ChunkRecordInfo * info) const;

  // Used by MessageCursor and reindex.
  /// Reads `length` bytes at `offset` into `out` (resized). Throws BagError past end of file.
  void read_bytes(std::uint64_t offset, std::uint64_t length, std::vector<std::byte> * out) const;
  const McapReaderOptions & options() const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mantis_bag
