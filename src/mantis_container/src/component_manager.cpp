// Copyright 2026 Mantis developers. Apache-2.0.
#include "mantis_container/component_manager.hpp"

#include <dlfcn.h>
#include <yaml-cpp/yaml.h>

#include <chrono>
#include <map>
#include <mutex>

#include "composition_interfaces/srv/list_nodes.hpp"
#include "composition_interfaces/srv/load_node.hpp"
#include "composition_interfaces/srv/unload_node.hpp"
#include "diagnostic_msgs/msg/diagnostic_array.hpp"
#include "mantis_container/launch_parser.hpp"
#include "mantis_runtime/logging.hpp"
#include "mantis_runtime/parameter_yaml.hpp"

namespace mantis::components
{
namespace
{

struct FactoryTable
{
  std::mutex mutex;
  std::map<std::string, Factory> factories;
};

FactoryTable & table()
{
  static FactoryTable t;
  return t;
}

}  // namespace

bool register_factory(const std::string & class_name, Factory factory)
{
  FactoryTable & t = table();
  std::lock_guard<std::mutex> lock(t.mutex);
  t.factories[class_name] = std::move(factory);
  return true;
}

const Factory * find_factory(const std::string & class_name)
{
  FactoryTable & t = table();
  std::lock_guard<std::mutex> lock(t.mutex);
  auto it = t.factories.find(class_name);
  return it == t.factories.end() ? nullptr : &it->second;
}

std::vector<std::string> registered_classes()
{
  FactoryTable & t = table();
  std::lock_guard<std::mutex> lock(t.mutex);
  std::vector<std::string> out;
  for (const auto & [name, f] : t.factories) {out.push_back(name);}
  return out;
}

std::string find_component_library(const std::string & package, const std::string & plugin,
  std::string & error)
{
  const auto index = launch::component_index(package, launch::default_prefixes());
  auto it = index.find(plugin);
  if (it != index.end()) {return it->second;}
  std::string known;
  for (const auto & [cls, lib] : index) {known += (known.empty() ? "" : ", ") + cls;}
  error = "plugin '" + plugin + "' is not registered by package '" + package + "' (" +
    (known.empty() ? "no component index entry for the package; is it built and sourced?" :
    "it registers: " + known) + ")";
  return {};
}

ComponentManager::ComponentManager(std::shared_ptr<Node> node, std::shared_ptr<Executor> executor,
  bool isolated)
: node_(std::move(node)), executor_(std::move(executor)), isolated_(isolated)
{
  using composition_interfaces::srv::ListNodes;
  using composition_interfaces::srv::LoadNode;
  using composition_interfaces::srv::UnloadNode;
  entities_.push_back(node_->create_service<LoadNode>("~/_container/load_node",
    [this](const std::shared_ptr<LoadNode::Request> & req, std::shared_ptr<LoadNode::Response> & res) {
      LoadRequest r;
      r.package = req->package_name;
      r.plugin = req->plugin_name;
      r.node_name = req->node_name;
      r.node_namespace = req->node_namespace;
      r.remap_rules = req->remap_rules;
      for (const auto & p : req->parameters) {r.parameters.push_back(Parameter::from_msg(p));}
      for (const auto & e : req->extra_arguments) {
        if (e.name == "use_intra_process_comms") {
          const ParameterValue v = ParameterValue::from_msg(e.value);
          r.use_intra_process_comms = v.type() == ParameterType::kBool ? v.get<bool>() :
          (v.type() == ParameterType::kString ? v.get<std::string>() == "true" : true);
        }
      }
      const LoadResult out = load(r);
      res->success = out.success;
      res->error_messsage = out.error_message;
      res->full_node_name = out.full_node_name;
      res->unique_id = out.unique_id;
    }));
  entities_.push_back(node_->create_service<UnloadNode>("~/_container/unload_node",
    [this](const std::shared_ptr<UnloadNode::Request> & req,
    std::shared_ptr<UnloadNode::Response> & res) {
      std::string error;
      res->success = unload(req->unique_id, error);
      res->error_message = error;
    }));
  entities_.push_back(node_->create_service<ListNodes>("~/_container/list_nodes",
    [this](const std::shared_ptr<ListNodes::Request> &, std::shared_ptr<ListNodes::Response> & res) {
      for (const auto & [id, name] : list()) {
        res->unique_ids.push_back(id);
        res->full_node_names.push_back(name);
      }
    }));
  auto diagnostics = node_->create_publisher<diagnostic_msgs::msg::DiagnosticArray>("/diagnostics",
      QoS(10));
  entities_.push_back(diagnostics);
  entities_.push_back(node_->create_wall_timer(std::chrono::seconds(1),
    [this, diagnostics]() {
      diagnostic_msgs::msg::DiagnosticArray arr;
      arr.header.stamp.sec = static_cast<int32_t>(
        std::chrono::duration_cast<std::chrono::seconds>(
          std::chrono::system_clock::now().time_since_epoch()).count());
      std::lock_guard<std::mutex> lock(mutex_);
      for (const auto & [id, l] : loaded_) {
        diagnostic_msgs::msg::DiagnosticStatus s;
        const uint64_t n = l.instance.node->callback_exception_count();
        s.level = n == 0 ? diagnostic_msgs::msg::DiagnosticStatus::OK :
        diagnostic_msgs::msg::DiagnosticStatus::WARN;
        s.name = node_->get_fully_qualified_name() + ": " + l.instance.node->get_fully_qualified_name();
        s.message = n == 0 ? "ok" : std::to_string(n) + " callbacks threw";
        s.hardware_id = l.plugin;
        diagnostic_msgs::msg::KeyValue kv;
        kv.key = "callback_exceptions";
        kv.value = std::to_string(n);
        s.values.push_back(kv);
        arr.status.push_back(std::move(s));
      }
      diagnostics->publish(arr);
    }));
}

ComponentManager::~ComponentManager()
{
  std::map<uint64_t, Loaded> all;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    all.swap(loaded_);
  }
  for (auto & [id, l] : all) {
    detach(l);
  }
}

