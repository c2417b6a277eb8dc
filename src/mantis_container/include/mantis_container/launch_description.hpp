// Copyright 2026 Mantis developers. Apache-2.0.
#ifndef MANTIS_CONTAINER__LAUNCH_DESCRIPTION_HPP_
#define MANTIS_CONTAINER__LAUNCH_DESCRIPTION_HPP_

/// @file
/// A launch file after parsing and substitution: the processes to start, each either a
/// plain node executable or a component container with the components to load into it.

#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace mantis::launch
{

/// A launch file that cannot be run; the message starts with "FILE:LINE: ".
class LaunchError : public std::runtime_error
{
public:
  using std::runtime_error::runtime_error;
};

/// One `param` entry: a name/value pair (value as YAML text) or a parameter file (`from`).
struct ParamEntry
{
  std::string name;
  std::string value;
  std::string file;
};

struct Remap
{
  std::string from;
  std::string to;
};

/// A component to load into a container (composable_node).
struct ComposableNode
{
  std::string package;
  std::string plugin;      ///< class name, e.g. mantis_scanner::ScannerDriver
  std::string library;     ///< resolved from the component index (absolute path)
  std::string name;
  std::string namespace_;
  std::vector<ParamEntry> params;
  std::vector<Remap> remaps;
  std::map<std::string, std::string> extra_args;   ///< e.g. use_intra_process_comms: true
  std::string origin;      ///< FILE:LINE of the entry
};

/// A process to start: a `node` or a `node_container`.
struct ProcessDescription
{
  std::string package;
  std::string executable;  ///< name as written in the file
  std::string path;        ///< resolved absolute path of the executable
  std::string name;        ///< node name ('' = the executable's default)
  std::string namespace_;  ///< fully qualified, '' = root
  std::vector<ParamEntry> params;
  std::vector<Remap> remaps;
  std::vector<std::string> extra_args;   ///< `args` attribute, split on spaces
  bool respawn = false;
  double respawn_delay = 0.0;
  /// `on_exit: shutdown`: when this process ends (and is not respawned), the whole launch
  /// shuts down, as ROS 2 launch's on_exit Shutdown action does.
  bool shutdown_on_exit = false;
  std::string output = "screen";
  bool is_container = false;
  std::vector<ComposableNode> components;
  std::string origin;

  /// Label used to prefix output lines: the node name, else the executable.
  std::string label() const { return name.empty() ? executable : name; }
  /// argv[1..] for the process (ROS 2 conventions: --ros-args -r __node:=... -p ...).
  std::vector<std::string> arguments() const;
};

struct LaunchDescription
{
  std::vector<ProcessDescription> processes;
  std::map<std::string, std::string> args;   ///< final values of every declared arg
};

}  // namespace mantis::launch

#endif  // MANTIS_CONTAINER__LAUNCH_DESCRIPTION_HPP_
