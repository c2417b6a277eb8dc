// Copyright 2026 Mantis developers. Apache-2.0.
#ifndef MANTIS_RUNTIME__SYNCHRONIZER_HPP_
#define MANTIS_RUNTIME__SYNCHRONIZER_HPP_

/// @file
/// Message synchronisers for two or three topics, as message_filters' ExactTime and
/// ApproximateTime policies. Feed them from subscription callbacks with add<I>(msg); the
/// registered callback receives one message per topic. Messages need a std_msgs/Header
/// `header` (or specialise mantis::message_stamp_ns for the type).
///
///   ApproximateTimeSynchronizer<Image, Image> sync(10, std::chrono::milliseconds(20));
///   sync.register_callback([](const auto & image, const auto & depth) {...});
///   node.create_subscription<Image>("image", qos, [&](std::shared_ptr<const Image> m) {
///     sync.add<0>(m);});
///
/// Approximate policy (documented difference from message_filters' optimal search): take
/// the latest of the oldest queued stamps as the pivot, pick per topic the message closest
/// to it, and emit once no later arrival could be closer (each pick is at or after the
/// pivot, or a later message is already queued). Sets spread wider than max_interval
/// drop the oldest message instead. Emitted and older messages leave the queues.

#include <algorithm>
#include <array>
#include <cstdlib>
#include <chrono>
#include <cstdint>
#include <deque>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <tuple>
#include <utility>

namespace mantis
{

template<class M>
int64_t message_stamp_ns(const M & m)
{
  return static_cast<int64_t>(m.header.stamp.sec) * 1000000000LL +
         static_cast<int64_t>(m.header.stamp.nanosec);
}

template<class ... Ms>
class ExactTimeSynchronizer
{
  static_assert(sizeof...(Ms) >= 2 && sizeof...(Ms) <= 9, "synchronise 2 to 9 topics");

public:
  using Callback = std::function<void(const std::shared_ptr<const Ms> &...)>;

  explicit ExactTimeSynchronizer(std::size_t queue_size)
  : queue_size_(std::max<std::size_t>(1, queue_size)) {}

  void register_callback(Callback cb)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    callback_ = std::move(cb);
  }

  template<std::size_t I>
  void add(std::shared_ptr<const std::tuple_element_t<I, std::tuple<Ms...>>> msg)
  {
    std::optional<std::tuple<std::shared_ptr<const Ms>...>> ready;
    Callback cb;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      const int64_t stamp = message_stamp_ns(*msg);
      auto & q = std::get<I>(queues_);
      q[stamp] = std::move(msg);
      if (q.size() > queue_size_) {
        q.erase(q.begin());
        ++dropped_;
      }
      if (all_have(stamp, std::index_sequence_for<Ms...>{})) {
        ready = take(stamp, std::index_sequence_for<Ms...>{});
        cb = callback_;
      }
    }
    if (ready && cb) {std::apply(cb, *ready);}
  }

  /// Messages discarded without being part of an emitted set.
  uint64_t dropped() const
  {
    std::lock_guard<std::mutex> lock(mutex_);
    return dropped_;
  }

private:
  template<std::size_t ... Is>
  bool all_have(int64_t stamp, std::index_sequence<Is...>) const
  {
    return (std::get<Is>(queues_).count(stamp) && ...);
  }
  template<std::size_t ... Is>
  std::tuple<std::shared_ptr<const Ms>...> take(int64_t stamp, std::index_sequence<Is...>)
  {
    std::tuple<std::shared_ptr<const Ms>...> out{std::get<Is>(queues_).at(stamp)...};
    (erase_up_to(std::get<Is>(queues_), stamp), ...);
    return out;
  }
  template<class Q>
  void erase_up_to(Q & q, int64_t stamp)
  {
    auto end = q.upper_bound(stamp);
    dropped_ += static_cast<uint64_t>(std::distance(q.begin(), end)) - 1;
    q.erase(q.begin(), end);
  }

  std::size_t queue_size_;
  mutable std::mutex mutex_;
  Callback callback_;
  std::tuple<std::map<int64_t, std::shared_ptr<const Ms>>...> queues_;
  uint64_t dropped_ = 0;
};

template<class ... Ms>
class ApproximateTimeSynchronizer
{
  static_assert(sizeof...(Ms) >= 2 && sizeof...(Ms) <= 9, "synchronise 2 to 9 topics");
  static constexpr std::size_t N = sizeof...(Ms);

public:
  using Callback = std::function<void(const std::shared_ptr<const Ms> &...)>;

