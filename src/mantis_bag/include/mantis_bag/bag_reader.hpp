#pragma once
/// @file
/// Reading a bag directory (or a single .mcap file): metadata, merged log-time iteration across
/// split files, an info report, and reindex for bags whose writer was killed.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "mantis_bag/mcap_reader.hpp"
#include "mantis_bag/metadata.hpp"

namespace mantis_bag
{

struct BagReadOptions
{
  std::vector<std::string> topics;        ///< empty: all topics
  /// Start this many ns after the bag's starting time.
  std::uint64_t start_offset_ns = 0;
  McapReaderOptions reader;
};

class BagReader
{
public:
  BagReader();
  ~BagReader();
  BagReader(BagReader &&) noexcept;
  BagReader & operator=(BagReader &&) noexcept;

  /// Opens DIR (metadata.yaml + files it lists) or a single .mcap file (metadata from its
  /// `rosbag2` record when present, else derived from the file). Throws BagError /
  /// std::invalid_argument naming the file.
  void open(const std::filesystem::path & uri, const McapReaderOptions & options = {});

  const BagMetadata & metadata() const;
  const std::vector<std::filesystem::path> & files() const;
  const std::vector<McapReader> & readers() const;
  /// Problems that did not stop opening (missing metadata.yaml, unreadable QoS, ...).
  const std::vector<std::string> & warnings() const;

  /// Messages of all files in log-time order, filtered.
  MessageCursor messages(const BagReadOptions & options = {}) const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Per-file part of an info report.
struct FileReport
{
  std::filesystem::path path;
  std::uint64_t size_bytes = 0;
  std::uint64_t message_count = 0;
  std::uint64_t start_time = 0;
  std::uint64_t end_time = 0;
  std::uint64_t chunk_count = 0;
  std::map<std::string, std::uint64_t> chunks_by_compression;  ///< "none", "lz4", "zstd"
  std::uint64_t compressed_bytes = 0;     ///< sum of chunk payloads as stored
  std::uint64_t uncompressed_bytes = 0;   ///< sum of chunk payloads uncompressed
  bool from_summary = false;
  std::vector<std::string> warnings;
};

struct TopicReport
{
  std::string name;
  std::string type;
  std::string serialization_format;
  std::uint64_t message_count = 0;
};

struct BagReport
{
  std::filesystem::path uri;
  std::string storage_identifier = "mcap";
  std::uint64_t start_time = 0;            ///< ns since epoch
  std::uint64_t end_time = 0;
  std::uint64_t message_count = 0;
  std::uint64_t size_bytes = 0;
  std::vector<TopicReport> topics;
  std::vector<FileReport> files;
  bool metadata_consistent = true;         ///< metadata.yaml agrees with the files
  std::vector<std::string> warnings;
};

/// The per-file part of the report from an open reader's summary (no I/O beyond the summary).
FileReport describe_file(const McapReader & reader, const std::filesystem::path & path);

/// Builds the info report from the files' summaries (scanning a file that has none). With
/// `verify`, every file is also read fully (McapReader::verify). Throws BagError.
BagReport describe_bag(const std::filesystem::path & uri, bool verify = false);
/// Human-readable rendering of a report (what `mantis-bag info` prints).
std::string format_report(const BagReport & report);

struct ReindexResult
{
  struct File
  {
    std::filesystem::path path;
    std::uint64_t messages_kept = 0;
    std::uint64_t chunks_kept = 0;
    std::uint64_t bytes_dropped = 0;   ///< damaged tail that was cut
    std::string stop_reason;           ///< empty when the file was intact
  };
  std::vector<File> files;
  BagMetadata metadata;
};

/// Rebuilds every .mcap file of DIR from its complete chunks and complete unchunked messages
/// (new summary and footer, same compression), then writes a fresh metadata.yaml. QoS and type
/// hashes come from the channel metadata. Files are rewritten through a temporary and renamed.
/// Throws BagError when a file has no valid start.
/// `progress`, when set, receives one line per step (file scanned, file rewritten).
ReindexResult reindex_bag(
  const std::filesystem::path & bag_dir,
  const std::function<void(const std::string &)> & progress = {});

}  // namespace mantis_bag
