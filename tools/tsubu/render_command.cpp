#include <chrono>
#include <cstdio>
#include <iostream>
#include <regex>

#include <unistd.h>

#include "tools/tsubu/commands.hpp"
#include "tsubu/core/error.hpp"
#include "tsubu/io/image_io.hpp"
#include "tsubu/scene/demo_scene.hpp"
#include "tsubu/scene/scene_file.hpp"
#include "tsubu/scene/stochastic_rendering_compositor.hpp"

namespace tsubu::cli {

namespace {
int g_exit_code = 0;

struct RenderArgs {
  std::string scene_file;
  bool demo = false;
  std::string output = "out.png";
  int threads = 0;
  unsigned passes = 16;
  std::string size = "512x512";
  std::uint64_t seed = 1;
  bool quiet = false;
  bool stats = false;
  double target_psnr = 0.0;
  double time_budget_ms = 0.0;
  bool size_given = false, seed_given = false, passes_given = false;
};

bool parse_size(const std::string& s, int& w, int& h) {
  static const std::regex re("^([0-9]{1,5})x([0-9]{1,5})$");
  std::smatch m;
  if (!std::regex_match(s, m, re)) return false;
  w = std::stoi(m[1]);
  h = std::stoi(m[2]);
  return w > 0 && h > 0;
}

int run_render(const RenderArgs& a) {
  int w = 0, h = 0;
  if (!parse_size(a.size, w, h)) {
    std::cerr << "tsubu render: --size must be WxH with positive integers, got '" << a.size
              << "'\n";
    return 2;
  }
  if (a.demo == !a.scene_file.empty()) {
    std::cerr << "tsubu render: give either a scene file or --demo\n";
    return 2;
  }
  Scene scene;
  RenderOptions opt;
  if (a.demo) {
    scene = demo_scene({w, h, a.seed});
    opt.passes = 16;
  } else {
    SceneFile f = load_scene_file(a.scene_file);
    scene = std::move(f.scene);
    opt = f.options;
    // Command-line settings override the file's only when given.
    if (a.size_given) {
      scene.camera.width = w;
      scene.camera.height = h;
    }
    if (a.seed_given) scene.seed = a.seed;
  }
  if (a.passes_given || a.demo) opt.passes = a.passes;
  opt.threading.threads = a.threads;
  opt.target_psnr_db = a.target_psnr;
  opt.time_budget_ms = a.time_budget_ms;
  const bool tty = !a.quiet && isatty(STDERR_FILENO);
  if (tty) {
    opt.progress = [](std::uint32_t done, std::uint32_t total) {
      const int width = 30;
      const int filled = int(double(done) / total * width);
      std::fprintf(stderr, "\r[%.*s%*s] %u/%u passes", filled, "##############################",
                   width - filled, "", done, total);
      if (done == total) std::fprintf(stderr, "\n");
      return true;
    };
  }
  const RenderResult r = render(scene, opt);
  write_image(a.output, r.image);
  if (a.stats) {
    std::cerr << "passes " << r.stats.passes << ", estimated PSNR " << r.stats.estimated_psnr_db
              << " dB, threads " << r.stats.threads << ", prepare "
              << r.stats.prepare_ms << " ms, total " << r.stats.total_ms << " ms\n";
    for (const auto& d : r.stats.decisions) std::cerr << "  " << d << "\n";
  }
  if (!a.quiet)
    std::cerr << "wrote " << a.output << " (" << r.image.width << "x" << r.image.height << ")\n";
  return 0;
}
}  // namespace

int exit_code() {
  return g_exit_code;
}
void set_exit_code(int code) {
  g_exit_code = code;
}

void add_render_command(CLI::App& app) {
  auto args = std::make_shared<RenderArgs>();
  CLI::App* cmd = app.add_subcommand("render", "Render a scene to an image file (PNG, EXR, TIFF)");
  cmd->add_option("scene", args->scene_file, "A JSON scene file (see docs/scene_files.md)")
      ->check(CLI::ExistingFile);
  cmd->add_flag("--demo", args->demo, "Render the built-in demo scene (needs no data file)");
  cmd->add_option("-o,--output", args->output, "Output image; the format follows the extension")
      ->capture_default_str();
  cmd->add_option("--threads", args->threads, "Worker threads (0: all cores)")
      ->check(CLI::Range(0, 1024))
      ->capture_default_str();
  cmd->add_option("--passes", args->passes, "Ensemble passes (repetitions)")
      ->check(CLI::Range(1u, 1000000u))
      ->capture_default_str();
  cmd->add_option("--size", args->size, "Image size WxH")->capture_default_str();
  cmd->add_option("--seed", args->seed, "Scene seed for the counter-based randomness")
      ->capture_default_str();
  cmd->add_option("--target-psnr", args->target_psnr,
                  "Stop early once the estimated PSNR (dB) of the running mean reaches this")
      ->check(CLI::Range(0.0, 200.0));
  cmd->add_option("--time-budget", args->time_budget_ms, "Stop early after this many milliseconds")
      ->check(CLI::Range(0.0, 1e9));
  cmd->add_flag("-q,--quiet", args->quiet, "Print nothing but errors");
  cmd->add_flag("--stats", args->stats, "Print timings and the compositor's decisions");
  cmd->callback([args, cmd] {
    args->size_given = cmd->count("--size") > 0;
    args->seed_given = cmd->count("--seed") > 0;
    args->passes_given = cmd->count("--passes") > 0;
    try {
      set_exit_code(run_render(*args));
    } catch (const Error& e) {
      std::cerr << "tsubu render: " << e.what() << "\n";
      set_exit_code(1);
    } catch (const std::exception& e) {
      std::cerr << "tsubu render: " << e.what() << "\n";
      set_exit_code(1);
    }
  });
}

}  // namespace tsubu::cli
