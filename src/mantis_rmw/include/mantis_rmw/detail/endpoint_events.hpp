// Matched and QoS-event bookkeeping shared by the middleware plugins' writers and
// readers. Not part of the public API (namespace detail).
#pragma once

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <functional>
#include <mutex>
#include <utility>

#include "mantis_rmw/middleware.hpp"

namespace mantis::rmw::detail {

/// Invokes a user callback from a middleware thread. An exception must not unwind through
/// the DDS library's frames: it is reported on stderr with its message, prefixed by `origin`
/// (e.g. "mantis_rmw/cyclonedds").
template <typename F, typename... Args>
void invoke_user_callback(const char* origin, const char* what, const F& f, Args&&... args) noexcept {
  if (!f) {
    return;
  }
  try {
    f(std::forward<Args>(args)...);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s callback threw: %s\n", origin, what, e.what());
  }
}

/// The matched / QoS-event callbacks and counters of one endpoint.
class EndpointEvents {
 protected:
  explicit EndpointEvents(const char* origin) : origin_(origin) {}

  void deliver_matched(std::uint32_t total, std::int32_t current, std::int32_t change) {
    MatchedStatus st;
    st.total_count = total;
    st.current_count = current;
    st.current_count_change = change;
    std::lock_guard<std::mutex> lock(callback_mutex_);
    invoke_user_callback(origin_, "matched", on_matched_, st);
  }

  void deliver_qos_event(QosEventKind kind, std::uint32_t total, std::int32_t change, const char* policy) {
    QosEvent ev;
    ev.kind = kind;
    ev.total_count = total;
    ev.total_count_change = change;
    if (policy != nullptr) {
      ev.policy = policy;
    }
    switch (kind) {
      case QosEventKind::offered_incompatible_qos:
      case QosEventKind::requested_incompatible_qos: incompatible_.store(total); break;
      case QosEventKind::sample_lost: sample_lost_.store(total); break;
      case QosEventKind::offered_deadline_missed:
      case QosEventKind::requested_deadline_missed: deadline_missed_.store(total); break;
    }
    std::lock_guard<std::mutex> lock(callback_mutex_);
    invoke_user_callback(origin_, "QoS event", on_qos_event_, ev);
  }

  QosEventCounts counts() const {
    QosEventCounts c;
    c.incompatible_qos = incompatible_.load();
    c.sample_lost = sample_lost_.load();
    c.deadline_missed = deadline_missed_.load();
    return c;
  }

  void set_matched(std::function<void(const MatchedStatus&)> cb) {
    std::lock_guard<std::mutex> lock(callback_mutex_);
    on_matched_ = std::move(cb);
  }
  void set_qos_event(std::function<void(const QosEvent&)> cb) {
    std::lock_guard<std::mutex> lock(callback_mutex_);
    on_qos_event_ = std::move(cb);
  }

  /// Drops both callbacks; the caller holds callback_mutex_.
  void clear_callbacks_locked() {
    on_matched_ = nullptr;
    on_qos_event_ = nullptr;
  }

  const char* origin_;
  std::mutex callback_mutex_;  // held while a user callback runs

 private:
  std::function<void(const MatchedStatus&)> on_matched_;
  std::function<void(const QosEvent&)> on_qos_event_;
  std::atomic<std::uint32_t> incompatible_{0};
  std::atomic<std::uint32_t> sample_lost_{0};
  std::atomic<std::uint32_t> deadline_missed_{0};
};

}  // namespace mantis::rmw::detail
