// A node: a named participant of the ROS graph owning publishers,
// subscriptions, timers, services, clients and parameters. All nodes of a
// Context share its DDS participant.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "mantis_runtime/callback_group.hpp"
#include "mantis_runtime/client.hpp"
#include "mantis_runtime/clock.hpp"
#include "mantis_runtime/context.hpp"
#include "mantis_runtime/detail/core.hpp"
#include "mantis_runtime/generic.hpp"
#include "mantis_runtime/graph.hpp"
#include "mantis_runtime/logging.hpp"
#include "mantis_runtime/node_options.hpp"
#include "mantis_runtime/parameter_value.hpp"
#include "mantis_runtime/publisher.hpp"
#include "mantis_runtime/qos.hpp"
#include "mantis_runtime/service.hpp"
#include "mantis_runtime/subscription.hpp"
#include "mantis_runtime/timer.hpp"

namespace mantis {

struct SetParametersResult {
  bool successful = true;
  std::string reason;
};

namespace detail {
class ParameterStore;
class NodeExtras;
}  // namespace detail

class Node {
 public:
  using SharedPtr = std::shared_ptr<Node>;
  using OnSetParametersCallback =
      std::function<SetParametersResult(const std::vector<Parameter>&)>;
  /// Handle returned by add_on_set_parameters_callback.
  using OnSetParametersCallbackHandle = std::shared_ptr<OnSetParametersCallback>;

  /// Throws std::invalid_argument for an invalid name or namespace (after
  /// remapping), a malformed argument, and a parameter override or file value
  /// whose type does not fit; std::runtime_error when the context is shut down.
  explicit Node(const std::string& name, const NodeOptions& options = {});
  Node(const std::string& name, const std::string& ns, const NodeOptions& options = {});
  /// Waits for callbacks of this node running on other threads.
  virtual ~Node();
  Node(const Node&) = delete;
  Node& operator=(const Node&) = delete;

  const std::string& get_name() const { return base_->name(); }
  const std::string& get_namespace() const { return base_->ns(); }
  const std::string& get_fully_qualified_name() const { return base_->fqn(); }
  const Logger& get_logger() const { return base_->logger(); }
  const std::shared_ptr<Context>& get_context() const { return base_->context_ptr(); }
  const NodeOptions& get_node_options() const { return options_; }
  /// Expanded and remapped name, e.g. "~/out" -> "/ns/node/out".
  std::string resolve_topic_name(const std::string& name) const {
    return base_->resolve(name, "topic");
  }

  // ------------------------------------------------------------ pub/sub
  template <class T>
  std::shared_ptr<Publisher<T>> create_publisher(const std::string& topic, const QoS& qos,
                                                 const PublisherOptions& options = {}) {
    return std::make_shared<Publisher<T>>(base_, topic, qos, options);
  }

  template <class T, class F>
  std::shared_ptr<Subscription<T>> create_subscription(const std::string& topic, const QoS& qos,
                                                       F&& callback,
                                                       const SubscriptionOptions& options = {}) {
    const bool ipc = options.use_intra_process_comms.value_or(base_->use_intra_process()) &&
                     qos.profile().history == History::keep_last;
    auto sub = std::make_shared<Subscription<T>>(
        base_, topic, qos, detail::AnySubscriptionCallback<T>::make(std::forward<F>(callback)),
        options, ipc);
    finish_subscription(sub, sub.get(), ipc);
    return sub;
  }

  /// `type_name` in ROS form ("sensor_msgs/msg/Image"); throws std::invalid_argument
  /// when the type is not known to mantis_interfaces.
  std::shared_ptr<GenericPublisher> create_generic_publisher(const std::string& topic,
                                                             const std::string& type_name,
                                                             const QoS& qos);
  std::shared_ptr<GenericSubscription> create_generic_subscription(
      const std::string& topic, const std::string& type_name, const QoS& qos,
      GenericSubscription::Callback callback, const SubscriptionOptions& options = {});

  // ------------------------------------------------------------ timers, clocks
  /// Steady-clock timer.
  template <class Rep, class Period>
  std::shared_ptr<TimerBase> create_wall_timer(std::chrono::duration<Rep, Period> period,
                                               TimerBase::Callback callback,
                                               std::shared_ptr<CallbackGroup> group = nullptr) {
    return make_timer(std::chrono::duration_cast<std::chrono::nanoseconds>(period),
                      std::move(callback), std::move(group), false);
  }
  /// Timer on the node's ROS clock (follows /clock when use_sim_time is true).
  template <class Rep, class Period>
  std::shared_ptr<TimerBase> create_timer(std::chrono::duration<Rep, Period> period,
                                          TimerBase::Callback callback,
                                          std::shared_ptr<CallbackGroup> group = nullptr) {
    return make_timer(std::chrono::duration_cast<std::chrono::nanoseconds>(period),
                      std::move(callback), std::move(group), true);
  }
  /// The node's ROS clock.
  const std::shared_ptr<Clock>& get_clock() const { return base_->clock; }
  Time now() const { return base_->clock->now(); }

  std::shared_ptr<CallbackGroup> create_callback_group(CallbackGroupType type);
  const std::shared_ptr<CallbackGroup>& get_default_callback_group() const {
    return base_->default_group();
  }

