// Internal: a small parallel-for over an index range with std::thread workers.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace mantis_sim::detail
{

/// Calls fn(begin, end) over [0, n) in chunks of `chunk`, on `threads` threads
/// (the caller's thread is one of them). The first exception is rethrown.
template <typename Fn>
void parallel_for(int64_t n, int threads, int64_t chunk, Fn&& fn)
{
  if (n <= 0) {
    return;
  }
  chunk = std::max<int64_t>(1, chunk);
  threads = std::max(1, std::min<int>(threads, static_cast<int>((n + chunk - 1) / chunk)));
  std::atomic<int64_t> next{0};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto work = [&] {
    try {
      for (;;) {
        const int64_t b = next.fetch_add(chunk);
        if (b >= n) {
          break;
        }
        fn(b, std::min(n, b + chunk));
      }
    } catch (...) {
      const std::lock_guard<std::mutex> lock(error_mutex);
      if (!error) {
        error = std::current_exception();  // rethrown below, not swallowed
      }
      next.store(n);
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) {
    pool.emplace_back(work);
  }
  work();
  for (auto& t : pool) {
    t.join();
  }
  if (error) {
    std::rethrow_exception(error);
  }
}

/// Deterministic 64-bit hash (splitmix64 finaliser).
inline uint64_t hash64(uint64_t x)
{
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

/// Uniform in [0, 1) from a hash.
inline double hash_uniform(uint64_t h)
{
  return static_cast<double>(h >> 11) * (1.0 / 9007199254740992.0);
}

/// Approximately standard-normal value from a hash (sum of four 16-bit uniforms, Irwin-Hall).
inline float hash_gauss(uint64_t h)
{
  const float s = static_cast<float>(h & 0xffff) + static_cast<float>((h >> 16) & 0xffff) +
                  static_cast<float>((h >> 32) & 0xffff) + static_cast<float>((h >> 48) & 0xffff);
  // mean 2 * 65535, variance 4 * 65536^2 / 12
  return (s - 131070.0f) * (1.0f / 37837.2f);
}

}  // namespace mantis_sim::detail
