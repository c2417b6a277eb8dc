// Typed publishers with zero-copy intra-process delivery.
//
//   auto pub = node.create_publisher<sensor_msgs::msg::Image>("camera/image", 10);
//   auto img = std::make_unique<sensor_msgs::msg::Image>();
//   ... fill ...
//   pub->publish(std::move(img));   // in-process subscribers get this very object
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "mantis_interfaces/serialization.hpp"
#include "mantis_rmw/middleware.hpp"
#include "mantis_runtime/detail/core.hpp"
#include "mantis_runtime/detail/intra_process.hpp"
#include "mantis_runtime/qos.hpp"

namespace mantis {

struct PublisherOptions {
  /// Endpoint USER_DATA (e.g. a type hash "typehash=RIHS01_...;").
  std::string user_data;
  /// Pack small messages bound for other processes into shared datagrams:
  /// much higher throughput for streams of small messages, at some latency.
  /// A queued message leaves when its datagram is full, on flush(), or within
  /// about batch_flush_period (rmw::WriterOptions::batch_writes has the
  /// details; Cyclone DDS only). In-process subscriptions are not affected.
  bool batch_writes = false;
  std::chrono::nanoseconds batch_flush_period = std::chrono::milliseconds(1);
};

/// The type-independent part of a publisher: the DDS writer, graph
/// registration and counters.
class PublisherBase {
 public:
  PublisherBase(std::shared_ptr<detail::NodeBase> node, const std::string& topic,
                const mantis_interfaces::TypeInfo& type, const QoS& qos,
                const PublisherOptions& options);
  virtual ~PublisherBase();
  PublisherBase(const PublisherBase&) = delete;
  PublisherBase& operator=(const PublisherBase&) = delete;

  /// Fully qualified ROS topic name, e.g. "/camera/image".
  const std::string& get_topic_name() const { return topic_; }
  const QosProfile& get_qos() const { return qos_; }
  const mantis_interfaces::TypeInfo& type_info() const { return *type_; }
  rmw::Gid get_gid() const { return writer_->gid(); }

  /// Matched subscriptions: DDS readers (other processes, generic and non-IPC
  /// subscriptions here) plus intra-process subscriptions.
  std::size_t get_subscription_count() const;
  std::size_t get_intra_process_subscription_count() const;
  /// Waits until at least `count` subscriptions are matched; false on timeout.
  bool wait_for_matched(std::size_t count, std::chrono::nanoseconds timeout) const;

  /// How many messages were serialised (at most one per publish).
  std::uint64_t serialization_count() const { return serializations_.load(); }
  /// How many times a message was handed to an intra-process subscription.
  std::uint64_t intra_process_deliveries() const { return ipc_deliveries_.load(); }
  /// publish() calls whose DDS write failed (e.g. reliable history full: "timeout").
  std::uint64_t write_failures() const { return write_failures_.load(); }

  /// Publishes already-serialised CDR bytes (header included) to DDS only.
  void publish_serialized(const std::uint8_t* data, std::size_t size);

  /// Sends what a batching publisher (PublisherOptions::batch_writes) has
  /// queued now, e.g. at the end of a burst.
  void flush() { writer_->flush(); }

 protected:
  /// True when the message must be serialised and written to DDS.
  bool dds_needed() const { return transient_local_ || writer_->matched_readers() > 0; }
  void write_bytes(const std::vector<std::uint8_t>& bytes);

  std::shared_ptr<detail::NodeBase> node_;
  std::string topic_;
  const mantis_interfaces::TypeInfo* type_;
  QosProfile qos_;
  bool transient_local_;
  std::unique_ptr<rmw::Writer> writer_;
  std::shared_ptr<detail::IpcTopic> ipc_topic_;
  std::mutex buffer_mutex_;
  std::vector<std::uint8_t> buffer_;
  std::atomic<std::uint64_t> serializations_{0};
  std::shared_ptr<std::atomic<std::uint64_t>> node_serializations_;  // the node's, for topic_
  std::atomic<std::uint64_t> ipc_deliveries_{0};
  std::atomic<std::uint64_t> write_failures_{0};
};

namespace detail {
/// Subscription side of intra-process delivery for messages of type T.
template <class T>
class IpcSubscription : public IpcSubscriptionBase {
 public:
  using IpcSubscriptionBase::IpcSubscriptionBase;
  virtual void push_shared(std::shared_ptr<const T> msg, const MessageInfo& info) = 0;
  virtual void push_unique(std::unique_ptr<T> msg, const MessageInfo& info) = 0;
};
}  // namespace detail

template <class T>
class Publisher : public PublisherBase, public detail::IpcPublisherBase {
 public:
  using SharedPtr = std::shared_ptr<Publisher<T>>;

  Publisher(std::shared_ptr<detail::NodeBase> node, const std::string& topic, const QoS& qos,
            const PublisherOptions& options)
      : PublisherBase(std::move(node), topic, mantis_interfaces::type_info<T>(), qos, options) {
    if (transient_local_) ipc_topic_->add_publisher(this);
  }
  ~Publisher() override {
    if (transient_local_) ipc_topic_->remove_publisher(this);
  }

  /// Copies into in-process subscriptions only when there are any;
  /// serialises straight from `msg` when DDS needs it.
  void publish(const T& msg) {
    if (has_ipc_subscriptions() || transient_local_) {
      publish(std::make_unique<T>(msg));
      return;
    }
    if (dds_needed()) serialize_and_write(msg);
  }

