// Internal: reusable memory for the detector's per-image temporaries.
//
// Detection allocates and frees tens of megabytes of images per call (pyramid levels, channel
// images, integral images, depth medians). Freed blocks that large go back to the kernel (mmap /
// heap trimming), so every call pays one page fault per 4 KiB touched again -- on the
// virtualised machines this runs on, a fault costs more than the arithmetic on the page (about a
// fifth of a detection). Matrices created through pooled() take their memory from blocks kept
// for reuse instead; what they compute is unchanged.
#pragma once

#include <opencv2/core.hpp>

namespace mantis::detection::detail
{

/// Process-wide cv::MatAllocator keeping freed blocks (grouped by size) for reuse, up to a cap on
/// the memory it keeps; thread-safe; never destroyed.
cv::MatAllocator * reuse_allocator();

/// An empty matrix whose allocations (create(), any OpenCV function writing it) come from
/// reuse_allocator().
inline cv::Mat pooled()
{
  cv::Mat m;
  m.allocator = reuse_allocator();
  return m;
}

inline cv::Mat pooled(cv::Size size, int type)
{
  cv::Mat m = pooled();
  m.create(size, type);
  return m;
}

/// A pooled copy of `m`.
inline cv::Mat pooled_clone(const cv::Mat & m)
{
  cv::Mat out = pooled();
  m.copyTo(out);
  return out;
}

}  // namespace mantis::detection::detail
