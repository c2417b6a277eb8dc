// Intra-process manager: hands messages between publishers and subscriptions
// of one Context without serialising them. Not API.
//
// Typed subscriptions of nodes with use_intra_process_comms register here and
// create their DDS reader with ignore_local, so DDS never delivers this
// participant's samples to them; every publisher of the context (typed or
// generic) pushes to them directly, and writes to DDS only when its writer has
// matched readers (remote processes, generic subscriptions, non-IPC nodes).
#pragma once

#include <memory>
#include <mutex>
#include <string>
#include <unordered_map>
#include <vector>

#include "mantis_interfaces/type_info.hpp"
#include "mantis_rmw/qos.hpp"
#include "mantis_runtime/message_info.hpp"

namespace mantis::detail {

class IpcSubscriptionBase {
 public:
  IpcSubscriptionBase(const mantis_interfaces::TypeInfo* type, rmw::QosProfile qos)
      : ipc_type_(type), ipc_qos_(qos) {}
  virtual ~IpcSubscriptionBase() = default;
  const mantis_interfaces::TypeInfo* ipc_type() const { return ipc_type_; }
  const rmw::QosProfile& ipc_qos() const { return ipc_qos_; }
  /// Wants its own (mutable) copy: a unique_ptr callback.
  virtual bool ipc_owning() const = 0;
  /// From a generic (bytes) publisher in this process.
  virtual void push_serialized(std::shared_ptr<const SerializedMessage> msg) = 0;

 private:
  const mantis_interfaces::TypeInfo* ipc_type_;
  rmw::QosProfile ipc_qos_;
};

class IpcPublisherBase {
 public:
  virtual ~IpcPublisherBase() = default;
  /// Transient-local publishers hand their history to a late joiner.
  virtual void replay_to(IpcSubscriptionBase& sub) = 0;
  virtual const mantis_interfaces::TypeInfo* ipc_type() const = 0;
  virtual const rmw::QosProfile& ipc_qos() const = 0;
};

/// True when a publisher with `offered` QoS delivers to a subscription with `requested`.
bool ipc_compatible(const rmw::QosProfile& offered, const rmw::QosProfile& requested);

class IpcTopic {
 public:
  explicit IpcTopic(std::string name) : name_(std::move(name)) {}
  const std::string& name() const { return name_; }

  /// Live subscriptions of type `type` compatible with `qos` (type nullptr: any type).
  void subscriptions(const mantis_interfaces::TypeInfo* type, const rmw::QosProfile& qos,
                     std::vector<std::shared_ptr<IpcSubscriptionBase>>& out) const;
  /// Registers a subscription and replays transient-local history to it.
  void add_subscription(const std::shared_ptr<IpcSubscriptionBase>& sub);
  void remove_subscription(const IpcSubscriptionBase* sub);
  void add_publisher(IpcPublisherBase* pub);
  void remove_publisher(IpcPublisherBase* pub);
  std::size_t subscription_count() const;

 private:
  std::string name_;
  mutable std::mutex mutex_;
  std::vector<std::weak_ptr<IpcSubscriptionBase>> subs_;
  std::vector<IpcPublisherBase*> publishers_;
};

class IntraProcessManager {
 public:
  /// The entry for a fully qualified topic name (created on first use).
  std::shared_ptr<IpcTopic> topic(const std::string& fq_name);

 private:
  std::mutex mutex_;
  std::unordered_map<std::string, std::shared_ptr<IpcTopic>> topics_;
};

}  // namespace mantis::detail
