// Typed subscriptions. Callbacks may take the message as
//   std::shared_ptr<const T>   (read-only; in-process subscribers share one object)
//   std::unique_ptr<T>         (owning; gets its own copy, or the original)
//   const T&
// optionally followed by `const mantis::MessageInfo&`.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <type_traits>
#include <variant>

#include "mantis_interfaces/serialization.hpp"
#include "mantis_rmw/middleware.hpp"
#include "mantis_runtime/detail/core.hpp"
#include "mantis_runtime/detail/intra_process.hpp"
#include "mantis_runtime/message_info.hpp"
#include "mantis_runtime/publisher.hpp"
#include "mantis_runtime/qos.hpp"

namespace mantis {

struct SubscriptionOptions {
  /// Group the callback runs in (default: the node's mutually exclusive group).
  std::shared_ptr<CallbackGroup> callback_group;
  /// Endpoint USER_DATA.
  std::string user_data;
  /// Override the node's use_intra_process_comms for this subscription.
  std::optional<bool> use_intra_process_comms;
  /// Listener-driven delivery (advanced, off by default): samples that come through DDS (from
  /// other processes, or from this process's publishers when intra-process delivery is off) are
  /// taken and handed to the callback on the middleware's own thread the moment they arrive -- a
  /// DDS listener, as ddsperf's default mode -- instead of waking an executor: no thread switch,
  /// the lowest latency. The callback then runs outside executors and callback groups,
  /// concurrently with them: keep it short, non-blocking and thread-safe (while it runs, that
  /// middleware thread delivers nothing else). An exception from it is logged and the sample
  /// dropped. Intra-process (zero-copy) deliveries still run on the executor. Meant for small
  /// samples: publishing a large (fragmented, > 62 kB) reply from such a callback writes it from
  /// the receive thread and makes round trips several times slower than executor delivery.
  bool deliver_on_middleware_thread = false;
};

/// Type-independent part: DDS reader, readiness, counters.
class SubscriptionBase : public detail::Executable {
 public:
  SubscriptionBase(std::shared_ptr<detail::NodeBase> node, const std::string& topic,
                   const mantis_interfaces::TypeInfo& type, const QoS& qos,
                   const SubscriptionOptions& options, bool intra_process);
  ~SubscriptionBase() override;

  const std::string& get_topic_name() const { return topic_; }
  const QosProfile& get_qos() const { return qos_; }
  rmw::Gid get_gid() const { return reader_->gid(); }
  bool uses_intra_process() const { return intra_process_; }
  /// Matched DDS writers plus publishers of this process (intra-process).
  std::size_t get_publisher_count() const;
  bool wait_for_matched(std::size_t count, std::chrono::nanoseconds timeout) const;
  /// Samples from DDS that could not be deserialised (dropped, logged).
  std::uint64_t dropped_samples() const { return dropped_.load(); }
  /// Messages handed to the callback.
  std::uint64_t received_count() const { return received_.load(); }

  bool try_claim() override;
  void execute() override;

 protected:
  /// Pops one intra-process item and runs the callback; false when none.
  virtual bool dispatch_queued() = 0;
  virtual bool has_queued() const = 0;
  /// Deserialises and runs the callback.
  virtual void dispatch_bytes(const std::uint8_t* data, std::size_t size,
                              const MessageInfo& info) = 0;
  void report_bad_sample(const std::string& error);
  void queued_notify() { node_->notify(); }
  /// With deliver_on_middleware_thread: hands DDS samples to the callback on the middleware's
  /// thread from now on (and those already waiting, on this thread). Called by Subscription<T>
  /// once it is fully constructed; stop_middleware_delivery() before it is destroyed (returns
  /// after a delivery in progress has finished).
  void start_middleware_delivery();
  void stop_middleware_delivery();

  std::string topic_;
  const mantis_interfaces::TypeInfo* type_;
  QosProfile qos_;
  bool intra_process_;
  std::unique_ptr<rmw::Reader> reader_;
  std::shared_ptr<detail::IpcTopic> ipc_topic_;
  std::atomic<bool> dds_ready_{true};
  std::atomic<std::uint64_t> dropped_{0};
  std::atomic<std::uint64_t> received_{0};

 private:
  /// Takes and dispatches every waiting DDS sample (middleware-thread delivery).
  void drain_middleware();

  const bool middleware_delivery_;
  std::mutex delivery_mutex_;  ///< one drain at a time (the middleware's thread or start's)
  rmw::SerializedSample sample_;
  std::mutex sample_mutex_;
};

namespace detail {

template <class T>
struct AnySubscriptionCallback {
  using Shared = std::function<void(std::shared_ptr<const T>)>;
  using SharedInfo = std::function<void(std::shared_ptr<const T>, const MessageInfo&)>;
  using Unique = std::function<void(std::unique_ptr<T>)>;
  using UniqueInfo = std::function<void(std::unique_ptr<T>, const MessageInfo&)>;
  using Ref = std::function<void(const T&)>;
  using RefInfo = std::function<void(const T&, const MessageInfo&)>;
  std::variant<Shared, SharedInfo, Unique, UniqueInfo, Ref, RefInfo> cb;

