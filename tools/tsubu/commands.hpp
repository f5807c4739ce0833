// Sub-commands of the tsubu program. Each adds itself to the CLI11 app and runs
// from its callback; exit_code() is what main returns.
#pragma once

#include <CLI/CLI.hpp>

#include <functional>

namespace tsubu::cli {

void add_render_command(CLI::App& app);
#ifdef TSUBU_WITH_VIEWER
void add_view_command(CLI::App& app);
#endif
void add_info_command(CLI::App& app);
int exit_code();
void set_exit_code(int code);
// Runs a command's body: an exception becomes a message on stderr and exit
// code 1 (2 for bad arguments); otherwise the body's return value is the code.
void run_guarded(const char* name, const std::function<int()>& body);

}  // namespace tsubu::cli
