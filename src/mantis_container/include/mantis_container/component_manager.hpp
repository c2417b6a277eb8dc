// Copyright 2026 Mantis developers. Apache-2.0.
#ifndef MANTIS_CONTAINER__COMPONENT_MANAGER_HPP_
#define MANTIS_CONTAINER__COMPONENT_MANAGER_HPP_

/// @file
/// The heart of mantis_container: loads component libraries, constructs components with
/// their options, adds them to an executor (shared, or one per component when isolated),
/// serves the ROS 2 composition services on its own node
///   <manager>/_container/load_node    composition_interfaces/srv/LoadNode
///   <manager>/_container/unload_node  composition_interfaces/srv/UnloadNode
///   <manager>/_container/list_nodes   composition_interfaces/srv/ListNodes
/// and publishes /diagnostics (diagnostic_msgs/DiagnosticArray, 1 Hz) with each component's
/// count of callbacks that threw.

#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "mantis_container/component.hpp"
#include "mantis_runtime/executor.hpp"
#include "mantis_runtime/node.hpp"
#include "mantis_runtime/parameter_value.hpp"

namespace mantis::components
{

struct LoadRequest
{
  std::string package;
  std::string plugin;
  std::string library;                 ///< '' = look up in the component index by package
  std::string node_name;
  std::string node_namespace;
  std::vector<std::string> remap_rules;    ///< "from:=to"
  std::vector<Parameter> parameters;
  std::vector<std::string> parameter_files;
  bool use_intra_process_comms = true;
};

struct LoadResult
{
  bool success = false;
  std::string error_message;
  std::string full_node_name;
  uint64_t unique_id = 0;
};

class ComponentManager
{
public:
  /// `executor` runs the manager's node and (unless isolated) every component.
  ComponentManager(std::shared_ptr<Node> node, std::shared_ptr<Executor> executor, bool isolated);
  ~ComponentManager();

  /// Never throws: failures (missing library or class, throwing constructor, bad
  /// parameters) come back as success=false with a message naming library and class.
  LoadResult load(const LoadRequest & request);
  /// False with a message for an unknown id.
  bool unload(uint64_t unique_id, std::string & error);
  std::vector<std::pair<uint64_t, std::string>> list() const;
  /// Callbacks of component `unique_id` that threw (0 if unknown).
  uint64_t callback_exceptions(uint64_t unique_id) const;

  /// Loads the YAML list written by `mantis launch` (--load-components FILE); returns the
  /// number of failures (each logged).
  int load_from_file(const std::string & path);

private:
  struct Loaded
  {
    NodeInstance instance;
    std::string library;
    std::string plugin;
    std::shared_ptr<Executor> own_executor;   // isolated mode
    std::thread thread;
  };

  /// Stops the component's callbacks: removes it from its executor (joining an isolated one).
  void detach(Loaded & loaded);

  std::shared_ptr<Node> node_;
  std::shared_ptr<Executor> executor_;
  bool isolated_;
  mutable std::mutex mutex_;
  std::map<uint64_t, Loaded> loaded_;
  uint64_t next_id_ = 1;
  std::set<void *> libraries_;   // one reference each, kept: components' code outlives them
  std::vector<std::shared_ptr<void>> entities_;   // services, timer, publisher
};

/// Library file for `plugin` of `package` from the component index (prefixes as in launch).
std::string find_component_library(const std::string & package, const std::string & plugin,
  std::string & error);

}  // namespace mantis::components

#endif  // MANTIS_CONTAINER__COMPONENT_MANAGER_HPP_
