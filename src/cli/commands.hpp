#pragma once
// The subcommands of `oedo`. Each registers its options on the app and runs through the library:
// scene -> state -> enthalpy -> solver -> report -> file. No physics lives here.
#include <CLI/CLI.hpp>

namespace oedo::cli {

void add_scene_command(CLI::App& app);
void add_build_command(CLI::App& app);
void add_info_command(CLI::App& app);
void add_run_command(CLI::App& app);
void add_export_command(CLI::App& app);

}  // namespace oedo::cli
