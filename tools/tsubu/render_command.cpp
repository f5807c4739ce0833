#include <cstdio>
#include <iostream>
#include <stdexcept>

#include <unistd.h>

#include "tools/tsubu/commands.hpp"
#include "tools/tsubu/scene_source.hpp"
#include "tsubu/core/error.hpp"
#include "tsubu/io/image_io.hpp"

namespace tsubu::cli {

namespace {
int g_exit_code = 0;

struct RenderArgs {
  SceneArgs scene;
  std::string output = "out.png";
  double target_psnr = 0.0;
  double time_budget_ms = 0.0;
  std::string mode;  // empty: the scene file's
  bool quiet = false;
  bool stats = false;
};

int run_render(const CLI::App& cmd, const RenderArgs& a) {
  SceneFile f = load_scene(cmd, a.scene);
  RenderOptions& opt = f.options;
  opt.target_psnr_db = a.target_psnr;
  opt.time_budget_ms = a.time_budget_ms;
  if (!a.mode.empty()) opt.mode = parse_render_mode(a.mode);
  // A progress bar on a terminal only; quiet otherwise.
  if (!a.quiet && isatty(STDERR_FILENO)) {
    opt.progress = [](std::uint32_t done, std::uint32_t total) {
      const int width = 30;
      const int filled = int(double(done) / total * width);
      std::fprintf(stderr, "\r[%.*s%*s] %u/%u passes", filled, "##############################",
                   width - filled, "", done, total);
      if (done == total) std::fprintf(stderr, "\n");
      return true;
    };
  }
  const RenderResult r = render(f.scene, opt);
  if (opt.progress && r.stats.passes < opt.passes) std::fprintf(stderr, "\n");
  write_image(a.output, r.image);
  if (a.stats) {
    std::cerr << "mode " << to_string(r.stats.mode) << ", passes " << r.stats.passes << ", estimated PSNR " << r.stats.estimated_psnr_db
              << " dB, threads " << r.stats.threads << ", prepare " << r.stats.prepare_ms
              << " ms, total " << r.stats.total_ms << " ms\n";
    for (const auto& d : r.stats.decisions) std::cerr << "  " << d << "\n";
  }
  if (!a.quiet)
    std::cerr << "wrote " << a.output << " (" << r.image.width << "x" << r.image.height << ")\n";
  return 0;
}
}  // namespace

int exit_code() { return g_exit_code; }
void set_exit_code(int code) { g_exit_code = code; }

// Runs a command body, turning every error into a message and an exit code.
void run_guarded(const char* name, const std::function<int()>& body) {
  try {
    set_exit_code(body());
  } catch (const std::invalid_argument& e) {
    std::cerr << "tsubu " << name << ": " << e.what() << "\n";
    set_exit_code(2);
  } catch (const std::exception& e) {
    std::cerr << "tsubu " << name << ": " << e.what() << "\n";
    set_exit_code(1);
  }
}

void add_render_command(CLI::App& app) {
  auto args = std::make_shared<RenderArgs>();
  CLI::App* cmd = app.add_subcommand("render", "Render a scene to an image file (PNG, EXR, TIFF)");
  add_scene_options(*cmd, args->scene);
  cmd->add_option("-o,--output", args->output, "Output image; the format follows the extension")
      ->capture_default_str();
  cmd->add_option("--target-psnr", args->target_psnr,
                  "Stop early once the estimated PSNR (dB) of the running mean reaches this")
      ->check(CLI::Range(0.0, 200.0));
  cmd->add_option("--time-budget", args->time_budget_ms, "Stop early after this many milliseconds")
      ->check(CLI::Range(0.0, 1e9));
  cmd->add_option("--mode", args->mode,
                  "Compositing: auto, stochastic, exact or hybrid (docs/fused.md); overrides the file")
      ->check(CLI::IsMember({"auto", "stochastic", "exact", "hybrid"}));
  cmd->add_flag("-q,--quiet", args->quiet, "Print nothing but errors");
  cmd->add_flag("--stats", args->stats, "Print timings and the compositor's decisions");
  cmd->callback([args, cmd] { run_guarded("render", [&] { return run_render(*cmd, *args); }); });
}

}  // namespace tsubu::cli