  template <class F>
  static AnySubscriptionCallback make(F&& f) {
    using D = std::decay_t<F>;
    AnySubscriptionCallback a;
    if constexpr (std::is_invocable_v<D&, std::shared_ptr<const T>, const MessageInfo&>) {
      a.cb = SharedInfo(std::forward<F>(f));
    } else if constexpr (std::is_invocable_v<D&, std::shared_ptr<const T>>) {
      a.cb = Shared(std::forward<F>(f));
    } else if constexpr (std::is_invocable_v<D&, std::unique_ptr<T>, const MessageInfo&>) {
      a.cb = UniqueInfo(std::forward<F>(f));
    } else if constexpr (std::is_invocable_v<D&, std::unique_ptr<T>>) {
      a.cb = Unique(std::forward<F>(f));
    } else if constexpr (std::is_invocable_v<D&, const T&, const MessageInfo&>) {
      a.cb = RefInfo(std::forward<F>(f));
    } else if constexpr (std::is_invocable_v<D&, const T&>) {
      a.cb = Ref(std::forward<F>(f));
    } else {
      static_assert(std::is_invocable_v<D&, const T&>,
                    "subscription callback must take std::shared_ptr<const T>, std::unique_ptr<T> "
                    "or const T&, optionally followed by const mantis::MessageInfo&");
    }
    return a;
  }
  bool owning() const { return cb.index() == 2 || cb.index() == 3; }

  void call_shared(std::shared_ptr<const T> m, const MessageInfo& info) const {
    switch (cb.index()) {
      case 0: std::get<0>(cb)(std::move(m)); break;
      case 1: std::get<1>(cb)(std::move(m), info); break;
      case 2: std::get<2>(cb)(std::make_unique<T>(*m)); break;
      case 3: std::get<3>(cb)(std::make_unique<T>(*m), info); break;
      case 4: std::get<4>(cb)(*m); break;
      default: std::get<5>(cb)(*m, info); break;
    }
  }
  void call_unique(std::unique_ptr<T> m, const MessageInfo& info) const {
    switch (cb.index()) {
      case 0: std::get<0>(cb)(std::shared_ptr<const T>(std::move(m))); break;
      case 1: std::get<1>(cb)(std::shared_ptr<const T>(std::move(m)), info); break;
      case 2: std::get<2>(cb)(std::move(m)); break;
      case 3: std::get<3>(cb)(std::move(m), info); break;
      case 4: std::get<4>(cb)(*m); break;
      default: std::get<5>(cb)(*m, info); break;
    }
  }
};

}  // namespace detail

template <class T>
class Subscription : public SubscriptionBase, public detail::IpcSubscription<T> {
 public:
  using SharedPtr = std::shared_ptr<Subscription<T>>;

  Subscription(std::shared_ptr<detail::NodeBase> node, const std::string& topic, const QoS& qos,
               detail::AnySubscriptionCallback<T> callback, const SubscriptionOptions& options,
               bool intra_process)
      : SubscriptionBase(std::move(node), topic, mantis_interfaces::type_info<T>(), qos, options,
                         intra_process),
        detail::IpcSubscription<T>(&mantis_interfaces::type_info<T>(), qos.profile()),
        callback_(std::move(callback)) {
    if (options.deliver_on_middleware_thread) start_middleware_delivery();
  }

  ~Subscription() override {
    stop_middleware_delivery();
    if (ipc_topic_) ipc_topic_->remove_subscription(this);
  }

  // IpcSubscription<T>
  bool ipc_owning() const override { return callback_.owning(); }
  void push_shared(std::shared_ptr<const T> msg, const MessageInfo& info) override {
    push(Item{std::move(msg), nullptr, nullptr, info});
  }
  void push_unique(std::unique_ptr<T> msg, const MessageInfo& info) override {
    push(Item{nullptr, std::move(msg), nullptr, info});
  }
  void push_serialized(std::shared_ptr<const SerializedMessage> msg) override {
    MessageInfo info = msg->info;
    push(Item{nullptr, nullptr, std::move(msg), info});
  }

 protected:
  bool has_queued() const override {
    std::lock_guard lock(queue_mutex_);
    return !queue_.empty();
  }
  bool dispatch_queued() override {
    Item item;
    {
      std::lock_guard lock(queue_mutex_);
      if (queue_.empty()) return false;
      item = std::move(queue_.front());
      queue_.pop_front();
    }
    received_.fetch_add(1, std::memory_order_relaxed);
    if (item.shared) {
      callback_.call_shared(std::move(item.shared), item.info);
    } else if (item.unique) {
      callback_.call_unique(std::move(item.unique), item.info);
    } else {
      received_.fetch_sub(1, std::memory_order_relaxed);
      dispatch_bytes(item.bytes->data.data(), item.bytes->data.size(), item.info);
    }
    return true;
  }
  void dispatch_bytes(const std::uint8_t* data, std::size_t size,
                      const MessageInfo& info) override {
    auto msg = std::make_unique<T>();
    if (auto st = mantis_interfaces::deserialize(data, size, *msg); !st.ok()) {
      report_bad_sample(st.message());
      return;
    }
    received_.fetch_add(1, std::memory_order_relaxed);
    callback_.call_unique(std::move(msg), info);
  }

 private:
  struct Item {
    std::shared_ptr<const T> shared;
    std::unique_ptr<T> unique;
    std::shared_ptr<const SerializedMessage> bytes;
    MessageInfo info;
  };
  void push(Item item) {
    {
      std::lock_guard lock(queue_mutex_);
      queue_.push_back(std::move(item));
      if (qos_.history == History::keep_last) {
        while (queue_.size() > static_cast<std::size_t>(qos_.depth)) queue_.pop_front();
      }
    }
    queued_notify();
  }

  detail::AnySubscriptionCallback<T> callback_;
  mutable std::mutex queue_mutex_;
  std::deque<Item> queue_;
};

}  // namespace mantis
