#include "file_output.hpp"

#include <fcntl.h>
#include <sys/uio.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cstring>

#include "codec.hpp"
#include "mantis_bag/status.hpp"

namespace mantis_bag::detail
{

namespace
{
// Blocks that may wait for the write thread; bounds memory to a few chunks.
constexpr std::size_t kMaxQueued = 3;
}  // namespace

std::byte * Block::reserve_tail(std::size_t n)
{
  if (size_ + n > cap_) {
    std::size_t cap = std::max(cap_ * 2, size_ + n);
    // Default-initialised on purpose: no zero-fill of buffers that are about to be written.
    std::unique_ptr<std::byte[]> next(new std::byte[cap]);
    if (size_ > 0) {std::memcpy(next.get(), data_.get(), size_);}
    data_ = std::move(next);
    cap_ = cap;
  }
  std::byte * p = data_.get() + size_;
  size_ += n;
  return p;
}

FileOutput::~FileOutput()
{
  if (thread_.joinable()) {
    {
      std::lock_guard<std::mutex> lock(mu_);
      stop_ = true;
    }
    cv_.notify_all();
    thread_.join();
  }
  if (fd_ >= 0) {::close(fd_);}
}

void FileOutput::open(const std::filesystem::path & path, std::size_t buffer_size)
{
  name_ = path.string();
  fd_ = ::open(name_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) {
    throw BagError(name_ + ": cannot create file: " + std::strerror(errno));
  }
  cap_ = buffer_size;
  cur_ = Block{};
  offset_ = 0;
  crc_ = 0;
  stop_ = false;
  error_.clear();
  thread_ = std::thread([this] {run();});
}

void FileOutput::run()
{
  std::unique_lock<std::mutex> lock(mu_);
  while (true) {
    cv_.wait(lock, [this] {return stop_ || !queue_.empty();});
    if (queue_.empty()) {return;}
    Job job = std::move(queue_.front());
    queue_.pop_front();
    busy_ = true;
    const bool failed = !error_.empty();
    lock.unlock();
    std::string err;
    if (!failed) {write_job(job, &err);}
    job.borrowed.clear();   // releases the callers' buffers
    Block b = std::move(job.block);
    const bool large = job.large;
    b.clear();
    lock.lock();
    if (!err.empty() && error_.empty()) {error_ = err;}
    auto & pool = large ? free_large_ : free_small_;
    if (pool.size() < kMaxQueued + 1) {pool.push_back(std::move(b));}
    busy_ = false;
    cv_.notify_all();
  }
}

void FileOutput::write_job(const Job & job, std::string * err)
{
  // Pieces in file order: block[0, s0), borrowed0, block[s0, s1), borrowed1, ..., block[sk, end).
  std::vector<iovec> iov;
  iov.reserve(2 * job.borrowed.size() + 1);
  std::size_t at = 0;
  auto piece = [&](const std::byte * p, std::size_t n) {
      if (n > 0) {iov.push_back({const_cast<std::byte *>(p), n});}
    };
  for (const auto & b : job.borrowed) {
    piece(job.block.data() + at, b.splice_at - at);
    piece(b.data, b.size);
    at = b.splice_at;
  }
  piece(job.block.data() + at, job.block.size() - at);
  std::size_t i = 0;
  while (i < iov.size()) {
    const int count = static_cast<int>(std::min<std::size_t>(iov.size() - i, IOV_MAX));
    ssize_t n = ::writev(fd_, iov.data() + i, count);
    if (n < 0) {
      if (errno == EINTR) {continue;}
      *err = name_ + ": write failed: " + std::strerror(errno);
      return;
    }
    auto left = static_cast<std::size_t>(n);
    while (i < iov.size() && left >= iov[i].iov_len) {
      left -= iov[i].iov_len;
      ++i;
    }
    if (left > 0) {
      iov[i].iov_base = static_cast<std::byte *>(iov[i].iov_base) + left;
      iov[i].iov_len -= left;
    }
  }
}

void FileOutput::throw_if_failed()
{
  std::lock_guard<std::mutex> lock(mu_);
  if (!error_.empty()) {throw BagError(error_);}
}

void FileOutput::enqueue(Job job)
{
  std::unique_lock<std::mutex> lock(mu_);
  cv_.wait(lock, [this] {return queue_.size() < kMaxQueued || !error_.empty();});
  if (!error_.empty()) {throw BagError(error_);}
  queue_.push_back(std::move(job));
  cv_.notify_all();
}

Block FileOutput::take_free(bool large)
{
  std::lock_guard<std::mutex> lock(mu_);
  auto & pool = large ? free_large_ : free_small_;
  if (pool.empty()) {return Block{};}
  // The largest buffer, so that a chunk body rarely has to grow.
  auto it = std::max_element(pool.begin(), pool.end(), [](const Block & a, const Block & b) {
      return a.capacity() < b.capacity();
    });
  Block b = std::move(*it);
  pool.erase(it);
  return b;
}

void FileOutput::write(const void * data, std::size_t size)
{
  if (crc_enabled_) {crc_ = crc32_update(crc_, data, size);}
  if (cur_.size() > 0 && cur_.size() + size > cap_) {
    enqueue({std::move(cur_), false, {}});
    cur_ = take_free(false);
  }
  if (size > 0) {std::memcpy(cur_.reserve_tail(size), data, size);}
  offset_ += size;
}

Block FileOutput::write_owned(Block block, std::uint32_t known_crc, bool crc_known)
{
  return write_owned(std::move(block), {}, known_crc, crc_known);
}

Block FileOutput::write_owned(
  Block block, std::vector<Borrowed> borrowed, std::uint32_t known_crc, bool crc_known)
{
  std::size_t logical = block.size();
  for (const auto & b : borrowed) {logical += b.size;}
  if (crc_enabled_) {
    if (crc_known) {
      crc_ = crc32_combine(crc_, known_crc, logical);
    } else {
      std::size_t at = 0;
      for (const auto & b : borrowed) {
        crc_ = crc32_update(crc_, block.data() + at, b.splice_at - at);
        crc_ = crc32_update(crc_, b.data, b.size);
        at = b.splice_at;
      }
      crc_ = crc32_update(crc_, block.data() + at, block.size() - at);
    }
  }
  offset_ += logical;
  if (cur_.size() > 0) {
    enqueue({std::move(cur_), false, {}});
    cur_ = take_free(false);
  }
  enqueue({std::move(block), true, std::move(borrowed)});
  return take_free(true);
}

void FileOutput::flush()
{
  if (cur_.size() > 0) {
    enqueue({std::move(cur_), false, {}});
    cur_ = take_free(false);
  }
  std::unique_lock<std::mutex> lock(mu_);
  cv_.wait(lock, [this] {return (queue_.empty() && !busy_) || !error_.empty();});
  if (!error_.empty()) {throw BagError(error_);}
}

void FileOutput::close()
{
  if (fd_ < 0) {return;}
  std::string err;
  try {
    flush();
  } catch (const BagError & e) {
    err = e.what();
  }
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
  }
  cv_.notify_all();
  if (thread_.joinable()) {thread_.join();}
  int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0 && err.empty()) {
    err = name_ + ": close failed: " + std::strerror(errno);
  }
  if (!err.empty()) {throw BagError(err);}
}

}  // namespace mantis_bag::detail
