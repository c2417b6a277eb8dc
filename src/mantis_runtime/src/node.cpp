#include "mantis_runtime/node.hpp"

#include <algorithm>
#include <map>
#include <set>
#include <stdexcept>

#include "mantis_runtime/parameter_yaml.hpp"
#include "rcl_interfaces/msg/log.hpp"
#include "rcl_interfaces/msg/parameter_event.hpp"
#include "rcl_interfaces/srv/describe_parameters.hpp"
#include "rcl_interfaces/srv/get_parameter_types.hpp"
#include "rcl_interfaces/srv/get_parameters.hpp"
#include "rcl_interfaces/srv/list_parameters.hpp"
#include "rcl_interfaces/srv/set_parameters.hpp"
#include "rcl_interfaces/srv/set_parameters_atomically.hpp"
#include "rosgraph_msgs/msg/clock.hpp"

namespace mantis {
namespace detail {

class ParameterStore {
 public:
  struct Entry {
    ParameterValue value;
    ParameterDescriptor descriptor;
  };
  std::recursive_mutex mutex;
  std::map<std::string, Entry> params;
  std::map<std::string, ParameterValue> overrides;
  std::vector<std::weak_ptr<Node::OnSetParametersCallback>> callbacks;
};

class NodeExtras {
 public:
  std::shared_ptr<Publisher<rcl_interfaces::msg::Log>> rosout;
  std::shared_ptr<Publisher<rcl_interfaces::msg::ParameterEvent>> events;
  std::vector<std::shared_ptr<ServiceBase>> services;
  std::shared_ptr<SubscriptionBase> clock_sub;
};

namespace {

class RosoutSink : public LogSink {
 public:
  explicit RosoutSink(std::weak_ptr<Publisher<rcl_interfaces::msg::Log>> pub) : pub_(std::move(pub)) {}
  void write(LogSeverity severity, const std::string& logger_name, std::string_view message,
             const char* file, const char* function, int line) override {
    auto pub = pub_.lock();
    if (!pub) return;
    auto msg = std::make_unique<rcl_interfaces::msg::Log>();
    msg->stamp = Time(system_now_ns()).to_msg();
    msg->level = static_cast<std::uint8_t>(severity);
    msg->name = logger_name;
    msg->msg = std::string(message);
    msg->file = file != nullptr ? file : "";
    msg->function = function != nullptr ? function : "";
    msg->line = static_cast<std::uint32_t>(std::max(0, line));
    pub->publish(std::move(msg));
  }