void ComponentManager::detach(Loaded & l)
{
  if (l.own_executor) {
    l.own_executor->cancel();
    if (l.thread.joinable()) {l.thread.join();}
    l.own_executor->remove_node(l.instance.node);
  } else {
    executor_->remove_node(l.instance.node);
  }
}

LoadResult ComponentManager::load(const LoadRequest & r)
{
  LoadResult out;
  const std::string what = "component '" + r.plugin + "' of package '" + r.package + "'";
  std::string library = r.library;
  if (library.empty()) {
    std::string error;
    library = find_component_library(r.package, r.plugin, error);
    if (library.empty()) {
      out.error_message = "cannot load " + what + ": " + error;
      MANTIS_ERROR(node_->get_logger(), "{}", out.error_message);
      return out;
    }
  }
  void * handle = ::dlopen(library.c_str(), RTLD_NOW | RTLD_GLOBAL);
  if (handle == nullptr) {
    out.error_message = "cannot load library '" + library + "' for " + what + ": " + ::dlerror();
    MANTIS_ERROR(node_->get_logger(), "{}", out.error_message);
    return out;
  }
  {
    // Libraries stay open (components' code must outlive them); each dlopen() of an open
    // library only adds a reference, so keep one per library instead of one per load.
    std::lock_guard<std::mutex> lock(mutex_);
    if (!libraries_.insert(handle).second) {::dlclose(handle);}
  }
  const Factory * factory = find_factory(r.plugin);
  if (factory == nullptr) {
    std::string known;
    for (const auto & c : registered_classes()) {known += (known.empty() ? "" : ", ") + c;}
    out.error_message = "library '" + library + "' does not register class '" + r.plugin +
      "' (registered classes: " + (known.empty() ? "none" : known) + ")";
    MANTIS_ERROR(node_->get_logger(), "{}", out.error_message);
    return out;
  }
  std::vector<std::string> args{"--ros-args"};
  if (!r.node_name.empty()) {args.insert(args.end(), {"-r", "__node:=" + r.node_name});}
  if (!r.node_namespace.empty()) {args.insert(args.end(), {"-r", "__ns:=" + r.node_namespace});}
  for (const std::string & rule : r.remap_rules) {args.insert(args.end(), {"-r", rule});}
  for (const std::string & f : r.parameter_files) {args.insert(args.end(), {"--params-file", f});}
  NodeOptions options;
  options.context(node_->get_context())
  .use_global_arguments(false)
  .arguments(args)
  .parameter_overrides(r.parameters)
  .use_intra_process_comms(r.use_intra_process_comms);
  Loaded l;
  try {
    l.instance = (*factory)(options);
  } catch (const std::exception & e) {
    out.error_message = "constructor of '" + r.plugin + "' (library '" + library + "') threw: " +
      e.what();
    MANTIS_ERROR(node_->get_logger(), "{}", out.error_message);
    return out;
  }
  if (!l.instance.node) {
    out.error_message = "component '" + r.plugin + "' did not provide a node";
    return out;
  }
  l.library = library;
  l.plugin = r.plugin;
  out.full_node_name = l.instance.node->get_fully_qualified_name();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    out.unique_id = next_id_++;
    if (isolated_) {
      l.own_executor = std::make_shared<SingleThreadedExecutor>(node_->get_context());
      l.own_executor->add_node(l.instance.node);
      auto exec = l.own_executor;
      l.thread = std::thread([exec] {exec->spin();});
    } else {
      executor_->add_node(l.instance.node);
    }
    loaded_.emplace(out.unique_id, std::move(l));
  }
  out.success = true;
  MANTIS_INFO(node_->get_logger(), "loaded {} as {} (id {})", r.plugin, out.full_node_name,
    out.unique_id);
  return out;
}

