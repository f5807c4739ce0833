#include "tsubu/scene/stochastic_rendering_compositor.hpp"

#include <chrono>
#include <cmath>
#include <limits>

namespace tsubu {

namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

struct FlatNode {
  const Node* node;
  glm::mat4 model;
  std::uint32_t id;
};

// Depth-first, parents before children: the order fixes each node's object id.
void flatten(const Node& node, const glm::mat4& parent, std::vector<FlatNode>& out,
             std::uint32_t& next_id) {
  const glm::mat4 m = parent * node.xform;
  const std::uint32_t id = next_id++;
  if (node.object && node.renderer) out.push_back({&node, m * xform_of(*node.object), id});
  for (const Node& c : node.children) flatten(c, m, out, next_id);
}

// 10 log10(1 / mse); infinity for a zero error (no log of 0).
double mse_to_psnr(double mse) {
  return mse > 0.0 ? -10.0 * std::log10(mse) : std::numeric_limits<double>::infinity();
}

}  // namespace

double psnr_db(const Image& image, const Image& reference) {
  if (image.width != reference.width || image.height != reference.height)
    throw invalid_argument("psnr_db: the images differ in size");
  double total = 0.0;
  for (std::size_t i = 0; i < image.color.size(); ++i)
    for (int c = 0; c < 3; ++c) {
      const double d = double(image.color[i][c]) - double(reference.color[i][c]);
      total += d * d;
    }
  return mse_to_psnr(image.color.empty() ? 0.0 : total / double(image.color.size() * 3));
}

RenderResult StochasticRenderingCompositor::exec(const Scene& scene) const {
  const auto t_start = Clock::now();
  if (auto e = scene.validate()) throw *e;
  if (options_.passes == 0) throw invalid_argument("passes must be at least 1");
  if (options_.tile_size < 1 || options_.tile_size > 4096)
    throw invalid_argument("tile size must be in [1, 4096]");

  RenderResult result;
  RenderStats& stats = result.stats;
  stats.threads = thread_count(options_.threading);
  const CameraFrame cam(scene.camera);

  std::vector<FlatNode> flat;
  std::uint32_t next_id = 0;
  for (const Node& n : scene.nodes) flatten(n, glm::mat4(1.0f), flat, next_id);

  // Prepare every drawable once for the frame.
  const auto t_prep = Clock::now();
  std::vector<std::unique_ptr<Drawable>> drawables;
  bool any_stochastic = false;
  for (const FlatNode& f : flat) {
    FrameContext frame;
    frame.camera = &cam;
    frame.lights = scene.lights;
    frame.model = f.model;
    frame.seed = scene.seed;
    frame.object_id = f.id;
    frame.pass_count = options_.passes;
    frame.tile_size = options_.tile_size;
    frame.threading = options_.threading;
    auto d = f.node->renderer->prepare(*f.node->object, frame);
    const DrawableTraits t = d->traits();
    const std::string label =
        f.node->renderer->name() + (f.node->name.empty() ? "" : " '" + f.node->name + "'");
    if (t.empty) {
      stats.decisions.push_back(label + ": nothing in view, skipped");
      continue;
    }
    if (t.stochastic) any_stochastic = true;
    stats.decisions.push_back(label + (t.stochastic ? ": stochastic" : ": deterministic") +
                              (t.shaded ? ", shaded" : ", unshaded"));
    drawables.push_back(std::move(d));
  }
  stats.prepare_ms = ms_since(t_prep);

  // Simulate only what the scene calls for: a scene with no stochastic drawable
  // gives the same image in every pass, so one pass is the converged image.
  std::uint32_t passes = options_.passes;
  if (!any_stochastic && !options_.force_passes && passes > 1) {
    passes = 1;
    stats.decisions.push_back("no stochastic drawable: 1 pass instead of " +
                              std::to_string(options_.passes));
  } else {
    stats.decisions.push_back(std::to_string(passes) + " passes");
  }

  const int w = scene.camera.width, h = scene.camera.height;
  // Uninitialised: every tile clears its pass pixels, and the first pass
  // assigns the accumulation, all inside the parallel tile loop. A single pass
  // needs no variance.
  PassBuffer pass_buffer(w, h, Uninitialized{});
  AccumulationBuffer accum(w, h, passes > 1, Uninitialized{});
  const TileGrid grid{w, h, options_.tile_size};
  for (std::uint32_t pass = 0; pass < passes; ++pass) {
    const auto t_pass = Clock::now();
    parallel_for_tiles(grid, options_.threading, [&](const Tile& tile) {
      pass_buffer.clear_rect(tile.x0, tile.y0, tile.x1, tile.y1);
      const TileContext ctx{tile, pass};
      for (const auto& d : drawables) d->render_tile(ctx, pass_buffer);
      accum.add_rect(pass_buffer, tile.x0, tile.y0, tile.x1, tile.y1, pass == 0);
    });
    accum.passes = pass + 1;
    stats.pass_ms.push_back(ms_since(t_pass));
    if (options_.progress && !options_.progress(pass + 1, passes)) {
      stats.decisions.push_back("stopped by the caller after " + std::to_string(pass + 1) +
                                " passes");
      break;
    }
    if (options_.preview && !options_.preview(accum.average(scene.background), pass + 1)) {
      stats.decisions.push_back("stopped by the viewer after " + std::to_string(pass + 1) + " passes");
      break;
    }
    if (pass + 1 < passes && pass + 1 >= options_.min_passes) {
      if (options_.target_psnr_db > 0.0) {
        const double est = mse_to_psnr(accum.estimated_mse());
        if (est >= options_.target_psnr_db) {
          stats.decisions.push_back("estimated PSNR " + std::to_string(est) + " dB reached the target after " +
                                    std::to_string(pass + 1) + " passes");
          break;
        }
      }
      if (options_.time_budget_ms > 0.0 && ms_since(t_start) >= options_.time_budget_ms) {
        stats.decisions.push_back("time budget reached after " + std::to_string(pass + 1) + " passes");
        break;
      }
    }
  }
  stats.passes = accum.passes;
  stats.estimated_psnr_db = mse_to_psnr(accum.estimated_mse());
  result.image = accum.average(scene.background);
  stats.true_psnr_db = options_.reference ? psnr_db(result.image, *options_.reference)
                                          : std::numeric_limits<double>::quiet_NaN();
  stats.total_ms = ms_since(t_start);
  return result;
}

}  // namespace tsubu