 private:
  std::weak_ptr<Publisher<rcl_interfaces::msg::Log>> pub_;
};

std::string normalize_namespace(std::string ns) {
  if (ns.empty()) return "/";
  if (ns[0] != '/') ns = "/" + ns;
  while (ns.size() > 1 && ns.back() == '/') ns.pop_back();
  return ns;
}

}  // namespace
}  // namespace detail

Node::Node(const std::string& name, const NodeOptions& options) : Node(name, "/", options) {}

Node::Node(const std::string& name, const std::string& ns, const NodeOptions& options)
    : options_(options) {
  init(name, ns);
}

void Node::init(const std::string& name_in, const std::string& ns_in) {
  std::shared_ptr<Context> ctx = options_.context() ? options_.context() : default_context();
  if (!ctx->ok()) {
    throw std::runtime_error("cannot create node '" + name_in + "': the context is shut down (" +
                             ctx->shutdown_reason() + ")");
  }
  std::vector<std::string> la = options_.arguments();
  if (la.empty() || la.front() != "--ros-args") la.insert(la.begin(), "--ros-args");
  const RosArguments local = parse_ros_arguments(la);
  std::vector<RemapRule> rules = local.remaps;
  if (options_.use_global_arguments()) {
    rules.insert(rules.end(), ctx->arguments().remaps.begin(), ctx->arguments().remaps.end());
  }
  std::string name = name_in;
  std::string ns = detail::normalize_namespace(ns_in);
  validate_node_name(name_in);
  bool name_done = false, ns_done = false;
  for (const RemapRule& r : rules) {
    if (!r.node.empty() && r.node != name_in) continue;
    if (r.kind == RemapRule::Kind::node_name && !name_done) {
      name = r.to;
      name_done = true;
    } else if (r.kind == RemapRule::Kind::node_namespace && !ns_done) {
      ns = r.to;
      ns_done = true;
    }
  }
  validate_node_name(name);
  validate_namespace(ns);
  base_ = std::make_shared<detail::NodeBase>(ctx, name, ns, rules, options_.use_intra_process_comms());
  params_ = std::make_unique<detail::ParameterStore>();
  extras_ = std::make_unique<detail::NodeExtras>();

  // Parameter overrides, lowest priority first: files (global, then local), -p, NodeOptions.
  const std::string& fqn = base_->fqn();
  auto add_files = [&](const RosArguments& a) {
    for (const std::string& f : a.params_files) {
      for (Parameter& p : load_parameter_file(f, fqn)) params_->overrides[p.name] = std::move(p.value);
    }
  };
  auto add_params = [&](const RosArguments& a) {
    for (const auto& [k, v] : a.parameters) params_->overrides[k] = parse_parameter_value(v);
  };
  if (options_.use_global_arguments()) add_files(ctx->arguments());
  add_files(local);
  if (options_.use_global_arguments()) add_params(ctx->arguments());
  add_params(local);
  for (const Parameter& p : options_.parameter_overrides()) params_->overrides[p.name] = p.value;

  if (options_.enable_rosout()) {
    extras_->rosout = create_publisher<rcl_interfaces::msg::Log>("/rosout", RosoutQoS());
    base_->set_logger(Logger(base_->logger().get_name(),
                             std::make_shared<detail::RosoutSink>(extras_->rosout)));
  }
  if (options_.start_parameter_event_publisher()) {
    extras_->events = create_publisher<rcl_interfaces::msg::ParameterEvent>("/parameter_events",
                                                                            ParameterEventsQoS());
  }

  ParameterDescriptor sim;
  sim.description = "Follow the simulation time published on /clock";
  declare_parameter("use_sim_time", ParameterValue(false), sim);
  if (get_parameter("use_sim_time").value.get<bool>()) set_use_sim_time(true);
  if (options_.automatically_declare_parameters_from_overrides()) {
    std::vector<std::pair<std::string, ParameterValue>> pending(params_->overrides.begin(),
                                                            params_->overrides.end());
    for (const auto& [k, v] : pending) {
      if (!has_parameter(k)) declare_parameter(k, v);
    }
  }

  if (options_.start_parameter_services()) {
    using namespace rcl_interfaces::srv;
    auto& s = extras_->services;
    s.push_back(create_service<DescribeParameters>(
        "~/describe_parameters",
        [this](const DescribeParameters::Request& req, DescribeParameters::Response& res) {
          for (const auto& d : describe_parameters(req.names)) res.descriptors.push_back(d.to_msg());
        }));
    s.push_back(create_service<GetParameters>(
        "~/get_parameters", [this](const GetParameters::Request& req, GetParameters::Response& res) {
          for (const std::string& n : req.names) {
            res.values.push_back(has_parameter(n) ? get_parameter(n).value.to_msg()
                                                  : ParameterValue().to_msg());
          }
        }));
    s.push_back(create_service<GetParameterTypes>(
        "~/get_parameter_types",
        [this](const GetParameterTypes::Request& req, GetParameterTypes::Response& res) {
          for (ParameterType t : get_parameter_types(req.names)) {
            res.types.push_back(static_cast<std::uint8_t>(t));
          }
        }));
    s.push_back(create_service<ListParameters>(
        "~/list_parameters",
        [this](const ListParameters::Request& req, ListParameters::Response& res) {
          res.result.names = list_parameters(req.prefixes, req.depth);
          std::set<std::string> prefixes;
          for (const std::string& n : res.result.names) {
            if (auto dot = n.rfind('.'); dot != std::string::npos) prefixes.insert(n.substr(0, dot));
          }
          res.result.prefixes.assign(prefixes.begin(), prefixes.end());
        }));
    s.push_back(create_service<SetParameters>(
        "~/set_parameters", [this](const SetParameters::Request& req, SetParameters::Response& res) {
          std::vector<Parameter> ps;
          for (const auto& m : req.parameters) ps.push_back(Parameter::from_msg(m));
          for (const SetParametersResult& r : set_parameters(ps)) {
            rcl_interfaces::msg::SetParametersResult m;
            m.successful = r.successful;
            m.reason = r.reason;
            res.results.push_back(std::move(m));
          }
        }));
    s.push_back(create_service<SetParametersAtomically>(
        "~/set_parameters_atomically",
        [this](const SetParametersAtomically::Request& req, SetParametersAtomically::Response& res) {
          std::vector<Parameter> ps;
          for (const auto& m : req.parameters) ps.push_back(Parameter::from_msg(m));
          const SetParametersResult r = set_parameters_atomically(ps);
          res.result.successful = r.successful;
          res.result.reason = r.reason;
        }));
  }
}

Node::~Node() {
  base_->close();
  base_->wait_idle();
  base_->set_logger(Logger(base_->logger().get_name()));
  extras_.reset();
}

void Node::set_use_sim_time(bool on) {
  base_->clock->set_ros_time_override_active(on);
  if (on && !extras_->clock_sub) {
    std::weak_ptr<detail::NodeBase> weak = base_;
    extras_->clock_sub = create_subscription<rosgraph_msgs::msg::Clock>(
        "/clock", ClockQoS(), [weak](std::shared_ptr<const rosgraph_msgs::msg::Clock> m) {
          if (auto b = weak.lock()) {
            b->clock->set_ros_time_override(Time(m->clock).nanoseconds());
            b->notify();
          }
        });
  } else if (!on) {
    extras_->clock_sub.reset();
  }
  base_->notify();  // timers re-plan on the new time base
}

void Node::finish_subscription(const std::shared_ptr<SubscriptionBase>& sub,
                               detail::IpcSubscriptionBase* ipc_part, bool ipc) {
  base_->add_executable(sub);
  if (ipc) {
    std::shared_ptr<detail::IpcSubscriptionBase> alias(sub, ipc_part);
    base_->context().intra_process().topic(sub->get_topic_name())->add_subscription(alias);
  }
}

std::shared_ptr<GenericPublisher> Node::create_generic_publisher(const std::string& topic,
                                                                 const std::string& type_name,
                                                                 const QoS& qos) {
  return std::make_shared<GenericPublisher>(base_, topic, type_name, qos);
}

std::shared_ptr<GenericSubscription> Node::create_generic_subscription(
    const std::string& topic, const std::string& type_name, const QoS& qos,
    GenericSubscription::Callback callback, const SubscriptionOptions& options) {
  auto sub = std::make_shared<GenericSubscription>(base_, topic, type_name, qos, std::move(callback),
                                                   options);
  base_->add_executable(sub);
  return sub;
}

std::shared_ptr<TimerBase> Node::make_timer(std::chrono::nanoseconds period,
                                            TimerBase::Callback callback,
                                            std::shared_ptr<CallbackGroup> group, bool ros_clock) {
  auto t = std::make_shared<TimerBase>(base_, base_->group_or_default(std::move(group)), period,
                                       std::move(callback), ros_clock ? base_->clock : nullptr);
  base_->add_executable(t);
  return t;
}

std::shared_ptr<CallbackGroup> Node::create_callback_group(CallbackGroupType type) {
  return std::make_shared<CallbackGroup>(type);
}

// ------------------------------------------------------------------ parameters

namespace {
rcl_interfaces::msg::ParameterEvent make_event(const std::string& fqn) {
  rcl_interfaces::msg::ParameterEvent e;
  e.stamp = Time(detail::system_now_ns()).to_msg();
  e.node = fqn;
  return e;
}
}  // namespace

const ParameterValue& Node::declare_parameter(const std::string& name,
                                              const ParameterValue& default_value,
                                              const ParameterDescriptor& descriptor,
                                              bool ignore_override) {
  const std::string who = "node '" + get_fully_qualified_name() + "': ";
  if (name.empty()) throw std::invalid_argument(who + "parameter name must not be empty");
  std::lock_guard lock(params_->mutex);
  if (params_->params.count(name) != 0) {
    throw std::invalid_argument(who + "parameter '" + name + "' has already been declared");
  }
  ParameterDescriptor d = descriptor;
  d.name = name;
  if (d.type == ParameterType::kNotSet && !d.dynamic_typing) d.type = default_value.type();
  ParameterValue value = default_value;
  bool from_override = false;
  if (!ignore_override) {
    if (auto it = params_->overrides.find(name); it != params_->overrides.end()) {
      value = it->second;
      from_override = true;
      // YAML "1" for a double parameter: accept the integer as a double.
      if (d.type == ParameterType::kDouble && value.type() == ParameterType::kInteger) {
        value = ParameterValue(static_cast<double>(value.get<std::int64_t>()));
      }
    }
  }
  if (std::string err = check_parameter_value(d, value); !err.empty()) {
    throw std::invalid_argument(who + err + (from_override ? " (from an override)" : ""));
  }
  for (const auto& w : params_->callbacks) {
    if (auto cb = w.lock()) {
      const SetParametersResult r = (*cb)({Parameter{name, value}});
      if (!r.successful) {
        throw std::invalid_argument(who + "parameter '" + name + "' rejected: " + r.reason);
      }
    }
  }
  auto& entry = params_->params[name];
  entry.value = value;
  entry.descriptor = d;
  if (extras_ && extras_->events) {
    auto e = make_event(get_fully_qualified_name());
    e.new_parameters.push_back(Parameter{name, value}.to_msg());
    extras_->events->publish(e);
  }
  return entry.value;
}

const ParameterValue& Node::declare_parameter(const std::string& name, ParameterType type,
                                              const ParameterDescriptor& descriptor) {
  {
    std::lock_guard lock(params_->mutex);
    if (params_->overrides.count(name) == 0) {
      throw std::invalid_argument("node '" + get_fully_qualified_name() + "': parameter '" + name +
                                  "' of type " + std::string(to_string(type)) +
                                  " has no default and no override was given");
    }
  }
  ParameterDescriptor d = descriptor;
  d.type = type;
  ParameterValue unset_value;
  return declare_parameter(name, unset_value, d, false);
}

void Node::undeclare_parameter(const std::string& name) {
  std::lock_guard lock(params_->mutex);
  auto it = params_->params.find(name);
  if (it == params_->params.end()) {
    throw std::out_of_range("node '" + get_fully_qualified_name() + "': parameter '" + name +
                            "' is not declared");
  }
  if (it->second.descriptor.read_only) {
    throw std::invalid_argument("node '" + get_fully_qualified_name() + "': parameter '" + name +
                                "' is read-only");
  }
  Parameter old{name, it->second.value};
  params_->params.erase(it);
  if (extras_ && extras_->events) {
    auto e = make_event(get_fully_qualified_name());
    e.deleted_parameters.push_back(old.to_msg());
    extras_->events->publish(e);
  }
}

bool Node::has_parameter(const std::string& name) const {
  std::lock_guard lock(params_->mutex);
  return params_->params.count(name) != 0;
}

Parameter Node::get_parameter(const std::string& name) const {
  std::lock_guard lock(params_->mutex);
  auto it = params_->params.find(name);
  if (it == params_->params.end()) {
    throw std::out_of_range("node '" + get_fully_qualified_name() + "': parameter '" + name +
                            "' is not declared");
  }
  return Parameter{name, it->second.value};
}

std::vector<Parameter> Node::get_parameters(const std::vector<std::string>& names) const {
  std::vector<Parameter> out;
  for (const auto& n : names) out.push_back(get_parameter(n));
  return out;
}

SetParametersResult Node::set_parameter(const Parameter& p) {
  return set_parameters_atomically({p});
}

std::vector<SetParametersResult> Node::set_parameters(const std::vector<Parameter>& ps) {
  std::vector<SetParametersResult> out;
  for (const Parameter& p : ps) out.push_back(set_parameters_atomically({p}));
  return out;
}

SetParametersResult Node::set_parameters_atomically(const std::vector<Parameter>& ps) {
  std::lock_guard lock(params_->mutex);
  std::vector<Parameter> to_set;
  std::vector<bool> is_new;
  for (Parameter p : ps) {
    auto it = params_->params.find(p.name);
    if (it == params_->params.end()) {
      if (!options_.allow_undeclared_parameters()) {
        return {false, "parameter '" + p.name + "' is not declared"};
      }
      is_new.push_back(true);
    } else {
      const ParameterDescriptor& d = it->second.descriptor;
      if (d.read_only) return {false, "parameter '" + p.name + "' is read-only"};
      if (d.type == ParameterType::kDouble && p.value.type() == ParameterType::kInteger) {
        p.value = ParameterValue(static_cast<double>(p.value.get<std::int64_t>()));
      }
      if (std::string err = check_parameter_value(d, p.value); !err.empty()) return {false, err};
      is_new.push_back(false);
    }
    to_set.push_back(std::move(p));
  }
  for (const auto& w : params_->callbacks) {
    if (auto cb = w.lock()) {
      SetParametersResult r = (*cb)(to_set);
      if (!r.successful) return r;
    }
  }
  auto e = make_event(get_fully_qualified_name());
  for (std::size_t i = 0; i < to_set.size(); ++i) {
    const Parameter& p = to_set[i];
    auto& entry = params_->params[p.name];
    if (is_new[i]) {
      entry.descriptor.name = p.name;
      entry.descriptor.dynamic_typing = true;
      entry.descriptor.type = p.value.type();
      e.new_parameters.push_back(p.to_msg());
    } else {
      e.changed_parameters.push_back(p.to_msg());
    }
    entry.value = p.value;
    if (p.name == "use_sim_time" && p.value.type() == ParameterType::kBool) {
      set_use_sim_time(p.value.get<bool>());
    }
  }
  if (extras_ && extras_->events) extras_->events->publish(e);
  return {true, {}};
}

Node::OnSetParametersCallbackHandle Node::add_on_set_parameters_callback(OnSetParametersCallback cb) {
  auto handle = std::make_shared<OnSetParametersCallback>(std::move(cb));
  std::lock_guard lock(params_->mutex);
  params_->callbacks.insert(params_->callbacks.begin(), handle);  // newest first, as rclcpp
  return handle;
}

void Node::remove_on_set_parameters_callback(const OnSetParametersCallbackHandle& handle) {
  std::lock_guard lock(params_->mutex);
  std::erase_if(params_->callbacks, [&](const std::weak_ptr<OnSetParametersCallback>& w) {
    auto s = w.lock();
    return !s || s == handle;
  });
}

std::vector<std::string> Node::list_parameters(const std::vector<std::string>& prefixes,
                                               std::uint64_t depth) const {
  std::lock_guard lock(params_->mutex);
  std::vector<std::string> out;
  auto dots = [](std::string_view s) {
    return static_cast<std::uint64_t>(std::count(s.begin(), s.end(), '.'));
  };
  for (const auto& [name, entry] : params_->params) {
    if (prefixes.empty()) {
      if (depth == 0 || dots(name) < depth) out.push_back(name);
      continue;
    }
    for (const std::string& pre : prefixes) {
      if (name == pre) {
        out.push_back(name);
        break;
      }
      if (name.size() > pre.size() && name.compare(0, pre.size(), pre) == 0 && name[pre.size()] == '.') {
        if (depth == 0 || dots(std::string_view(name).substr(pre.size() + 1)) < depth) {
          out.push_back(name);
        }
        break;
      }
    }
  }
  return out;
}

std::vector<ParameterDescriptor> Node::describe_parameters(const std::vector<std::string>& names) const {
  std::lock_guard lock(params_->mutex);
  std::vector<ParameterDescriptor> out;
  for (const std::string& n : names) {
    auto it = params_->params.find(n);
    if (it != params_->params.end()) {
      out.push_back(it->second.descriptor);
    } else {
      ParameterDescriptor d;
      d.name = n;
      out.push_back(d);
    }
  }
  return out;
}

std::vector<ParameterType> Node::get_parameter_types(const std::vector<std::string>& names) const {
  std::lock_guard lock(params_->mutex);
  std::vector<ParameterType> out;
  for (const std::string& n : names) {
    auto it = params_->params.find(n);
    out.push_back(it != params_->params.end() ? it->second.value.type() : ParameterType::kNotSet);
  }
  return out;
}

// ------------------------------------------------------------------ graph

std::vector<std::string> Node::get_node_names() const {
  std::vector<std::string> out;
  for (const auto& [ns, name] : base_->context().graph().node_names_and_namespaces()) {
    out.push_back(fully_qualified_node_name(ns, name));
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::map<std::string, std::vector<std::string>> Node::get_topic_names_and_types() const {
  return base_->context().graph().names_and_types(false);
}

std::map<std::string, std::vector<std::string>> Node::get_service_names_and_types() const {
  return base_->context().graph().names_and_types(true);
}

std::vector<TopicEndpointInfo> Node::get_publishers_info_by_topic(const std::string& topic) const {
  return base_->context().graph().endpoints(to_dds_topic(base_->resolve(topic, "topic")), true);
}

std::vector<TopicEndpointInfo> Node::get_subscriptions_info_by_topic(const std::string& topic) const {
  return base_->context().graph().endpoints(to_dds_topic(base_->resolve(topic, "topic")), false);
}

std::size_t Node::count_publishers(const std::string& topic) const {
  return base_->context().graph().count(to_dds_topic(base_->resolve(topic, "topic")), true);
}

std::size_t Node::count_subscribers(const std::string& topic) const {
  return base_->context().graph().count(to_dds_topic(base_->resolve(topic, "topic")), false);
}

bool Node::wait_for_graph(const std::function<bool()>& predicate,
                          std::chrono::nanoseconds timeout) const {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  auto& graph = base_->context().graph();
  std::uint64_t seen = graph.version();
  while (!predicate()) {
    const auto now = std::chrono::steady_clock::now();
    if (now >= deadline || !base_->context().ok()) return false;
    seen = graph.wait_for_change(
        seen, std::min<std::chrono::nanoseconds>(deadline - now, std::chrono::milliseconds(50)));
  }
  return true;
}

}  // namespace mantis
