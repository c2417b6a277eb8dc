// The graph as one participant of a middleware plugin knows it, and the thread that hands its
// changes to the graph listener. Shared by the plugins; not part of the public API.
#pragma once

#include <condition_variable>
#include <deque>
#include <functional>
#include <mutex>
#include <thread>
#include <unordered_map>
#include <utility>
#include <vector>

#include "mantis_rmw/detail/endpoint_events.hpp"
#include "mantis_rmw/middleware.hpp"

namespace mantis::rmw::detail {

/// Entities by GID plus a queue of changes delivered on a thread of its own: graph callbacks
/// then run outside the DDS library's threads, so a callback may create or delete entities
/// (which feeds discovery again) without deadlocking against the listener that produced the
/// change. Setting a listener delivers a snapshot of what is known and drops the queue (whose
/// changes the snapshot already reflects): nothing is seen twice or missed.
class GraphDispatcher {
 public:
  /// Changes made under the dispatcher's lock, see update().
  class Changes {
   public:
    const std::unordered_map<Gid, GraphEvent>& known() const { return d_.known_; }
    /// Records `ev` as alive (replacing what was known under its GID) and queues it.
    void appeared(GraphEvent ev) {
      ev.alive = true;
      d_.known_[ev.gid] = ev;
      d_.queue_.push_back(std::move(ev));
      queued_ = true;
    }
    /// Forgets `gid` and queues its removal; false when it was not known.
    bool vanished(const Gid& gid) {
      auto k = d_.known_.find(gid);
      if (k == d_.known_.end()) {
        return false;
      }
      GraphEvent ev = std::move(k->second);
      d_.known_.erase(k);
      ev.alive = false;
      d_.queue_.push_back(std::move(ev));
      queued_ = true;
      return true;
    }
    /// Forgets every entity of `participant` (itself included).
    void participant_vanished(const Gid& participant) {
      std::vector<Gid> gone;
      for (const auto& [gid, ev] : d_.known_) {
        if (gid.same_participant(participant)) {
          gone.push_back(gid);
        }
      }
      for (const Gid& gid : gone) {
        vanished(gid);
      }
    }

   private:
    friend class GraphDispatcher;
    explicit Changes(GraphDispatcher& d) : d_(d) {}
    GraphDispatcher& d_;
    bool queued_ = false;
  };

  /// `origin` prefixes reports of throwing listeners (e.g. "mantis_rmw/cyclonedds").
  explicit GraphDispatcher(const char* origin) : origin_(origin) {}
  ~GraphDispatcher() { stop(); }
  GraphDispatcher(const GraphDispatcher&) = delete;
  GraphDispatcher& operator=(const GraphDispatcher&) = delete;

  void start() { thread_ = std::thread([this] { run(); }); }
  /// Stops and joins the delivery thread; never call it from a graph callback.
  void stop() {
    {
      std::lock_guard<std::mutex> state(state_mutex_);
      stop_ = true;
    }
    queue_cv_.notify_all();
    if (thread_.joinable()) {
      thread_.join();
    }
  }

  /// Runs `f(Changes&)` under the lock; state the caller keeps beside the graph (e.g. DDS
  /// instance handles) may live under it too. Wakes the delivery thread when `f` queued.
  template <typename F>
  void update(F&& f) {
    bool queued = false;
    {
      std::lock_guard<std::mutex> state(state_mutex_);
      Changes changes(*this);
      f(changes);
      queued = changes.queued_;
    }
    if (queued) {
      queue_cv_.notify_one();
    }
  }

  void set_listener(std::function<void(const GraphEvent&)> listener) {
    std::lock_guard<std::mutex> dispatch(dispatch_mutex_);
    std::vector<GraphEvent> snapshot;
    {
      std::lock_guard<std::mutex> state(state_mutex_);
      queue_.clear();
      snapshot.reserve(known_.size());
      for (const auto& [gid, ev] : known_) {
        snapshot.push_back(ev);
      }
    }
    listener_ = std::move(listener);
    for (const auto& ev : snapshot) {
      invoke_user_callback(origin_, "graph listener", listener_, ev);
    }
  }

  std::vector<GraphEvent> snapshot() const {
    std::lock_guard<std::mutex> state(state_mutex_);
    std::vector<GraphEvent> out;
    out.reserve(known_.size());
    for (const auto& [gid, ev] : known_) {
      out.push_back(ev);
    }
    return out;
  }

 private:
  void run() {
    for (;;) {
      {
        std::unique_lock<std::mutex> state(state_mutex_);
        queue_cv_.wait(state, [this] { return stop_ || !queue_.empty(); });
        if (stop_) {
          return;
        }
      }
      std::lock_guard<std::mutex> dispatch(dispatch_mutex_);
      std::deque<GraphEvent> batch;
      {
        std::lock_guard<std::mutex> state(state_mutex_);
        if (stop_) {
          return;
        }
        batch.swap(queue_);
      }
      for (const auto& ev : batch) {
        invoke_user_callback(origin_, "graph listener", listener_, ev);
      }
    }
  }

  const char* origin_;
  std::mutex dispatch_mutex_;  // serialises graph callbacks; taken before state_mutex_
  std::function<void(const GraphEvent&)> listener_;  // guarded by dispatch_mutex_
  mutable std::mutex state_mutex_;  // guards known_, queue_, stop_
  std::unordered_map<Gid, GraphEvent> known_;
  std::deque<GraphEvent> queue_;  // changes not yet delivered to listener_
  std::condition_variable queue_cv_;
  bool stop_ = false;
  std::thread thread_;
};

}  // namespace mantis::rmw::detail