  ApproximateTimeSynchronizer(std::size_t queue_size,
    std::chrono::nanoseconds max_interval = std::chrono::nanoseconds::max())
  : queue_size_(std::max<std::size_t>(1, queue_size)), max_interval_(max_interval.count()) {}

  void register_callback(Callback cb)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    callback_ = std::move(cb);
  }

  template<std::size_t I>
  void add(std::shared_ptr<const std::tuple_element_t<I, std::tuple<Ms...>>> msg)
  {
    std::vector<std::tuple<std::shared_ptr<const Ms>...>> ready;
    Callback cb;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      const int64_t stamp = message_stamp_ns(*msg);
      auto & q = std::get<I>(queues_);
      if (stamp <= last_emitted_[I]) {   // older than a set already emitted
        ++dropped_;
        return;
      }
      auto pos = std::upper_bound(q.begin(), q.end(), stamp,
          [](int64_t s, const auto & e) {return s < e.first;});
      q.insert(pos, {stamp, std::move(msg)});
      if (q.size() > queue_size_) {
        q.pop_front();
        ++dropped_;
      }
      while (auto set = try_emit(std::index_sequence_for<Ms...>{})) {
        ready.push_back(std::move(*set));
      }
      cb = callback_;
    }
    if (cb) {
      for (auto & set : ready) {std::apply(cb, set);}
    }
  }

  uint64_t dropped() const
  {
    std::lock_guard<std::mutex> lock(mutex_);
    return dropped_;
  }

private:
  template<std::size_t ... Is>
  std::optional<std::tuple<std::shared_ptr<const Ms>...>> try_emit(std::index_sequence<Is...>)
  {
    while (true) {
      if (!(!std::get<Is>(queues_).empty() && ...)) {return std::nullopt;}
      const int64_t pivot = std::max({std::get<Is>(queues_).front().first...});
      std::array<std::size_t, N> pick{};
      std::array<int64_t, N> stamps{};
      bool final_pick = true;
      ((choose(std::get<Is>(queues_), pivot, pick[Is], stamps[Is], final_pick)), ...);
      if (!final_pick) {return std::nullopt;}
      const int64_t lo = *std::min_element(stamps.begin(), stamps.end());
      const int64_t hi = *std::max_element(stamps.begin(), stamps.end());
      if (hi - lo > max_interval_) {
        // Drop the oldest head: it cannot be part of a set within max_interval.
        int64_t oldest = std::numeric_limits<int64_t>::max();
        std::size_t which = 0;
        ((std::get<Is>(queues_).front().first < oldest ?
        (oldest = std::get<Is>(queues_).front().first, which = Is, 0) : 0), ...);
        ((which == Is ? (std::get<Is>(queues_).pop_front(), 0) : 0), ...);
        ++dropped_;
        continue;
      }
      std::tuple<std::shared_ptr<const Ms>...> out{std::get<Is>(queues_)[pick[Is]].second...};
      ((last_emitted_[Is] = stamps[Is]), ...);
      ((dropped_ += pick[Is],
      std::get<Is>(queues_).erase(std::get<Is>(queues_).begin(),
      std::get<Is>(queues_).begin() + static_cast<std::ptrdiff_t>(pick[Is]) + 1)), ...);
      return out;
    }
  }

  template<class Q>
  static void choose(const Q & q, int64_t pivot, std::size_t & index, int64_t & stamp, bool & final_pick)
  {
    std::size_t best = 0;
    for (std::size_t i = 1; i < q.size(); ++i) {
      if (std::llabs(q[i].first - pivot) < std::llabs(q[best].first - pivot)) {best = i;}
    }
    index = best;
    stamp = q[best].first;
    if (!(q[best].first >= pivot || best + 1 < q.size())) {final_pick = false;}
  }

  std::size_t queue_size_;
  int64_t max_interval_;
  mutable std::mutex mutex_;
  Callback callback_;
  std::tuple<std::deque<std::pair<int64_t, std::shared_ptr<const Ms>>>...> queues_;
  std::array<int64_t, N> last_emitted_ = make_min();
  uint64_t dropped_ = 0;

  static std::array<int64_t, N> make_min()
  {
    std::array<int64_t, N> a{};
    a.fill(std::numeric_limits<int64_t>::min());
    return a;
  }
};

}  // namespace mantis

#endif  // MANTIS_RUNTIME__SYNCHRONIZER_HPP_
