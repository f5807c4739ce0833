#include "tsubu/scene/stochastic_rendering_compositor.hpp"

#include <chrono>
#include <cmath>
#include <limits>

#include "object/validate_util.hpp"
#include "scene/fused_compositing.hpp"
#include "tsubu/render/ray_traversable.hpp"

namespace tsubu {

namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

struct FlatNode {
  const Node* node;
  glm::mat4 model;  // object space to world: the nodes' xforms, then the object's
  glm::mat4 nodes;  // the nodes' xforms alone (Object::bounds() includes the object's)
  std::uint32_t id;
};

// Depth-first, parents before children: the order fixes each node's object id.
void flatten(const Node& node, const glm::mat4& parent, std::vector<FlatNode>& out,
             std::uint32_t& next_id) {
  const glm::mat4 m = parent * node.xform;
  const std::uint32_t id = next_id++;
  if (node.object && node.renderer) out.push_back({&node, m * xform_of(*node.object), m, id});
  for (const Node& c : node.children) flatten(c, m, out, next_id);
}

// 10 log10(1 / mse); infinity for a zero error (no log of 0).
double mse_to_psnr(double mse) {
  return mse > 0.0 ? -10.0 * std::log10(mse) : std::numeric_limits<double>::infinity();
}

// True when the world box lies wholly outside the view (beyond one side of the
// frustum, grown by a margin of `margin_px` pixels for splats that reach out of
// their centres, or behind the eye). A box is outside a half-space exactly when
// all its corners are, so this never culls anything visible.
bool outside_view(const CameraFrame& cam, const Bounds& box, float margin_px) {
  // An empty object is left to prepare(), which tells a bad one from an empty one.
  if (box.empty()) return false;
  const float gx = 1.0f + 2.0f * margin_px / float(cam.width);
  const float gy = 1.0f + 2.0f * margin_px / float(cam.height);
  const bool persp = cam.projection == Projection::Perspective;
  int behind = 0, left = 0, right = 0, below = 0, above = 0;
  for (int k = 0; k < 8; ++k) {
    const glm::vec3 p((k & 1) ? box.max.x : box.min.x, (k & 2) ? box.max.y : box.min.y,
                      (k & 4) ? box.max.z : box.min.z);
    const glm::vec3 d = p - cam.eye;
    const float z = glm::dot(d, cam.forward), sx = glm::dot(d, cam.right), sy = glm::dot(d, cam.up);
    const float wx = cam.half_w * gx * (persp ? z : 1.0f),
                wy = cam.half_h * gy * (persp ? z : 1.0f);
    behind += persp && !(z > 0.0f);
    left += sx < -wx;
    right += sx > wx;
    below += sy < -wy;
    above += sy > wy;
  }
  return behind == 8 || left == 8 || right == 8 || below == 8 || above == 8;
}

struct Prepared {
  std::unique_ptr<Drawable> drawable;
  DrawableTraits traits;
  const RayTraversable* rt = nullptr;
  std::string label;
};

}  // namespace

std::string to_string(RenderMode mode) {
  switch (mode) {
    case RenderMode::Auto:
      return "auto";
    case RenderMode::Stochastic:
      return "stochastic";
    case RenderMode::Exact:
      return "exact";
    case RenderMode::Hybrid:
      return "hybrid";
  }
  return "auto";
}

RenderMode parse_render_mode(const std::string& name) {
  for (RenderMode m :
       {RenderMode::Auto, RenderMode::Stochastic, RenderMode::Exact, RenderMode::Hybrid})
    if (name == to_string(m)) return m;
  throw invalid_argument("unknown render mode '" + name +
                         "': expected auto, stochastic, exact or hybrid");
}

double mse_rgb(const Image& image, const Image& reference) {
  if (image.width != reference.width || image.height != reference.height)
    throw invalid_argument("the images differ in size");
  double total = 0.0;
  for (std::size_t i = 0; i < image.color.size(); ++i)
    for (int c = 0; c < 3; ++c) {
      const double d = double(image.color[i][c]) - double(reference.color[i][c]);
      total += d * d;
    }
  return image.color.empty() ? 0.0 : total / double(image.color.size() * 3);
}

