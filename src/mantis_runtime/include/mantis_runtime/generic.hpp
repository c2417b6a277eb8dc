// Publishers and subscriptions of serialised messages, known only by type
// name (tools, bag recorder and player).
#pragma once

#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <string>

#include "mantis_rmw/middleware.hpp"
#include "mantis_runtime/detail/core.hpp"
#include "mantis_runtime/message_info.hpp"
#include "mantis_runtime/publisher.hpp"
#include "mantis_runtime/qos.hpp"
#include "mantis_runtime/subscription.hpp"

namespace mantis {

/// Publishes CDR bytes (encapsulation header included) of type `type_name`
/// ("sensor_msgs/msg/Image"). In-process typed subscriptions get them
/// deserialised; DDS gets them when readers are matched.
class GenericPublisher {
 public:
  GenericPublisher(std::shared_ptr<detail::NodeBase> node, const std::string& topic,
                   const std::string& type_name, const QoS& qos);
  ~GenericPublisher();

  void publish(const SerializedMessage& msg) { publish(msg.data.data(), msg.data.size()); }
  void publish(const std::uint8_t* data, std::size_t size);

  const std::string& get_topic_name() const { return topic_; }
  const std::string& get_type_name() const { return type_name_; }
  std::size_t get_subscription_count() const;
  bool wait_for_matched(std::size_t count, std::chrono::nanoseconds timeout) const;
  rmw::Gid get_gid() const { return writer_->gid(); }

 private:
  std::shared_ptr<detail::NodeBase> node_;
  std::string topic_;
  std::string type_name_;
  const mantis_interfaces::TypeInfo* type_;
  QosProfile qos_;
  std::unique_ptr<rmw::Writer> writer_;
  std::shared_ptr<detail::IpcTopic> ipc_topic_;
};

/// Receives every sample of the topic as bytes, from this process too.
class GenericSubscription : public detail::Executable {
 public:
  using Callback = std::function<void(std::shared_ptr<const SerializedMessage>)>;
  GenericSubscription(std::shared_ptr<detail::NodeBase> node, const std::string& topic,
                      const std::string& type_name, const QoS& qos, Callback callback,
                      const SubscriptionOptions& options);
  ~GenericSubscription() override;

  const std::string& get_topic_name() const { return topic_; }
  const std::string& get_type_name() const { return type_name_; }
  std::size_t get_publisher_count() const;
  bool wait_for_matched(std::size_t count, std::chrono::nanoseconds timeout) const;
  std::uint64_t received_count() const { return received_.load(); }

  bool try_claim() override;
  void execute() override;

 private:
  std::string topic_;
  std::string type_name_;
  std::unique_ptr<rmw::Reader> reader_;
  Callback callback_;
  std::atomic<bool> ready_{true};
  std::atomic<std::uint64_t> received_{0};
};

}  // namespace mantis
