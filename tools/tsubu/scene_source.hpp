// Where a command's scene comes from: a scene file or the built-in demo, with
// the command line's --size, --seed and --passes applied over the file's.
#pragma once

#include <CLI/CLI.hpp>

#include <string>

#include "tsubu/scene/scene_file.hpp"

namespace tsubu::cli {

struct SceneArgs {
  std::string scene_file;
  bool demo = false;
  int threads = 0;
  unsigned passes = 16;
  std::string size = "512x512";
  std::uint64_t seed = 1;
};

// Adds the scene, --demo, --threads, --passes, --size and --seed options.
void add_scene_options(CLI::App& cmd, SceneArgs& args);

// Loads the scene; throws Error for a bad file and std::invalid_argument for
// bad command-line values (with a message for the user).
SceneFile load_scene(const CLI::App& cmd, const SceneArgs& args);

}  // namespace tsubu::cli
