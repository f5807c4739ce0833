// Sub-commands of the tsubu program. Each adds itself to the CLI11 app and runs
// from its callback; exit_code() is what main returns.
#pragma once

#include <CLI/CLI.hpp>

namespace tsubu::cli {

void add_render_command(CLI::App& app);
void add_info_command(CLI::App& app);
int exit_code();
void set_exit_code(int code);

}  // namespace tsubu::cli
