// Write batching for the Cyclone DDS backend (WriterOptions::batch_writes).
//
// Cyclone 0.10 batches per DDS writer, but its only switch, dds_write_set_batch,
// is process-wide: it turns batching on for every writer of every domain in the
// process. So the first batching writer turns it on for good, writers that do
// not batch flush after each of their writes (batching_enabled() tells them to),
// and a BatchFlusher sends whatever a batching writer left queued once its
// flush period has passed (Cyclone never flushes a queued packet by itself).
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <mutex>
#include <thread>
#include <vector>

#include <dds/dds.h>

namespace mantis::rmw::cyclone {

/// Samples up to this many CDR bytes are batched; a larger one is sent at once,
/// together with whatever small samples are queued before it. Measured with
/// `mantis bench runtime` (Cyclone 0.10.2, default 1344-byte fragments): batching
/// raises 1 KB throughput 4-5x and 2 KB 1.7x, but lowers 4 KB (-20 %) and
/// fragmented samples more (64 KB: 1845 -> 646 MB/s).
inline constexpr std::size_t kMaxBatchedSampleBytes = 3072;

/// Turns Cyclone's write batching on in this process (every call; it also
/// reaches domains created since the last one).
void enable_batching();

/// True once enable_batching() has been called in this process.
bool batching_enabled();

/// Flushes registered writers that have queued samples, each at most its
/// period after the write that queued them. One thread, started on the
/// first add(); writers must be removed before they are deleted.
class BatchFlusher {
 public:
  BatchFlusher() = default;
  ~BatchFlusher();
  BatchFlusher(const BatchFlusher&) = delete;
  BatchFlusher& operator=(const BatchFlusher&) = delete;

  /// `queued` is the writer's flag, set by each batched write.
  void add(dds_entity_t writer, std::atomic<bool>* queued, std::chrono::nanoseconds period);
  /// Waits for a flush of this writer in progress, if any.
  void remove(dds_entity_t writer);

 private:
  struct Entry {
    dds_entity_t writer;
    std::atomic<bool>* queued;
    std::chrono::nanoseconds period;
    std::chrono::steady_clock::time_point due;
  };
  void run();

  std::mutex mutex_;
  std::condition_variable wake_;
  std::vector<Entry> entries_;
  bool stop_ = false;
  std::thread thread_;
};

}  // namespace mantis::rmw::cyclone
