#include "write_batching.hpp"

#include <algorithm>
#include <atomic>

namespace mantis::rmw::cyclone {

namespace {
std::atomic<bool> g_batching{false};
}  // namespace

void enable_batching() {
  // Set before Cyclone's switch: a writer that saw batching on then sees the flag.
  g_batching.store(true);
  dds_write_set_batch(true);
}

bool batching_enabled() { return g_batching.load(); }

BatchFlusher::~BatchFlusher() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void BatchFlusher::add(dds_entity_t writer, std::atomic<bool>* queued, std::chrono::nanoseconds period) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    entries_.push_back({writer, queued, period, std::chrono::steady_clock::now() + period});
    if (!thread_.joinable()) thread_ = std::thread([this] { run(); });
  }
  wake_.notify_all();
}

void BatchFlusher::remove(dds_entity_t writer) {
  std::lock_guard<std::mutex> lock(mutex_);
  entries_.erase(std::remove_if(entries_.begin(), entries_.end(),
                                [writer](const Entry& e) { return e.writer == writer; }),
                 entries_.end());
}

void BatchFlusher::run() {
  std::unique_lock<std::mutex> lock(mutex_);
  while (!stop_) {
    if (entries_.empty()) {
      wake_.wait(lock, [this] { return stop_ || !entries_.empty(); });
      continue;
    }
    auto next = entries_.front().due;
    for (const Entry& e : entries_) next = std::min(next, e.due);
    wake_.wait_until(lock, next);
    const auto now = std::chrono::steady_clock::now();
    for (Entry& e : entries_) {
      if (e.due > now) continue;
      // Flushing with the lock held keeps remove() from returning while the
      // writer is being flushed; dds_write_flush never calls back into us.
      if (e.queued->exchange(false)) dds_write_flush(e.writer);
      e.due = now + e.period;
    }
  }
}

}  // namespace mantis::rmw::cyclone
