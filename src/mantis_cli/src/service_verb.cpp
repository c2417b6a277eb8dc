// Copyright 2026 Mantis developers. Apache-2.0.
// `mantis service list|type|call`, after ros2 service (no daemon). `call` encodes the
// request from YAML with the service's type information, so any registered service works.
#include <CLI/CLI.hpp>

#include <iostream>
#include <string>

#include "cli_common.hpp"

namespace mi = mantis_interfaces;

int main(int argc, char ** argv)
{
  CLI::App app{
    "Inspect and call ROS 2 services (ros2 service style). Each call discovers the DDS graph "
    "itself (no daemon), waiting up to --spin-time seconds."};
  app.require_subcommand(1);
  double spin_time = 2.0;
  app.add_option("--spin-time", spin_time, "Seconds to wait for discovery")->capture_default_str();
  auto * list = app.add_subcommand("list", "List services ('/service [pkg/srv/Type]' with -t)");
  bool show_types = false;
  list->add_flag("-t,--show-types", show_types, "Show each service's type");
  std::string service, type_name, values = "{}";
  auto * type_cmd = app.add_subcommand("type", "Print a service's type");
  type_cmd->add_option("service", service, "Service name")->required();
  auto * call = app.add_subcommand("call", "Call a service with a request given as YAML");
  call->add_option("service", service, "Service name, e.g. /camera/enable")->required();
  call->add_option("type", type_name, "Service type, e.g. std_srvs/srv/SetBool")->required();
  call->add_option("values", values, "Request fields as YAML, e.g. \"{data: true}\"");
  double timeout = 5.0;
  call->add_option("--timeout", timeout, "Seconds to wait for the service and for its reply")
  ->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  try {
    auto cli = mantis_cli::make_cli_node(argv[0], "service");
    const mantis::Node & node = *cli.node;
    if (!service.empty() && service[0] != '/') {service = "/" + service;}

    if (*list) {
      mantis_cli::settle_graph(node, spin_time);
      for (const auto & [name, types] : node.get_service_names_and_types()) {
        std::cout << name;
        if (show_types) {
          std::cout << " [";
          for (std::size_t i = 0; i < types.size(); ++i) {std::cout << (i ? ", " : "") << types[i];}
          std::cout << "]";
        }
        std::cout << "\n";
      }
      return 0;
    }
    if (*type_cmd) {
      auto types = [&] {
          auto all = node.get_service_names_and_types();
          auto it = all.find(service);
          return it == all.end() ? std::vector<std::string>{} : it->second;
        };
      mantis_cli::settle_graph(node, spin_time, [&] {return !types().empty();});
      const auto t = types();
      if (t.empty()) {
        std::cerr << "Unknown service '" << service << "'\n";
        return 1;
      }
      for (const auto & x : t) {std::cout << x << "\n";}
      return 0;
    }

    // call
    const mi::ServiceInfo * info = mi::find_service(type_name);
    if (info == nullptr) {
      std::cerr << "The service type '" << type_name << "' is not known to Mantis "
                << "(see `mantis interface list -s`)\n";
      return 1;
    }
    const mi::DynamicValue request = mantis_cli::yaml_to_dynamic(values, "request values");
    auto client = std::make_shared<mantis_cli::DynamicClient>(cli.node, service, *info);
    cli.node->base()->add_executable(client);
    const auto wait = std::chrono::duration_cast<std::chrono::nanoseconds>(
      std::chrono::duration<double>(timeout));
    std::cout << "waiting for service to become available...\n" << std::flush;
    if (!client->wait_for_service(wait)) {
      std::cerr << "service " << service << " is not available (waited " << timeout << " s)\n";
      return 1;
    }
    auto future = client->send_request(request);
    // Show the request as the server will decode it (defaults filled in).
    std::vector<std::uint8_t> bytes;
    (void)mi::encode_dynamic(*info->request, request, bytes);
    mi::DynamicValue shown;
    (void)mi::decode_dynamic(*info->request, bytes.data(), bytes.size(), shown);
    std::cout << "requester: making request: " << info->ros_name << "\n" << mi::to_yaml(shown)
              << "\n\n" << std::flush;
    mantis::SingleThreadedExecutor executor;
    executor.add_node(cli.node);
    if (executor.spin_until_future_complete(future, wait) != mantis::FutureReturnCode::SUCCESS) {
      std::cerr << "service " << service << " did not answer within " << timeout << " s\n";
      return 1;
    }
    executor.remove_node(cli.node);
    std::cout << "response:\n" << mi::to_yaml(future.get()) << "\n";
    return 0;
  } catch (const std::exception & e) {
    std::cerr << "mantis service: " << e.what() << "\n";
    return 1;
  }
}
