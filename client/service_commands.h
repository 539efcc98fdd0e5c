// `railstab delete` and `railstab plot` (api.md "CLI"), registered on the
// app by AddServiceCommands and run by RunServiceCommands; exit codes as in
// commands.h.
#pragma once

#include <filesystem>
#include <memory>
#include <string>

#include <CLI/CLI.hpp>

#include "connection.h"

namespace railstab::client {

// DeleteJob: a finished job leaves the store with its result files.
int DeleteCommand(const ConnectionOptions& connection, const std::string& job_id, bool json);
// Fetches the job's result files into a temporary folder and runs the
// plot script (client/plot/plot_results.py, matplotlib) to write `out`
// (.png or .svg; default <id>.png).
int PlotCommand(const ConnectionOptions& connection, const std::string& job_id,
                const std::filesystem::path& out);
// Where the plot script is: $RAILSTAB_PLOT_SCRIPT, plot_results.py next to
// the binary (build tree), ../share/railstab/plot_results.py (installed).
std::filesystem::path PlotScript();

struct ServiceCommands;
using AddConnectionFn = void (*)(CLI::App*, ConnectionOptions&, bool);
// Adds the subcommands; the returned object holds their parsed options.
std::shared_ptr<ServiceCommands> AddServiceCommands(CLI::App& app, ConnectionOptions& connection,
                                                    AddConnectionFn add_connection);
// Runs the one that was given; false if none of them was.
bool RunServiceCommands(const ServiceCommands& commands, const ConnectionOptions& connection,
                        int& code);

}  // namespace railstab::client