  // ------------------------------------------------------------ services
  template <class S, class F>
  std::shared_ptr<Service<S>> create_service(const std::string& name, F&& callback,
                                             const QoS& qos = ServicesQoS(),
                                             std::shared_ptr<CallbackGroup> group = nullptr) {
    auto srv = std::make_shared<Service<S>>(base_, name, Service<S>::wrap(std::forward<F>(callback)),
                                            qos, base_->group_or_default(group));
    base_->add_executable(srv);
    return srv;
  }
  template <class S>
  std::shared_ptr<Client<S>> create_client(const std::string& name, const QoS& qos = ServicesQoS(),
                                           std::shared_ptr<CallbackGroup> group = nullptr) {
    auto c = std::make_shared<Client<S>>(base_, name, qos, base_->group_or_default(group));
    base_->add_executable(c);
    return c;
  }

  // ------------------------------------------------------------ parameters
  /// Declares a parameter whose type is the default's. An override (NodeOptions,
  /// -p, --params-file) replaces the default; one of another type or outside
  /// the descriptor's range throws std::invalid_argument naming node,
  /// parameter, expected and given type. Declaring twice throws std::invalid_argument.
  const ParameterValue& declare_parameter(const std::string& name,
                                          const ParameterValue& default_value,
                                          const ParameterDescriptor& descriptor = {},
                                          bool ignore_override = false);
  template <class T>
    requires(!std::is_array_v<T> && !std::is_same_v<std::decay_t<T>, ParameterValue> &&
             !std::is_pointer_v<T>)
  T declare_parameter(const std::string& name, const T& default_value,
                      const ParameterDescriptor& descriptor = {}) {
    return declare_parameter(name, ParameterValue(default_value), descriptor).template get<T>();
  }
  /// Declares a parameter of `type` without default: an override must give it
  /// (std::invalid_argument otherwise).
  const ParameterValue& declare_parameter(const std::string& name, ParameterType type,
                                          const ParameterDescriptor& descriptor = {});
  void undeclare_parameter(const std::string& name);
  bool has_parameter(const std::string& name) const;
  /// Throws std::out_of_range naming the node and parameter when not declared.
  Parameter get_parameter(const std::string& name) const;
  template <class T>
  bool get_parameter(const std::string& name, T& out) const {
    if (!has_parameter(name)) return false;
    out = get_parameter(name).value.template get<T>();
    return true;
  }
  std::vector<Parameter> get_parameters(const std::vector<std::string>& names) const;
  /// Validates (descriptor, then every on-set callback), stores, publishes
  /// /parameter_events. Each parameter independently.
  SetParametersResult set_parameter(const Parameter& p);
  std::vector<SetParametersResult> set_parameters(const std::vector<Parameter>& ps);
  /// All or nothing.
  SetParametersResult set_parameters_atomically(const std::vector<Parameter>& ps);
  OnSetParametersCallbackHandle add_on_set_parameters_callback(OnSetParametersCallback cb);
  void remove_on_set_parameters_callback(const OnSetParametersCallbackHandle& handle);
  /// Names with one of `prefixes` (all when empty), at most `depth` dots below
  /// the prefix (0: unlimited).
  std::vector<std::string> list_parameters(const std::vector<std::string>& prefixes = {},
                                           std::uint64_t depth = 0) const;
  std::vector<ParameterDescriptor> describe_parameters(const std::vector<std::string>& names) const;
  std::vector<ParameterType> get_parameter_types(const std::vector<std::string>& names) const;

  // ------------------------------------------------------------ graph
  /// Fully qualified names of every node in the domain.
  std::vector<std::string> get_node_names() const;
  std::map<std::string, std::vector<std::string>> get_topic_names_and_types() const;
  std::map<std::string, std::vector<std::string>> get_service_names_and_types() const;
  std::vector<TopicEndpointInfo> get_publishers_info_by_topic(const std::string& topic) const;
  std::vector<TopicEndpointInfo> get_subscriptions_info_by_topic(const std::string& topic) const;
  std::size_t count_publishers(const std::string& topic) const;
  std::size_t count_subscribers(const std::string& topic) const;
  /// Waits until `predicate()` holds, re-checking on graph changes; false on timeout.
  bool wait_for_graph(const std::function<bool()>& predicate, std::chrono::nanoseconds timeout) const;

  // ------------------------------------------------------------ misc
  /// Callbacks of this node that threw (caught by the executor).
  std::uint64_t callback_exception_count() const { return base_->exception_count(); }
  /// Messages serialised by this node's publishers so far, per topic (at most one per publish:
  /// only when a DDS reader, a generic subscription or transient-local durability needs the
  /// bytes; topics never serialised are absent).
  std::map<std::string, std::uint64_t> serialization_counts() const {
    return base_->serialization_counts();
  }
  const std::shared_ptr<detail::NodeBase>& base() const { return base_; }

 private:
  void init(const std::string& name, const std::string& ns);
  /// Follow /clock (subscribing to it) or the system clock.
  void set_use_sim_time(bool on);
  void finish_subscription(const std::shared_ptr<SubscriptionBase>& sub,
                           detail::IpcSubscriptionBase* ipc_part, bool ipc);
  std::shared_ptr<TimerBase> make_timer(std::chrono::nanoseconds period,
                                        TimerBase::Callback callback,
                                        std::shared_ptr<CallbackGroup> group, bool ros_clock);

  NodeOptions options_;
  std::shared_ptr<detail::NodeBase> base_;
  std::unique_ptr<detail::ParameterStore> params_;
  std::unique_ptr<detail::NodeExtras> extras_;
};

}  // namespace mantis
