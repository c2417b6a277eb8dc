// Copyright 2026 Mantis developers. Apache-2.0.
// `mantis node list | info NODE`, after ros2 node (no daemon).
#include <CLI/CLI.hpp>

#include <algorithm>
#include <iostream>
#include <set>
#include <string>

#include "cli_common.hpp"
#include "mantis_runtime/graph.hpp"

namespace
{

using Types = std::map<std::string, std::vector<std::string>>;

void print_section(const std::string & title, const Types & entries)
{
  std::cout << "  " << title << ":\n";
  for (const auto & [name, types] : entries) {
    std::cout << "    " << name << ": ";
    for (std::size_t i = 0; i < types.size(); ++i) {std::cout << (i ? ", " : "") << types[i];}
    std::cout << "\n";
  }
}

bool owned_by(const std::vector<mantis::TopicEndpointInfo> & eps, const std::string & ns,
  const std::string & name)
{
  return std::any_of(eps.begin(), eps.end(), [&](const mantis::TopicEndpointInfo & e) {
             return e.node_namespace == ns && e.node_name == name;
           });
}

}  // namespace

int main(int argc, char ** argv)
{
  CLI::App app{
    "Inspect ROS 2 nodes (ros2 node style). Each call discovers the DDS graph itself "
    "(no daemon), waiting up to --spin-time seconds."};
  app.require_subcommand(1);
  double spin_time = 2.0;
  app.add_option("--spin-time", spin_time, "Seconds to wait for discovery")->capture_default_str();
  auto * list = app.add_subcommand("list", "List the fully qualified names of all nodes");
  auto * info = app.add_subcommand("info",
      "Subscribers, publishers, service servers and clients of a node, with types");
  std::string node_name;
  info->add_option("node", node_name, "Node name, e.g. /camera/driver")->required();
  CLI11_PARSE(app, argc, argv);

  try {
    auto cli = mantis_cli::make_cli_node(argv[0], "node");
    const mantis::Node & self = *cli.node;
    const std::string self_fqn = self.get_fully_qualified_name();
    if (*list) {
      mantis_cli::settle_graph(self, spin_time);
      std::set<std::string> names;
      for (const auto & n : self.get_node_names()) {
        if (n != self_fqn) {names.insert(n);}
      }
      for (const auto & n : names) {std::cout << n << "\n";}
      return 0;
    }

    const std::string fqn = mantis_cli::node_fqn(node_name);
    auto present = [&] {
        const auto all = self.get_node_names();
        return std::find(all.begin(), all.end(), fqn) != all.end();
      };
    mantis_cli::settle_graph(self, spin_time, present);
    if (!present()) {
      std::cerr << "Unable to find node '" << fqn << "'\n";
      return 1;
    }
    const auto slash = fqn.rfind('/');
    const std::string ns = slash == 0 ? "/" : fqn.substr(0, slash);
    const std::string name = fqn.substr(slash + 1);
    auto & graph = cli.context->graph();
    const Types subs = graph.node_names_and_types(ns, name, false, false);
    const Types pubs = graph.node_names_and_types(ns, name, true, false);
    Types servers, clients;
    for (const auto & [service, types] : graph.node_names_and_types(ns, name, false, true)) {
      const std::string rq = "rq" + service + "Request";
      if (owned_by(graph.endpoints(rq, false), ns, name)) {servers[service] = types;}
      if (owned_by(graph.endpoints(rq, true), ns, name)) {clients[service] = types;}
    }
    std::cout << fqn << "\n";
    print_section("Subscribers", subs);
    print_section("Publishers", pubs);
    print_section("Service Servers", servers);
    print_section("Service Clients", clients);
    print_section("Action Servers", {});
    print_section("Action Clients", {});
    return 0;
  } catch (const std::exception & e) {
    std::cerr << "mantis node: " << e.what() << "\n";
    return 1;
  }
}
