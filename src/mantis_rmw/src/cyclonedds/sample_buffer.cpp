#include "sample_buffer.hpp"

#include <sys/mman.h>

#include <mutex>
#include <new>
#include <utility>
#include <vector>

namespace mantis::rmw::cyclone {

namespace {

std::size_t round_up(std::size_t n, std::size_t granule) { return (n + granule - 1) / granule * granule; }

// A mapping of exactly `len` bytes (a multiple of the granule) starting on a
// granule boundary, advised for huge pages; nullptr when mmap fails.
std::uint8_t* map_aligned(std::size_t len) noexcept {
  const std::size_t over = len + kLargeSampleGranule;
  void* raw = ::mmap(nullptr, over, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (raw == MAP_FAILED) {
    return nullptr;
  }
  const auto base = reinterpret_cast<std::uintptr_t>(raw);
  const std::uintptr_t aligned = round_up(base, kLargeSampleGranule);
  if (aligned > base) {
    ::munmap(raw, aligned - base);
  }
  const std::size_t tail = (base + over) - (aligned + len);
  if (tail > 0) {
    ::munmap(reinterpret_cast<void*>(aligned + len), tail);
  }
  auto* p = reinterpret_cast<std::uint8_t*>(aligned);
  // Advice only: without transparent huge pages (or with none free) the
  // mapping simply keeps 4 KiB pages.
  (void)::madvise(p, len, MADV_HUGEPAGE);
  return p;
}

class Cache {
 public:
  // A cached mapping of exactly `len` bytes, or nullptr.
  std::uint8_t* take(std::size_t len) noexcept {
    std::lock_guard<std::mutex> lock(mutex_);
    for (auto it = free_.begin(); it != free_.end(); ++it) {
      if (it->second == len) {
        std::uint8_t* p = it->first;
        bytes_ -= len;
        free_.erase(it);
        return p;
      }
    }
    return nullptr;
  }

  // Keeps the mapping for reuse, or unmaps it when the cache is full
  // (evicting the oldest entries first to make room for the newest size).
  void give(std::uint8_t* p, std::size_t len) noexcept {
    std::vector<std::pair<std::uint8_t*, std::size_t>> evicted;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (len <= kSampleBufferCacheBytes) {
        while (!free_.empty() &&
               (free_.size() >= kSampleBufferCacheEntries || bytes_ + len > kSampleBufferCacheBytes)) {
          evicted.push_back(free_.front());
          bytes_ -= free_.front().second;
          free_.erase(free_.begin());
        }
        try {
          free_.emplace_back(p, len);
          bytes_ += len;
          p = nullptr;
        } catch (const std::bad_alloc&) {
          // Unmapped below instead of cached.
        }
      }
    }
    for (const auto& [q, n] : evicted) {
      ::munmap(q, n);
    }
    if (p != nullptr) {
      ::munmap(p, len);
    }
  }

  SampleBufferCacheState state() noexcept {
    std::lock_guard<std::mutex> lock(mutex_);
    return {free_.size(), bytes_};
  }

  void clear() noexcept {
    std::vector<std::pair<std::uint8_t*, std::size_t>> all;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      all.swap(free_);
      bytes_ = 0;
    }
    for (const auto& [q, n] : all) {
      ::munmap(q, n);
    }
  }

  ~Cache() { clear(); }

 private:
  std::mutex mutex_;
  std::vector<std::pair<std::uint8_t*, std::size_t>> free_;  // oldest first
  std::size_t bytes_ = 0;
};

// Constructed on first use and never destroyed: serdata may be freed by
// Cyclone's threads during process exit, after static destructors ran.
Cache& cache() {
  static Cache* c = new Cache();
  return *c;
}

}  // namespace

void SampleBufferDeleter::operator()(std::uint8_t* p) const noexcept {
  if (p == nullptr) {
    return;
  }
  if (mapped == 0) {
    delete[] p;
  } else {
    cache().give(p, mapped);
  }
}

SampleBuffer allocate_sample_buffer(std::size_t size) noexcept {
  if (size < kLargeSampleBuffer) {
    return SampleBuffer(new (std::nothrow) std::uint8_t[size == 0 ? 1 : size], SampleBufferDeleter{0});
  }
  if (size > SIZE_MAX - kLargeSampleGranule * 2) {
    return SampleBuffer(nullptr, SampleBufferDeleter{0});
  }
  const std::size_t len = round_up(size, kLargeSampleGranule);
  std::uint8_t* p = cache().take(len);
  if (p == nullptr) {
    p = map_aligned(len);
  }
  return SampleBuffer(p, SampleBufferDeleter{p == nullptr ? 0 : len});
}

SampleBufferCacheState sample_buffer_cache_state() noexcept { return cache().state(); }

void clear_sample_buffer_cache() noexcept { cache().clear(); }

}  // namespace mantis::rmw::cyclone