double psnr_db(const Image& image, const Image& reference) {
  return mse_to_psnr(mse_rgb(image, reference));
}

RenderResult StochasticRenderingCompositor::exec(const Scene& scene) const {
  const auto t_start = Clock::now();
  // validate() sweeps every object's positions and the bounds below would
  // sweep them again: the memo keeps the bounds of the first sweep.
  const detail::PositionSweepMemo sweeps;
  if (auto e = scene.validate()) throw *e;
  if (options_.passes == 0) throw invalid_argument("passes must be at least 1");
  if (options_.tile_size < 1 || options_.tile_size > 4096)
    throw invalid_argument("tile size must be in [1, 4096]");
  if (!(options_.termination_alpha > 0.0f && options_.termination_alpha <= 1.0f))
    throw invalid_argument("termination_alpha must be in (0, 1]");

  RenderResult result;
  RenderStats& stats = result.stats;
  stats.threads = thread_count(options_.threading);
  const CameraFrame cam(scene.camera);

  std::vector<FlatNode> flat;
  std::uint32_t next_id = 0;
  for (const Node& n : scene.nodes) flatten(n, glm::mat4(1.0f), flat, next_id);

  // Prepare every drawable once for the frame, and say per node what it
  // computes: stochastic or not, shading and why, empty-space skipping.
  const auto t_prep = Clock::now();
  std::vector<Prepared> drawables;
  for (const FlatNode& f : flat) {
    const std::string label =
        f.node->renderer->name() + (f.node->name.empty() ? "" : " '" + f.node->name + "'");
    if (options_.skip_out_of_view &&
        outside_view(cam, bounds_of(*f.node->object).transformed(f.nodes), 32.0f)) {
      stats.decisions.push_back(label +
                                ": nothing in view, skipped (its bounds lie outside the view)");
      continue;
    }
    FrameContext frame;
    frame.camera = &cam;
    frame.lights = scene.lights;
    frame.model = f.model;
    frame.seed = scene.seed;
    frame.object_id = f.id;
    frame.pass_count = options_.passes;
    frame.tile_size = options_.tile_size;
    frame.threading = options_.threading;
    Prepared p;
    p.drawable = f.node->renderer->prepare(*f.node->object, frame);
    p.traits = p.drawable->traits();
    p.rt = p.drawable->ray_traversable();
    p.label = label;
    if (p.traits.empty) {
      stats.decisions.push_back(label + ": nothing in view, skipped");
      continue;
    }
    stats.decisions.push_back(
        label + (p.traits.stochastic ? ": stochastic" : ": deterministic") +
        (p.traits.shaded ? ", shaded" : ", unshaded") +
        (p.traits.translucent ? ", translucent" : "") +
        (p.rt ? ", ray-traversable" : ", not ray-traversable (drawn as fragments each pass)"));
    // A drawable is shaded exactly when its renderer asks and a light exists.
    stats.decisions.push_back(
        label + (p.traits.shaded        ? ": shaded (the renderer asks and the scene has a light)"
                 : scene.lights.empty() ? ": unshaded (no light in the scene)"
                                        : ": unshaded (the renderer does not ask for shading)"));
    if (p.traits.skips_empty_space)
      stats.decisions.push_back(label + ": empty space skipped (transparent macro-cells of " +
                                std::to_string(p.traits.macro_cell_voxels) + "³ cells)");
    drawables.push_back(std::move(p));
  }
  stats.prepare_ms = ms_since(t_prep);

  // The mode (docs/fused.md).
  bool any_stochastic = false, any_translucent = false, all_rt = true, rt_needs_fusion = false,
       particles_stochastic = false;
  const Prepared* not_rt = nullptr;
  for (const Prepared& p : drawables) {
    any_stochastic = any_stochastic || p.traits.stochastic;
    any_translucent = any_translucent || p.traits.translucent;
    if (p.rt) {
      rt_needs_fusion = rt_needs_fusion || p.traits.stochastic || p.traits.translucent;
    } else {
      all_rt = false;
      if (!not_rt) not_rt = &p;
      particles_stochastic = particles_stochastic || p.traits.stochastic;
    }
  }
  RenderMode mode = options_.mode;
  if (mode == RenderMode::Auto) {
    if (!any_stochastic && (!any_translucent || drawables.size() <= 1)) {
      mode = RenderMode::Stochastic;
      stats.decisions.push_back(
          "mode stochastic (auto): every drawable is deterministic and none translucent is "
          "fused with another, so one pass with the depth test is exact");
    } else if (all_rt) {
      mode = RenderMode::Exact;
      stats.decisions.push_back(
          "mode exact (auto): no particles and every drawable is ray-traversable");
    } else if (rt_needs_fusion) {
      mode = RenderMode::Hybrid;
      stats.decisions.push_back("mode hybrid (auto): " + not_rt->label +
                                " is drawn as fragments; the ray-traversable objects are "
                                "composited exactly in front of them");
    } else {
      mode = RenderMode::Stochastic;
      stats.decisions.push_back(std::string("mode stochastic (auto): ") +
                                (drawables.empty()
                                     ? "nothing to draw"
                                     : "no ray-traversable object is translucent or stochastic"));
    }
  } else {
    if (mode == RenderMode::Exact && !all_rt)
      throw Error(ErrorKind::Unsupported,
                  "mode exact: " + not_rt->label +
                      " is not ray-traversable (particles or points); use hybrid or stochastic");
    stats.decisions.push_back("mode " + to_string(mode) + " (asked for)");
  }
  stats.mode = mode;
  const bool fused = mode == RenderMode::Exact || mode == RenderMode::Hybrid;

  // Simulate only what the scene calls for: where every pass gives the same
  // image, one pass is the converged image.
  const bool varies = fused ? particles_stochastic : any_stochastic;
  std::uint32_t passes = options_.passes;
  if (!varies && !options_.force_passes && passes > 1) {
    passes = 1;
    stats.decisions.push_back(std::string(fused ? "nothing stochastic outside the exact compositing"
                                                : "no stochastic drawable") +
                              ": 1 pass instead of " + std::to_string(options_.passes));
  } else {
    stats.decisions.push_back(std::to_string(passes) + " passes");
  }

  // In the fused modes the ray-traversable drawables are composited per
  // pixel, the others render their tiles as in the stochastic mode.
  std::vector<Drawable*> raster;
  std::vector<const RayTraversable*> traced;
  const auto t_begin = Clock::now();
  for (Prepared& p : drawables) {
    if (fused && p.rt) {
      traced.push_back(p.rt);
    } else {
      // Work shared by the passes, only where the passes need it.
      p.drawable->begin_passes(passes, options_.threading);
      raster.push_back(p.drawable.get());
    }
  }
  // The copies the drawables march (a volume's layout), once begin_passes has
  // made those that only the tiles read.
  for (const Prepared& p : drawables) {
    const DrawableTraits t = p.drawable->traits();
    if (const std::size_t b = t.layout_copy_bytes; b > 0)
      stats.decisions.push_back(
          p.label +
          (t.layout_bricked
               ? ": values marched from a bricked copy (16³ cells a brick with their 17³ nodes, "
               : ": values marched from a padded copy (slices one cache line longer, ") +
          (b >= (std::size_t(1) << 20) ? std::to_string((b + (std::size_t(1) << 19)) >> 20) + " MiB"
                                       : std::to_string((b + 512) >> 10) + " KiB") +
          ")");
  }
  stats.prepare_ms += ms_since(t_begin);

  const int w = scene.camera.width, h = scene.camera.height;
  // Uninitialised: every tile clears its pass pixels, and the first pass
  // assigns the accumulation, all inside the parallel tile loop. A single pass
  // needs no variance.
  PassBuffer pass_buffer(w, h, Uninitialized{});
  // One pass with no viewer: the tiles write the image itself, no sums.
  const bool one_pass = passes == 1 && !options_.preview;
  AccumulationBuffer accum(one_pass ? 0 : w, one_pass ? 0 : h, passes > 1, Uninitialized{});
  if (one_pass) result.image = Image(w, h, Uninitialized{});
  const TileGrid grid{w, h, options_.tile_size};
  const float stop = options_.termination_alpha;
  constexpr float kInf = std::numeric_limits<float>::infinity();
  std::vector<detail::FusedPixel> full(
      !traced.empty() && !raster.empty() && passes > 1 ? std::size_t(w) * std::size_t(h) : 0);
  for (std::uint32_t pass = 0; pass < passes; ++pass) {
    const auto t_pass = Clock::now();
    for (Drawable* d : raster) d->begin_pass(pass, options_.threading);
    parallel_for_tiles(grid, options_.threading, [&](const Tile& tile) {
      pass_buffer.clear_rect(tile.x0, tile.y0, tile.x1, tile.y1);
      const TileContext ctx{tile, pass};
      for (const Drawable* d : raster) d->render_tile(ctx, pass_buffer);
      if (!traced.empty()) {
        // C = C_front + T_front * (fragment or nothing): the exact part in
        // front of the pixel's fragment, the fragment (or the background,
        // added by the average) behind it.
        detail::RayMerger merger;
        for (int y = tile.y0; y < tile.y1; ++y)
          for (int x = tile.x0; x < tile.x1; ++x) {
            const std::size_t i = std::size_t(y) * std::size_t(w) + std::size_t(x);
            const Ray ray = cam.ray(float(x) + 0.5f, float(y) + 0.5f);
            const float z0 = glm::dot(ray.origin - cam.eye, cam.forward);
            const float cos = glm::dot(ray.direction, cam.forward);
            const float z = pass_buffer.depth[i];
            float t1 = std::numeric_limits<float>::infinity();
            if (std::isfinite(z) && cos > 0.0f) t1 = std::max((z - z0) / cos, 0.0f);
            // The composite over the whole ray, kept from pass 0, serves
            // every pass whose fragment lies past where it ended (or that
            // has none): the same operations, so the same bytes.
            detail::FusedPixel f;
            if (full.empty()) {
              f = merger.composite(traced, x, y, t1, stop);
            } else {
              if (pass == 0) full[i] = merger.composite(traced, x, y, kInf, stop);
              f = t1 > full[i].t_end ? full[i] : merger.composite(traced, x, y, t1, stop);
            }
            if (!f.any) continue;
            const glm::vec4 behind = pass_buffer.color[i];
            pass_buffer.color[i] =
                glm::vec4(f.color, 1.0f - f.transmittance) + f.transmittance * behind;
            pass_buffer.depth[i] = std::min(z, z0 + f.t_first * cos);
          }
      }
      if (one_pass)
        AccumulationBuffer::average_one_pass(pass_buffer, scene.background, result.image, tile.x0,
                                             tile.y0, tile.x1, tile.y1);
      else
        accum.add_rect(pass_buffer, tile.x0, tile.y0, tile.x1, tile.y1, pass == 0);
    });
    accum.passes = pass + 1;
    stats.pass_ms.push_back(ms_since(t_pass));
    if (options_.progress && !options_.progress(pass + 1, passes)) {
      stats.decisions.push_back("stopped by the caller after " + std::to_string(pass + 1) +
                                " passes");
      break;
    }
    if (options_.preview &&
        !options_.preview(accum.average(scene.background, options_.threading), pass + 1)) {
      stats.decisions.push_back("stopped by the viewer after " + std::to_string(pass + 1) +
                                " passes");
      break;
    }
    if (pass + 1 < passes && pass + 1 >= options_.min_passes) {
      if (options_.target_psnr_db > 0.0) {
        const double est = mse_to_psnr(accum.estimated_mse());
        if (est >= options_.target_psnr_db) {
          stats.decisions.push_back("estimated PSNR " + std::to_string(est) +
                                    " dB reached the target after " + std::to_string(pass + 1) +
                                    " passes");
          break;
        }
      }
      if (options_.time_budget_ms > 0.0 && ms_since(t_start) >= options_.time_budget_ms) {
        stats.decisions.push_back("time budget reached after " + std::to_string(pass + 1) +
                                  " passes");
        break;
      }
    }
  }
  stats.passes = accum.passes;
  stats.estimated_psnr_db = mse_to_psnr(accum.estimated_mse());
  if (!one_pass) result.image = accum.average(scene.background, options_.threading);
  stats.true_psnr_db = options_.reference ? psnr_db(result.image, *options_.reference)
                                          : std::numeric_limits<double>::quiet_NaN();
  stats.total_ms = ms_since(t_start);
  return result;
}

}  // namespace tsubu
