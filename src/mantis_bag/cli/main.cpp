// mantis-bag: bag tools. Subcommands are registered from cli/*_command.cpp (library bag_cli).
#include <CLI/CLI.hpp>

#include "commands.hpp"

int main(int argc, char ** argv)
{
  CLI::App app{"mantis-bag: record, play, inspect and repair MCAP bags in the rosbag2 directory layout "
    "(metadata.yaml + <name>_<N>.mcap)."};
  app.require_subcommand(1);
  mantis_bag::cli::ExitCode exit_code;
  mantis_bag::cli::register_info(app, exit_code);
  mantis_bag::cli::register_reindex(app, exit_code);
  mantis_bag::cli::register_record(app, exit_code);
  mantis_bag::cli::register_play(app, exit_code);
  CLI11_PARSE(app, argc, argv);
  return exit_code.value;
}
