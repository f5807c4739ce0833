// The tsubu command: `tsubu render --demo -o out.png` and friends.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <iostream>

#include "tools/tsubu/commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"tsubu: CPU-only rendering of scientific data (points, lines, meshes, volumes)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("tsubu ") + TSUBU_VERSION_STRING);
  tsubu::cli::add_render_command(app);
#ifdef TSUBU_WITH_VIEWER
  tsubu::cli::add_view_command(app);
#endif
  tsubu::cli::add_info_command(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  return tsubu::cli::exit_code();
}
