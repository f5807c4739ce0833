// JSON scene files: data, transfer functions, renderers and their parameters,
// xforms, camera, lights, background, passes and seed in one file that
// `tsubu render scene.json` and server code can load. docs/scene_files.md
// describes every key.
#pragma once

#include <string>

#include "tsubu/scene/scene.hpp"
#include "tsubu/scene/stochastic_rendering_compositor.hpp"

namespace tsubu {

struct SceneFile {
  Scene scene;
  RenderOptions options;  // passes and tile size from the file; threads stay the caller's
};

// Reads and parses a scene file; data paths are relative to the file's folder.
// Throws Error(Io) if it cannot be read and Error(Parse) naming the line (for
// JSON syntax) or the key path (for content) when it is wrong.
SceneFile load_scene_file(const std::string& path);

// Parses scene JSON text. `base_dir` resolves relative data paths; `source`
// names the text in errors.
SceneFile parse_scene(const std::string& json_text, const std::string& base_dir,
                      const std::string& source = "<scene>");

}  // namespace tsubu
