#pragma once
// The subcommands of `oedo`. Each registers its options on the app and runs through the library:
// scene -> state -> enthalpy -> solver -> report -> file. No physics lives here.
#include <CLI/CLI.hpp>
#include <stdexcept>

namespace oedo::cli {

/// A run that went through its whole protocol, but with steps that did not settle: the file is
/// complete, and `oedo` exits 3 so that a script notices (the table and /steps say which steps).
struct UnsettledSteps : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// A run stopped by Ctrl-C or SIGTERM after a finished pressure step: the file is whole and resumable,
/// and `oedo` exits 128 + signal, as a shell reports a process the signal ended, so that a script
/// does not take the stopped run for a finished one.
struct Interrupted : std::runtime_error {
  Interrupted(const std::string& what, int signal) : std::runtime_error(what), signal(signal) {}
  int signal;
};

void add_scene_command(CLI::App& app);
void add_build_command(CLI::App& app);
void add_info_command(CLI::App& app);
void add_run_command(CLI::App& app);
void add_export_command(CLI::App& app);

}  // namespace oedo::cli
