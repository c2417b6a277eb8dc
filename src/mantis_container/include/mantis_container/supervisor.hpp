// Copyright 2026 Mantis developers. Apache-2.0.
#ifndef MANTIS_CONTAINER__SUPERVISOR_HPP_
#define MANTIS_CONTAINER__SUPERVISOR_HPP_

/// @file
/// Runs the processes of a launch description: output lines prefixed with the node name,
/// exits reported with their code, `respawn` restarts, and on SIGINT/SIGTERM an orderly
/// shutdown (SIGINT to every process in reverse start order, SIGTERM after the timeout,
/// SIGKILL after twice the timeout).

#include <iosfwd>
#include <string>

#include "mantis_container/launch_description.hpp"

namespace mantis::launch
{

struct SupervisorOptions
{
  double shutdown_timeout_s = 5.0;
  /// Folder for the component lists handed to containers (--load-components FILE).
  std::string run_dir = "/tmp";
};

/// Writes the YAML list of components a container loads at start (read by mantis_container).
std::string write_component_list(const ProcessDescription & container, const std::string & dir);

/// Runs until every process has exited (and none is to be respawned) or a signal arrives.
/// Returns 0 when every process finished cleanly (exit code 0, or stopped by our shutdown),
/// otherwise the first failure's code (128 + signal for a process killed by a signal).
int run_launch(const LaunchDescription & description, const SupervisorOptions & options,
  std::ostream & log);

}  // namespace mantis::launch

#endif  // MANTIS_CONTAINER__SUPERVISOR_HPP_
