#include "mat_pool.hpp"

#include <cstddef>
#include <map>
#include <mutex>
#include <vector>

namespace mantis::detection::detail
{
namespace
{

/// Memory the pool keeps at most in free blocks; beyond it freed blocks go back to the system.
constexpr std::size_t kMaxCachedBytes = std::size_t{128} << 20;

/// Bytes before each block's data holding the block's size (a multiple of the data alignment).
constexpr std::size_t kHeader = 64;

/// Block size for a request: whole 4 KiB pages up to 64 KiB, then steps of 1/8 (at most 12.5 %
/// unused).
std::size_t block_size(std::size_t bytes)
{
  constexpr std::size_t kPage = 4096;
  std::size_t s = (bytes + kPage - 1) / kPage * kPage;
  if (s <= 16 * kPage) {
    return s;
  }
  std::size_t top = 16 * kPage;
  while (top * 2 <= s) {
    top *= 2;
  }
  const std::size_t step = top / 8;
  return (s + step - 1) / step * step;
}

/// As OpenCV's default allocator (cv::fastMalloc blocks; user data goes to that allocator), with
/// the blocks kept for reuse.
class ReuseAllocator : public cv::MatAllocator
{
public:
  cv::UMatData * allocate(int dims, const int * sizes, int type, void * data0, std::size_t * step,
    cv::AccessFlag flags, cv::UMatUsageFlags usage) const override
  {
    if (data0 != nullptr) {  // user data: nothing to pool
      return cv::Mat::getStdAllocator()->allocate(dims, sizes, type, data0, step, flags, usage);
    }
    std::size_t total = CV_ELEM_SIZE(type);
    for (int i = dims - 1; i >= 0; --i) {
      if (step != nullptr) {
        step[i] = total;
      }
      total *= static_cast<std::size_t>(sizes[i]);
    }
    auto * u = new cv::UMatData(this);
    u->data = u->origdata = static_cast<uchar *>(take(block_size(total)));
    u->size = total;
    return u;
  }

  bool allocate(cv::UMatData * u, cv::AccessFlag /*flags*/, cv::UMatUsageFlags /*usage*/) const override
  {
    return u != nullptr;
  }

  void deallocate(cv::UMatData * u) const override
  {
    if (u == nullptr) {
      return;
    }
    CV_Assert(u->urefcount == 0 && u->refcount == 0);
    give(u->origdata);
    u->origdata = nullptr;
    delete u;
  }

private:
  /// Data of a block for `bytes`: a free block of at least that size and at most twice it (so
  /// the memory of large pyramid levels serves the smaller ones), else a new one.
  void * take(std::size_t bytes) const
  {
    uchar * block = nullptr;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      for (auto it = free_.lower_bound(bytes); it != free_.end() && it->first <= 2 * bytes; ++it) {
        if (!it->second.empty()) {
          block = static_cast<uchar *>(it->second.back());
          it->second.pop_back();
          cached_ -= it->first;
          break;
        }
      }
    }
    if (block == nullptr) {
      block = static_cast<uchar *>(cv::fastMalloc(kHeader + bytes));
      *reinterpret_cast<std::size_t *>(block) = bytes;
    }
    return block + kHeader;
  }

  void give(void * data) const
  {
    uchar * block = static_cast<uchar *>(data) - kHeader;
    const std::size_t bytes = *reinterpret_cast<const std::size_t *>(block);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (cached_ + bytes <= kMaxCachedBytes) {
        free_[bytes].push_back(block);
        cached_ += bytes;
        return;
      }
    }
    cv::fastFree(block);
  }

  mutable std::mutex mutex_;
  mutable std::map<std::size_t, std::vector<void *>> free_;  ///< block size -> free blocks (their headers)
  mutable std::size_t cached_ = 0;
};

}  // namespace

cv::MatAllocator * reuse_allocator()
{
  // Never destroyed: matrices holding its blocks may outlive static destruction order.
  static ReuseAllocator * const allocator = new ReuseAllocator();
  return allocator;
}

}  // namespace mantis::detection::detail