bool ComponentManager::unload(uint64_t unique_id, std::string & error)
{
  Loaded l;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = loaded_.find(unique_id);
    if (it == loaded_.end()) {
      error = "no component with unique id " + std::to_string(unique_id);
      return false;
    }
    l = std::move(it->second);
    loaded_.erase(it);
  }
  detach(l);
  const std::string name = l.instance.node->get_fully_qualified_name();
  l.instance.node.reset();
  l.instance.instance.reset();   // destroys the component: its timers and subscriptions stop
  MANTIS_INFO(node_->get_logger(), "unloaded {} (id {})", name, unique_id);
  return true;
}

std::vector<std::pair<uint64_t, std::string>> ComponentManager::list() const
{
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<std::pair<uint64_t, std::string>> out;
  for (const auto & [id, l] : loaded_) {
    out.emplace_back(id, l.instance.node->get_fully_qualified_name());
  }
  return out;
}

uint64_t ComponentManager::callback_exceptions(uint64_t unique_id) const
{
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = loaded_.find(unique_id);
  return it == loaded_.end() ? 0 : it->second.instance.node->callback_exception_count();
}

int ComponentManager::load_from_file(const std::string & path)
{
  YAML::Node list;
  try {
    list = YAML::LoadFile(path);
  } catch (const YAML::Exception & e) {
    MANTIS_ERROR(node_->get_logger(), "cannot read component list {}: {}", path, e.what());
    return 1;
  }
  int failures = 0;
  for (const YAML::Node & c : list) {
    LoadRequest r;
    r.package = c["package"].as<std::string>("");
    r.plugin = c["plugin"].as<std::string>("");
    r.library = c["library"].as<std::string>("");
    r.node_name = c["name"].as<std::string>("");
    r.node_namespace = c["namespace"].as<std::string>("");
    try {
      for (const YAML::Node & p : c["params"]) {
        if (p["from"]) {
          r.parameter_files.push_back(p["from"].as<std::string>());
        } else {
          r.parameters.push_back({p["name"].as<std::string>(),
              parse_parameter_value(p["value"].as<std::string>())});
        }
      }
    } catch (const std::exception & e) {
      MANTIS_ERROR(node_->get_logger(), "{}: bad parameter for {}: {}",
        c["origin"].as<std::string>(""), r.plugin, e.what());
      ++failures;
      continue;
    }
    for (const YAML::Node & m : c["remaps"]) {
      r.remap_rules.push_back(m["from"].as<std::string>() + ":=" + m["to"].as<std::string>());
    }
    if (c["extra_args"] && c["extra_args"]["use_intra_process_comms"]) {
      r.use_intra_process_comms = c["extra_args"]["use_intra_process_comms"].as<std::string>() != "false";
    }
    const LoadResult res = load(r);
    if (!res.success) {
      MANTIS_ERROR(node_->get_logger(), "{}: {}", c["origin"].as<std::string>(""), res.error_message);
      ++failures;
    }
  }
  return failures;
}

}  // namespace mantis::components
