#include "tools/tsubu/scene_source.hpp"

#include <regex>
#include <stdexcept>

#include "tsubu/scene/demo_scene.hpp"

namespace tsubu::cli {

namespace {
bool parse_size(const std::string& s, int& w, int& h) {
  static const std::regex re("^([0-9]{1,5})x([0-9]{1,5})$");
  std::smatch m;
  if (!std::regex_match(s, m, re)) return false;
  w = std::stoi(m[1]);
  h = std::stoi(m[2]);
  return w > 0 && h > 0;
}
}  // namespace

void add_scene_options(CLI::App& cmd, SceneArgs& args) {
  cmd.add_option("scene", args.scene_file, "A JSON scene file (see docs/scene_files.md)")
      ->check(CLI::ExistingFile);
  cmd.add_flag("--demo", args.demo, "Use the built-in demo scene (needs no data file)");
  cmd.add_option("--threads", args.threads, "Worker threads (0: all cores)")
      ->check(CLI::Range(0, 1024))
      ->capture_default_str();
  cmd.add_option("--passes", args.passes, "Ensemble passes (repetitions)")
      ->check(CLI::Range(1u, 1000000u))
      ->capture_default_str();
  cmd.add_option("--size", args.size, "Image size WxH")->capture_default_str();
  cmd.add_option("--seed", args.seed, "Scene seed for the counter-based randomness")
      ->capture_default_str();
}

SceneFile load_scene(const CLI::App& cmd, const SceneArgs& a) {
  int w = 0, h = 0;
  if (!parse_size(a.size, w, h))
    throw std::invalid_argument("--size must be WxH with positive integers, got '" + a.size + "'");
  if (a.demo == !a.scene_file.empty())
    throw std::invalid_argument("give either a scene file or --demo");
  SceneFile f;
  if (a.demo) {
    f.scene = demo_scene({w, h, a.seed});
    f.options.passes = a.passes;
  } else {
    f = load_scene_file(a.scene_file);
    // Command-line values override the file's only when given.
    if (cmd.count("--size")) {
      f.scene.camera.width = w;
      f.scene.camera.height = h;
    }
    if (cmd.count("--seed")) f.scene.seed = a.seed;
    if (cmd.count("--passes")) f.options.passes = a.passes;
  }
  f.options.threading.threads = a.threads;
  return f;
}

}  // namespace tsubu::cli
