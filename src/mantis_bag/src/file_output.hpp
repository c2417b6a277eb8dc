#pragma once
// Sequential file output with a running CRC and a background write thread (internal).
//
// The caller's thread copies and checksums; a second thread issues the write() calls, so
// checksumming the next chunk overlaps with the kernel copying the previous one. Large
// buffers (chunk bodies) are handed over by ownership instead of being copied.

#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace mantis_bag::detail
{

/// A heap byte buffer without zero-fill, growable at the tail.
class Block
{
public:
  std::byte * reserve_tail(std::size_t n);
  void clear() {size_ = 0;}
  std::size_t size() const {return size_;}
  std::size_t capacity() const {return cap_;}
  const std::byte * data() const {return data_.get();}
  std::byte * data() {return data_.get();}

private:
  std::unique_ptr<std::byte[]> data_;
  std::size_t size_ = 0;
  std::size_t cap_ = 0;
};

/// Bytes borrowed from a caller-owned buffer, spliced into a Block at `splice_at`.
struct Borrowed
{
  std::size_t splice_at = 0;
  std::shared_ptr<const void> owner;
  const std::byte * data = nullptr;
  std::size_t size = 0;
};

class FileOutput
{
public:
  FileOutput() = default;
  ~FileOutput();
  FileOutput(const FileOutput &) = delete;
  FileOutput & operator=(const FileOutput &) = delete;

  /// Creates/truncates the file and starts the write thread. Throws BagError.
  void open(const std::filesystem::path & path, std::size_t buffer_size);
  /// Appends a copy of the bytes, updating the running CRC when enabled.
  void write(const void * data, std::size_t size);
  /// Appends a block by ownership; its CRC is known to the caller (crc32_combine is used).
  /// Returns an empty recycled block for the caller to fill next.
  Block write_owned(Block block, std::uint32_t known_crc, bool crc_known);
  /// Same, with borrowed buffers spliced into the block (written with writev, not copied).
  /// `known_crc` covers the logical bytes (block pieces and borrowed buffers in order).
  Block write_owned(
    Block block, std::vector<Borrowed> borrowed, std::uint32_t known_crc, bool crc_known);
  /// Waits until everything queued is written. Throws BagError on a write failure.
  void flush();
  /// Flushes and closes; throws BagError on failure.
  void close();
  bool is_open() const {return fd_ >= 0;}

  std::uint64_t offset() const {return offset_;}
  std::uint32_t crc() const {return crc_;}
  void set_crc_enabled(bool enabled) {crc_enabled_ = enabled;}
  const std::string & name() const {return name_;}

private:
  struct Job
  {
    Block block;
    bool large = false;
    std::vector<Borrowed> borrowed;
  };
  void enqueue(Job job);
  void write_job(const Job & job, std::string * err);
  void run();
  void throw_if_failed();
  Block take_free(bool large);

  int fd_ = -1;
  std::string name_;
  std::size_t cap_ = 0;
  Block cur_;
  std::uint64_t offset_ = 0;
  std::uint32_t crc_ = 0;
  bool crc_enabled_ = true;

  std::mutex mu_;
  std::condition_variable cv_;
  // Queued blocks with their kind: large (chunk bodies, owned) or small (the copy buffer).
  std::deque<Job> queue_;
  std::vector<Block> free_large_;
  std::vector<Block> free_small_;
  bool busy_ = false;
  bool stop_ = false;
  std::string error_;
  std::thread thread_;
};

}  // namespace mantis_bag::detail
