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

struct RenderOptions {
  std::uint32_t passes = 16;  // repetitions; the compositor may use fewer (see stats)
  bool force_passes = false;  // run `passes` even where one pass gives the same image
  int tile_size = 16;
  Threading threading;
  // Called after every pass with (passes done, passes planned); return false to stop.
  std::function<bool(std::uint32_t, std::uint32_t)> progress;
};

struct RenderStats {
  std::uint32_t passes = 0;
  std::vector<double> pass_ms;  // wall time of each pass
  double prepare_ms = 0.0;
  double total_ms = 0.0;
  int threads = 0;
  // What the compositor chose and why, one line per decision.
  std::vector<std::string> decisions;
};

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
