#pragma once
/// @file
/// Subcommands of `mantis-bag`. Each registers itself on the CLI11 app; the callback runs the
/// command and stores its exit code. Adding a verb (record, play) = one more register function.

#include <CLI/CLI.hpp>

namespace mantis_bag::cli
{

/// Exit code set by whichever subcommand ran.
struct ExitCode
{
  int value = 0;
};

void register_info(CLI::App & app, ExitCode & exit_code);
void register_reindex(CLI::App & app, ExitCode & exit_code);
void register_record(CLI::App & app, ExitCode & exit_code);
void register_play(CLI::App & app, ExitCode & exit_code);

}  // namespace mantis_bag::cli
