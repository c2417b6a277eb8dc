// Copyright 2026 Mantis developers. Apache-2.0.
// mantis_container: a process that hosts components and serves the ROS 2 composition
// services (~/_container/load_node, unload_node, list_nodes), like rclcpp_components'
// component_container (default node name ComponentManager).
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <memory>
#include <string>

#include "mantis_container/component_manager.hpp"
#include "mantis_runtime/context.hpp"
#include "mantis_runtime/executor.hpp"
#include "mantis_runtime/logging.hpp"
#include "mantis_runtime/node.hpp"

namespace
{

void usage()
{
  std::cout <<
    "usage: mantis_container [--multi-threaded [--threads N]] [--isolated]\n"
    "                        [--load-components FILE] [--ros-args ...]\n\n"
    "Hosts composable components in one process and serves the ROS 2 composition services\n"
    "<name>/_container/load_node, unload_node and list_nodes (node name ComponentManager,\n"
    "change it with --ros-args -r __node:=NAME). Components are loaded by those services\n"
    "(mantis component load, ros2 component load) or from FILE, which `mantis launch`\n"
    "writes for node_container entries.\n\n"
    "  --multi-threaded   run callbacks on a thread pool (default: one thread)\n"
    "  --threads N        pool size for --multi-threaded (default: number of cores)\n"
    "  --isolated         one single-threaded executor (and thread) per component\n"
    "  --load-components  YAML list of components to load at start\n";
}

}  // namespace

int main(int argc, char ** argv)
{
  bool multi = false, isolated = false;
  std::size_t threads = 0;
  std::string components_file;
  for (int i = 1; i < argc && std::strcmp(argv[i], "--ros-args") != 0; ++i) {
    const std::string a = argv[i];
    if (a == "--multi-threaded") {
      multi = true;
    } else if (a == "--isolated") {
      isolated = true;
    } else if (a == "--threads" && i + 1 < argc) {
      threads = static_cast<std::size_t>(std::strtoul(argv[++i], nullptr, 10));
    } else if (a == "--load-components" && i + 1 < argc) {
      components_file = argv[++i];
    } else if (a == "-h" || a == "--help") {
      usage();
      return 0;
    } else {
      std::cerr << "mantis_container: unknown option '" << a << "' (see --help)\n";
      return 2;
    }
  }
  try {
    auto context = mantis::init(argc, argv);
    auto node = std::make_shared<mantis::Node>("ComponentManager");
    std::shared_ptr<mantis::Executor> executor;
    if (multi) {
      executor = std::make_shared<mantis::MultiThreadedExecutor>(threads, context);
    } else {
      executor = std::make_shared<mantis::SingleThreadedExecutor>(context);
    }
    executor->add_node(node);
    mantis::components::ComponentManager manager(node, executor, isolated);
    if (!components_file.empty()) {
      const int failures = manager.load_from_file(components_file);
      if (failures > 0) {
        MANTIS_ERROR(node->get_logger(), "{} component(s) from {} failed to load", failures,
          components_file);
      }
    }
    executor->spin();
    executor->remove_node(node);
  } catch (const std::exception & e) {
    std::cerr << "mantis_container: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
