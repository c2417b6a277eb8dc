// Memory for the bytes of one sample (a serdata's CDR), written once and read
// by Cyclone's send path, our take, or both.
//
// Why not plain new[]: a multi-megabyte buffer from malloc is usually fresh
// memory (glibc maps large blocks and returns them to the kernel on free), and
// touching fresh memory costs one page fault per 4 KiB page. On this class of
// machine (virtualised page tables) a fault costs ~18 us, so filling a fresh
// 8 MiB buffer took ~37 ms against ~0.4 ms for warm memory: on the 8 MB round
// trip that was several copies' worth per hop. Large buffers therefore come
// from 2 MiB-aligned mappings advised for transparent huge pages (4 faults
// instead of 2048 for 8 MiB where the kernel has huge pages, which it does
// not have to), and a few freed ones are kept for reuse so steady-state
// traffic of one size touches no fresh memory at all.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>

namespace mantis::rmw::cyclone {

/// Buffers of at least this many bytes come from huge-page mappings and the
/// reuse cache; smaller ones from new[].
inline constexpr std::size_t kLargeSampleBuffer = std::size_t{1} << 20;
/// Granule (and alignment) of large buffers: the x86-64 huge page.
inline constexpr std::size_t kLargeSampleGranule = std::size_t{2} << 20;
/// At most this many freed large buffers, and this many bytes of them, are
/// kept for reuse per process; beyond that they are unmapped.
inline constexpr std::size_t kSampleBufferCacheEntries = 8;
inline constexpr std::size_t kSampleBufferCacheBytes = std::size_t{64} << 20;

/// Frees (or caches) a buffer from allocate_sample_buffer.
struct SampleBufferDeleter {
  std::size_t mapped = 0;  ///< bytes mapped (large buffers), 0 for new[] ones
  void operator()(std::uint8_t* p) const noexcept;
};
using SampleBuffer = std::unique_ptr<std::uint8_t[], SampleBufferDeleter>;

/// A buffer with room for at least `size` bytes (none zeroed), or a null one
/// when memory is exhausted. Thread-safe; never throws.
SampleBuffer allocate_sample_buffer(std::size_t size) noexcept;

/// What the reuse cache holds now (for tests and diagnostics).
struct SampleBufferCacheState {
  std::size_t entries = 0;
  std::size_t bytes = 0;
};
SampleBufferCacheState sample_buffer_cache_state() noexcept;

/// Unmaps every cached buffer.
void clear_sample_buffer_cache() noexcept;

}  // namespace mantis::rmw::cyclone
