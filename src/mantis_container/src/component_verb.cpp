// Copyright 2026 Mantis developers. Apache-2.0.
// `mantis component list | load | unload | types`, after ros2 component: talks to running
// containers through their composition services.
#include <CLI/CLI.hpp>

#include <chrono>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "composition_interfaces/srv/list_nodes.hpp"
#include "composition_interfaces/srv/load_node.hpp"
#include "composition_interfaces/srv/unload_node.hpp"
#include "mantis_container/launch_parser.hpp"
#include "mantis_runtime/context.hpp"
#include "mantis_runtime/executor.hpp"
#include "mantis_runtime/node.hpp"
#include "mantis_runtime/parameter_yaml.hpp"

namespace
{

using composition_interfaces::srv::ListNodes;
using composition_interfaces::srv::LoadNode;
using composition_interfaces::srv::UnloadNode;
constexpr const char * kSuffix = "/_container/list_nodes";

// Containers: nodes serving <name>/_container/list_nodes. Waits `settle` for discovery, then,
// while none is seen, up to `patience` more (discovery is slow on a loaded machine).
std::vector<std::string> containers(mantis::Node & node, std::chrono::milliseconds settle,
  std::chrono::milliseconds patience)
{
  std::this_thread::sleep_for(settle);
  const auto deadline = std::chrono::steady_clock::now() + patience;
  for (;;) {
    std::vector<std::string> out;
    for (const auto & [service, types] : node.get_service_names_and_types()) {
      const std::string suffix = kSuffix;
      if (service.size() > suffix.size() &&
        service.compare(service.size() - suffix.size(), suffix.size(), suffix) == 0)
      {
        out.push_back(service.substr(0, service.size() - suffix.size()));
      }
    }
    if (!out.empty() || std::chrono::steady_clock::now() >= deadline) {return out;}
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
}

template<class S>
std::shared_ptr<typename S::Response> call(mantis::Node & node, mantis::Executor & exec,
  const std::string & service, const typename S::Request & req, double timeout_s)
{
  auto client = node.create_client<S>(service);
  const auto timeout = std::chrono::duration_cast<std::chrono::nanoseconds>(
    std::chrono::duration<double>(timeout_s));
  if (!client->wait_for_service(timeout)) {
    throw std::runtime_error("service " + service + " not available (is the container running?)");
  }
  auto future = client->async_send_request(req);
  if (exec.spin_until_future_complete(future, timeout) != mantis::FutureReturnCode::SUCCESS) {
    throw std::runtime_error("no answer from " + service + " within " +
            std::to_string(timeout_s) + " s");
  }
  return future.get();
}

}  // namespace

int main(int argc, char ** argv)
{
  CLI::App app{"Inspect and change the components of running containers (as ros2 component)."};
  app.require_subcommand(1);
  double timeout = 10.0;
  app.add_option("--timeout", timeout, "seconds to wait for a container: to discover one (list) and for its answer")->default_val(10.0);
  auto * list = app.add_subcommand("list", "List containers and their components");
  std::string only;
  list->add_option("container", only, "only this container (e.g. /perception)");
  auto * types = app.add_subcommand("types", "List component types per package (component index)");
  auto * load = app.add_subcommand("load", "Load a component into a container");
  std::string container, package, plugin, node_name, node_ns;
  std::vector<std::string> params, remaps;
  bool no_ipc = false;
  load->add_option("container", container, "container node, e.g. /perception")->required();
  load->add_option("package", package, "package of the component")->required();
  load->add_option("plugin", plugin, "class name, e.g. mantis_scanner::ScannerDriver")->required();
  load->add_option("-n,--node-name", node_name, "node name");
  load->add_option("--node-namespace", node_ns, "node namespace");
  load->add_option("-p,--parameter", params, "parameter name:=value (YAML value)");
  load->add_option("-r,--remap-rule", remaps, "remap rule from:=to");
  load->add_flag("--no-intra-process", no_ipc, "load with use_intra_process_comms false");
  auto * unload = app.add_subcommand("unload", "Unload components by id");
  std::vector<uint64_t> ids;
  unload->add_option("container", container, "container node")->required();
  unload->add_option("ids", ids, "unique ids (from list)")->required();
  CLI11_PARSE(app, argc, argv);

  if (*types) {
    std::set<std::string> packages;
    for (const std::string & prefix : mantis::launch::default_prefixes()) {
      std::error_code ec;
      for (const auto & e : std::filesystem::directory_iterator(
          std::filesystem::path(prefix) / "share/ament_index/resource_index/mantis_components", ec))
      {
        packages.insert(e.path().filename().string());
      }
    }
    for (const std::string & p : packages) {
      std::cout << p << "\n";
      for (const auto & [cls, lib] : mantis::launch::component_index(p, mantis::launch::default_prefixes())) {
        std::cout << "  " << cls << "\n";
      }
    }
    return 0;
  }

  try {
    const char * ros_argv[] = {"mantis-component"};
    auto context = mantis::init(1, ros_argv);
    auto node = std::make_shared<mantis::Node>("_mantis_component_cli",
        mantis::NodeOptions().start_parameter_services(false).enable_rosout(false));
    mantis::SingleThreadedExecutor exec(context);
    exec.add_node(node);
    std::thread spinner([&exec] {exec.spin();});
    int rc = 0;
    try {
      if (*list) {
        std::vector<std::string> found = only.empty() ?
          containers(*node, std::chrono::milliseconds(1500),
          std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::duration<double>(timeout))) :
          std::vector<std::string>{only};
        for (const std::string & c : found) {
          std::cout << c << "\n";
          auto res = call<ListNodes>(*node, exec, c + kSuffix, ListNodes::Request{}, timeout);
          for (std::size_t i = 0; i < res->unique_ids.size(); ++i) {
            std::cout << "  " << res->unique_ids[i] << "  " << res->full_node_names[i] << "\n";
          }
        }
      } else if (*load) {
        LoadNode::Request req;
        req.package_name = package;
        req.plugin_name = plugin;
        req.node_name = node_name;
        req.node_namespace = node_ns;
        req.remap_rules = remaps;
        for (const std::string & p : params) {
          const auto pos = p.find(":=");
          if (pos == std::string::npos) {throw std::invalid_argument("parameter '" + p + "' is not name:=value");}
          req.parameters.push_back(mantis::Parameter{p.substr(0, pos),
              mantis::parse_parameter_value(p.substr(pos + 2))}.to_msg());
        }
        rcl_interfaces::msg::Parameter ipc;
        ipc.name = "use_intra_process_comms";
        ipc.value = mantis::ParameterValue(!no_ipc).to_msg();
        req.extra_arguments.push_back(ipc);
        auto res = call<LoadNode>(*node, exec, container + "/_container/load_node", req, timeout);
        if (res->success) {
          std::cout << "Loaded component " << res->unique_id << " into '" << container
                    << "' container node as '" << res->full_node_name << "'\n";
        } else {
          std::cerr << "Failed to load component: " << res->error_messsage << "\n";
          rc = 1;
        }
      } else if (*unload) {
        for (uint64_t id : ids) {
          UnloadNode::Request req;
          req.unique_id = id;
          auto res = call<UnloadNode>(*node, exec, container + "/_container/unload_node", req, timeout);
          if (res->success) {
            std::cout << "Unloaded component " << id << " from '" << container << "' container node\n";
          } else {
            std::cerr << "Failed to unload component " << id << ": " << res->error_message << "\n";
            rc = 1;
          }
        }
      }
    } catch (const std::exception & e) {
      std::cerr << "mantis component: " << e.what() << "\n";
      rc = 1;
    }
    exec.cancel();
    spinner.join();
    exec.remove_node(node);
    return rc;
  } catch (const std::exception & e) {
    std::cerr << "mantis component: " << e.what() << "\n";
    return 1;
  }
}
