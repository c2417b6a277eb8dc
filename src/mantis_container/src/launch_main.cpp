// Copyright 2026 Mantis developers. Apache-2.0.
// `mantis launch FILE [name:=value ...]`: runs a ROS 2 YAML launch file.
#include <CLI/CLI.hpp>

#include <iostream>
#include <string>
#include <vector>

#include "mantis_container/launch_parser.hpp"
#include "mantis_container/supervisor.hpp"

int main(int argc, char ** argv)
{
  CLI::App app{
    "Run a ROS 2 YAML launch file: start its nodes and component containers, prefix their\n"
    "output with the node name, respawn what asks for it, and shut everything down in order\n"
    "on Ctrl-C. The whole file is checked before anything starts."};
  std::string file;
  std::vector<std::string> launch_args;
  bool print = false, show_args = false;
  mantis::launch::SupervisorOptions sup;
  app.add_option("file", file, "launch file (.launch.yaml)")->required();
  app.add_option("args", launch_args, "launch arguments as name:=value");
  app.add_flag("-p,--print", print, "print the processes and their command lines, start nothing");
  app.add_flag("-s,--show-args", show_args, "print the launch arguments with their values");
  app.add_option("--shutdown-timeout", sup.shutdown_timeout_s,
    "seconds to wait after SIGINT before SIGTERM (and twice that before SIGKILL)")
  ->default_val(5.0);
  app.add_option("--run-dir", sup.run_dir, "folder for the component lists given to containers")
  ->default_val("/tmp");
  CLI11_PARSE(app, argc, argv);

  mantis::launch::ParseOptions opts;
  for (const std::string & a : launch_args) {
    const auto pos = a.find(":=");
    if (pos == std::string::npos || pos == 0) {
      std::cerr << "mantis launch: argument '" << a << "' is not name:=value\n";
      return 2;
    }
    opts.args[a.substr(0, pos)] = a.substr(pos + 2);
  }
  mantis::launch::LaunchDescription desc;
  try {
    desc = mantis::launch::parse_launch_file(file, opts);
  } catch (const mantis::launch::LaunchError & e) {
    std::cerr << "mantis launch: " << e.what() << "\n";
    return 2;
  }
  if (show_args) {
    for (const auto & [k, v] : desc.args) {std::cout << k << " := " << v << "\n";}
    if (!print) {return 0;}
  }
  if (print) {
    for (const auto & p : desc.processes) {
      std::cout << (p.is_container ? "container " : "node ") << p.label() << " (" << p.origin
                << ")\n  " << p.path;
      for (const auto & a : p.arguments()) {std::cout << " " << a;}
      std::cout << "\n";
      for (const auto & c : p.components) {
        std::cout << "  component " << c.plugin << " from " << c.library << " as "
                  << (c.namespace_.empty() ? "" : c.namespace_) << "/" << c.name << "\n";
      }
    }
    return 0;
  }
  if (desc.processes.empty()) {
    std::cerr << "mantis launch: " << file << " starts no processes\n";
    return 0;
  }
  return mantis::launch::run_launch(desc, sup, std::cout);
}
