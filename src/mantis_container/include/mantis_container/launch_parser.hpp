// Copyright 2026 Mantis developers. Apache-2.0.
#ifndef MANTIS_CONTAINER__LAUNCH_PARSER_HPP_
#define MANTIS_CONTAINER__LAUNCH_PARSER_HPP_

/// @file
/// Reads ROS 2 YAML launch files (the subset a robot needs):
///
///   launch:
///   - arg: {name: world, default: office4.yaml, description: "world file"}
///   - let: {name: scan_ns, value: scanner}
///   - include: {file: "$(find-pkg-share mantis_sim)/launch/sim.launch.yaml",
///               arg: [{name: rate, value: "10"}]}
///   - group:
///       children:
///       - push-ros-namespace: {namespace: robot}
///       - node: {pkg: mantis_sim, exec: sim_world, name: sim, param: [{name: rate, value: 10}],
///                remap: [{from: scan, to: /scan}], respawn: "true", output: screen}
///   - node_container:
///       pkg: mantis_container
///       exec: mantis_container
///       name: perception
///       composable_node:
///       - {pkg: mantis_scanner, plugin: mantis_scanner::ScannerDriver, name: driver,
///          param: [{from: "$(find-pkg-share mantis_scanner)/config/driver.yaml"}],
///          extra_arg: [{name: use_intra_process_comms, value: "true"}]}
///
/// Substitutions: $(arg x), $(var x), $(env X), $(env X default), $(find-pkg-share pkg).
/// Everything is checked before anything starts: unknown keys, missing attributes, bad
/// YAML, unknown packages, executables and plugins are LaunchErrors naming file and line.

#include <map>
#include <string>
#include <vector>

#include "mantis_container/launch_description.hpp"

namespace mantis::launch
{

/// Where packages are installed: prefixes searched in order for share/<pkg>, lib/<pkg>/<exec>,
/// bin/<exec> and the component index. Default: MANTIS_PREFIX_PATH, AMENT_PREFIX_PATH and
/// CMAKE_PREFIX_PATH (colon-separated), in that order.
std::vector<std::string> default_prefixes();

struct ParseOptions
{
  std::map<std::string, std::string> args;    ///< name:=value from the command line
  std::vector<std::string> prefixes = default_prefixes();
  bool resolve = true;                        ///< look up executables and plugins
};

LaunchDescription parse_launch_file(const std::string & path, const ParseOptions & options = {});

/// The share directory of a package ("" if not found).
std::string find_package_share(const std::string & package, const std::vector<std::string> & prefixes);

/// Component index: plugin class -> library, read from
/// <prefix>/share/ament_index/resource_index/mantis_components/<pkg> ("Class;lib/libX.so" lines).
std::map<std::string, std::string> component_index(const std::string & package,
  const std::vector<std::string> & prefixes);

}  // namespace mantis::launch

#endif  // MANTIS_CONTAINER__LAUNCH_PARSER_HPP_
