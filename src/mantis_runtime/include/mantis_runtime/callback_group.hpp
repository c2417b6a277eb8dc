// Callback groups: which callbacks of a node may run at the same time in a
// multi-threaded executor.
#pragma once

#include <atomic>

namespace mantis {

enum class CallbackGroupType {
  MutuallyExclusive,  ///< at most one callback of the group runs at a time (node default)
  Reentrant,          ///< callbacks (even the same one) may run concurrently
};

class CallbackGroup {
 public:
  explicit CallbackGroup(CallbackGroupType type) : type_(type) {}
  CallbackGroupType type() const { return type_; }

  /// Executor side: reserve the group for one callback; false when a mutually
  /// exclusive group is already running one.
  bool try_enter() {
    if (type_ == CallbackGroupType::Reentrant) return true;
    bool expected = false;
    return busy_.compare_exchange_strong(expected, true, std::memory_order_acquire);
  }
  void leave() {
    if (type_ == CallbackGroupType::MutuallyExclusive) busy_.store(false, std::memory_order_release);
  }

 private:
  CallbackGroupType type_;
  std::atomic<bool> busy_{false};
};

}  // namespace mantis
