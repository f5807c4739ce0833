// Runs the renderers of a scene for n passes and averages them (ensemble
// averaging), as KVS's StochasticRenderingCompositor does. It is the only place
// that knows about passes.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "tsubu/core/parallel.hpp"
#include "tsubu/render/framebuffer.hpp"
#include "tsubu/scene/scene.hpp"

namespace tsubu {

// How the compositor fuses the objects of a scene (docs/fused.md).
enum class RenderMode : std::uint8_t {
  Auto,        // decided from the scene (see RenderStats::decisions)
  Stochastic,  // every drawable writes its nearest accepted fragment; passes averaged
  Exact,       // every ray composites all objects' layers and segments once (no particles)
  Hybrid,      // particles per pass; the other objects composited exactly in front of them
};
std::string to_string(RenderMode mode);
// "auto", "stochastic", "exact" or "hybrid"; throws Error otherwise.
RenderMode parse_render_mode(const std::string& name);

struct RenderOptions {
  RenderMode mode = RenderMode::Auto;
  std::uint32_t passes = 16;  // repetitions; the compositor may use fewer (see stats)
  bool force_passes = false;  // run `passes` even where one pass gives the same image
  int tile_size = 16;
  Threading threading;
  // Exact and hybrid: a ray stops once its opacity reaches this.
  float termination_alpha = 0.999f;
  // Skip (not even prepare) a node whose world bounds lie outside the view.
  bool skip_out_of_view = true;
  // Called after every pass with (passes done, passes planned); return false to stop.
  std::function<bool(std::uint32_t, std::uint32_t)> progress;

  // Called after every pass with the image averaged so far, for a viewer that
  // shows frames as they converge; return false to stop. Costs one average per
  // pass, so leave it unset otherwise.
  std::function<bool(const Image&, std::uint32_t passes_done)> preview;

  // Progressive refinement: stop before `passes` once the estimated PSNR of the
  // running mean reaches target_psnr_db (0: off), or once time_budget_ms has
  // passed (0: off). Neither is checked before min_passes passes, since a
  // variance estimate from fewer is unreliable.
  double target_psnr_db = 0.0;
  double time_budget_ms = 0.0;
  std::uint32_t min_passes = 4;
  // When set, the stats report the true PSNR of the result against it.
  const Image* reference = nullptr;
};

struct RenderStats {
  RenderMode mode = RenderMode::Auto;  // the mode used (never Auto)
  std::uint32_t passes = 0;
  std::vector<double> pass_ms;  // wall time of each pass
  double prepare_ms = 0.0;
  double total_ms = 0.0;
  int threads = 0;
  // What the compositor chose and why, one line per decision.
  std::vector<std::string> decisions;
  // The PSNR (dB, peak 1, RGB) of the mean against the converged image, as
  // estimated from the per-pixel variance over passes; infinity after one
  // deterministic pass.
  double estimated_psnr_db = 0.0;
  // Against RenderOptions::reference, when one was given; else NaN.
  double true_psnr_db = 0.0;
};

// Mean squared error of `image` against `reference` over RGB (0 for empty images).
double mse_rgb(const Image& image, const Image& reference);
// PSNR in dB of `image` against `reference` over RGB, peak 1 (infinity when equal).
double psnr_db(const Image& image, const Image& reference);

struct RenderResult {
  Image image;
  RenderStats stats;
};

class StochasticRenderingCompositor {
 public:
  explicit StochasticRenderingCompositor(RenderOptions options = {}) : options_(options) {}
  RenderResult exec(const Scene& scene) const;

 private:
  RenderOptions options_;
};

// The shorthand: render a scene with these options.
inline RenderResult render(const Scene& scene, const RenderOptions& options = {}) {
  return StochasticRenderingCompositor(options).exec(scene);
}

}  // namespace tsubu