  /// Zero-copy: read-only subscriptions get this object; owning ones copies
  /// (the last one the original when no one shares it).
  void publish(std::unique_ptr<T> msg) {
    std::vector<std::shared_ptr<detail::IpcSubscriptionBase>> subs;
    ipc_topic_->subscriptions(type_, qos_, subs);
    const bool dds = dds_needed();
    std::size_t owning = 0;
    for (const auto& s : subs) owning += s->ipc_owning() ? 1 : 0;
    const std::size_t shared = subs.size() - owning;
    const MessageInfo info = make_info();
    if (shared == 0 && !transient_local_) {
      // Only owning subscribers: serialise first (the last one may modify the original).
      if (dds) serialize_and_write(*msg);
      std::size_t given = 0;
      for (const auto& s : subs) {
        auto* sub = static_cast<detail::IpcSubscription<T>*>(s.get());
        if (++given == owning) {
          sub->push_unique(std::move(msg), info);
        } else {
          sub->push_unique(std::make_unique<T>(*msg), info);
        }
      }
      ipc_deliveries_.fetch_add(subs.size(), std::memory_order_relaxed);
      return;
    }
    std::shared_ptr<const T> sp(std::move(msg));
    deliver_shared(sp, subs, info);
    if (dds) serialize_and_write(*sp);
  }

  /// Zero-copy for read-only subscriptions; owning ones get copies.
  void publish(std::shared_ptr<const T> msg) {
    std::vector<std::shared_ptr<detail::IpcSubscriptionBase>> subs;
    ipc_topic_->subscriptions(type_, qos_, subs);
    deliver_shared(msg, subs, make_info());
    if (dds_needed()) serialize_and_write(*msg);
  }

  // IpcPublisherBase
  void replay_to(detail::IpcSubscriptionBase& sub) override {
    if (sub.ipc_type() != type_) return;
    auto& typed = static_cast<detail::IpcSubscription<T>&>(sub);
    std::lock_guard lock(history_mutex_);
    const MessageInfo info = make_info();
    for (const auto& m : history_) {
      if (sub.ipc_owning()) {
        typed.push_unique(std::make_unique<T>(*m), info);
      } else {
        typed.push_shared(m, info);
      }
      ipc_deliveries_.fetch_add(1, std::memory_order_relaxed);
    }
  }
  const mantis_interfaces::TypeInfo* ipc_type() const override { return type_; }
  const rmw::QosProfile& ipc_qos() const override { return qos_; }

 private:
  bool has_ipc_subscriptions() const { return ipc_topic_->subscription_count() > 0; }

  MessageInfo make_info() const {
    MessageInfo info;
    info.source_timestamp_ns = detail::system_now_ns();
    info.received_timestamp_ns = info.source_timestamp_ns;
    info.publisher_gid = gid_;
    info.from_intra_process = true;
    return info;
  }

  void deliver_shared(const std::shared_ptr<const T>& sp,
                      const std::vector<std::shared_ptr<detail::IpcSubscriptionBase>>& subs,
                      const MessageInfo& info) {
    for (const auto& s : subs) {
      auto* sub = static_cast<detail::IpcSubscription<T>*>(s.get());
      if (s->ipc_owning()) {
        sub->push_unique(std::make_unique<T>(*sp), info);
      } else {
        sub->push_shared(sp, info);
      }
    }
    ipc_deliveries_.fetch_add(subs.size(), std::memory_order_relaxed);
    if (transient_local_) {
      std::lock_guard lock(history_mutex_);
      history_.push_back(sp);
      const std::size_t depth = qos_.history == History::keep_last
                                    ? static_cast<std::size_t>(qos_.depth)
                                    : static_cast<std::size_t>(1000);
      while (history_.size() > depth) history_.pop_front();
    }
  }

  // Serialises straight into the middleware's sample buffer (no copy of
  // the bytes before they reach DDS).
  void serialize_and_write(const T& msg) {
    const std::size_t size = mantis_interfaces::serialized_size(msg);
    bool filled = false, serialised = false;
    const rmw::Status st = writer_->write_in_place(size, [&](std::uint8_t* dst) {
      filled = true;
      if (auto s = mantis_interfaces::serialize_into(msg, dst, size); !s.ok()) {
        return rmw::Status::error(s.message());
      }
      serialised = true;
      return rmw::Status::success();
    });
    if (serialised) {
      serializations_.fetch_add(1, std::memory_order_relaxed);
      node_serializations_->fetch_add(1, std::memory_order_relaxed);
    }
    if (st.ok()) return;
    write_failures_.fetch_add(1, std::memory_order_relaxed);
    if (filled && !serialised) {
      MANTIS_ERROR_THROTTLE(node_->logger(), 1000, "publisher on {}: cannot serialise {}: {}",
                            topic_, type_->ros_name, st.message());
    } else {
      MANTIS_WARN_THROTTLE(node_->logger(), 1000, "publisher on {}: DDS write failed: {}", topic_,
                           st.message());
    }
  }

  rmw::Gid gid_ = writer_->gid();
  std::mutex history_mutex_;
  std::deque<std::shared_ptr<const T>> history_;
};

}  // namespace mantis
