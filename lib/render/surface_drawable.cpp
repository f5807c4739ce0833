#include "render/surface_drawable.hpp"

#include <cmath>
#include <vector>

#include "render/surface_hits.hpp"
#include "tsubu/render/ray_traversable.hpp"

namespace tsubu::detail {

void check_model_matrix(const glm::mat4& m, const char* renderer) {
  if (m[0][3] != 0.0f || m[1][3] != 0.0f || m[2][3] != 0.0f || m[3][3] != 1.0f)
    throw Error(ErrorKind::Unsupported,
                std::string(renderer) + " needs an affine transform (no projective part)");
  const float det = glm::determinant(glm::mat3(m));
  if (!(std::abs(det) > 0.0f) || !std::isfinite(det))
    throw invalid_argument(std::string(renderer) + " needs an invertible transform (determinant " +
                           std::to_string(det) + ")");
}

namespace {

class SurfaceDrawable final : public Drawable, public RayTraversable {
 public:
  SurfaceDrawable(std::shared_ptr<const SurfaceGeometry> g, const SurfaceMaterial& m,
                  const SurfaceOptions& o, const FrameContext& frame)
      : geometry_(std::move(g)),
        material_(m),
        options_(o),
        camera_(*frame.camera),
        lights_(frame.lights.begin(), frame.lights.end()),
        seed_(frame.seed),
        object_id_(frame.object_id),
        inverse_(glm::inverse(frame.model)) {
    shader_.shading = o.shading;
    shader_.lights = lights_.data();
    shader_.light_count = lights_.size();
  }

  void begin_passes(std::uint32_t passes, const Threading& threading) override {
    // Bounded memory: at most kMaxPixelLayers layers per pixel, for images up
    // to 4096² (larger ones trace every pass).
    if (geometry_->scene && options_.mode == SurfaceMode::Stochastic && !options_.opaque &&
        options_.reuse_layers && passes > 1 && layer_offsets_.empty() &&
        std::size_t(camera_.width) * std::size_t(camera_.height) <= 4096u * 4096u)
      gather_layers(threading);
  }

  DrawableTraits traits() const override {
    DrawableTraits t;
    t.stochastic = options_.mode == SurfaceMode::Stochastic && !options_.opaque;
    t.translucent = options_.mode == SurfaceMode::Exact && !options_.opaque;
    t.shaded = shader_.active();
    t.empty = !geometry_->scene;
    return t;
  }

  const RayTraversable* ray_traversable() const override { return this; }
  // Fused compositing (docs/fused.md): every layer, as composite() takes
  // them, each with the opacity the stochastic filter accepts it with. The
  // depth offset moves a layer by offset / cos along the ray (cos > 0 for
  // any ray of the camera), so layers merge in the depth test's order.
  void trace(int x, int y, float t0, float t1, float stop_alpha, RayContent& out) const override {
    if (!geometry_->scene) return;
    const Ray wr = camera_.ray(float(x) + 0.5f, float(y) + 0.5f);
    const float cos = glm::dot(wr.direction, camera_.forward);
    const float shift = cos > 0.0f ? options_.depth_offset / cos : 0.0f;
    const float lo = std::max(t0 - shift, wr.t_min), hi = std::min(t1 - shift, wr.t_max);
    if (!(lo < hi)) return;
    Ray orr;
    orr.origin = glm::vec3(inverse_ * glm::vec4(wr.origin, 1.0f));
    orr.direction = glm::mat3(inverse_) * wr.direction;
    SurfaceQuery q;
    init_query(q, material_, QueryMode::Collect);
    q.lanes[0].world_dir = wr.direction;
    float transmittance = 1.0f;
    for_each_surface_layer(
        geometry_->scene->handle(), q, shader_, wr, orr, lo, hi, [&](const SurfaceLayer& l) {
          out.layers.push_back(RayLayer{l.t + shift, glm::vec4(l.alpha * l.color, l.alpha)});
          transmittance *= 1.0f - l.alpha;
          return 1.0f - transmittance < stop_alpha;
        });
  }

  void render_tile(const TileContext& ctx, PassBuffer& out) const override {
    if (!geometry_->scene) return;
    const RTCScene scene = geometry_->scene->handle();
    if (!layer_offsets_.empty()) {
      render_from_layers(scene, ctx, out);
      return;
    }
    const bool layered = options_.mode == SurfaceMode::Exact && !options_.opaque;
    const bool stochastic = options_.mode == SurfaceMode::Stochastic && !options_.opaque;
    // The query holds a batch of hits: one per tile, reused for every pixel.
    SurfaceQuery q;
    init_query(q, material_,
               layered      ? QueryMode::Collect
               : stochastic ? QueryMode::Stochastic
                            : QueryMode::Nearest);
    const glm::mat3 inv3(inverse_);
    // Nearest and stochastic hits go 16 rays at a time: rtcIntersect16 over
    // 4x4 blocks measured 8-15% less CPU than rtcIntersect1 on the dragon
    // (docs/surfaces.md). Layered compositing stays one ray at a time.
    if (!layered) {
      render_blocks(scene, q, stochastic, ctx, out);
      return;
    }
    for (int y = ctx.tile.y0; y < ctx.tile.y1; ++y) {
      for (int x = ctx.tile.x0; x < ctx.tile.x1; ++x) {
        const Ray wr = camera_.ray(float(x) + 0.5f, float(y) + 0.5f);
        Ray orr;
        orr.origin = glm::vec3(inverse_ * glm::vec4(wr.origin, 1.0f));
        orr.direction = inv3 * wr.direction;
        q.lanes[0].world_dir = wr.direction;
        composite(scene, q, wr, orr, x, y, out);
      }
    }
  }

 private:
  // One surface layer of one pixel, ready for every pass: what the filter
  // would decide on meeting it (α and the random number's key) and what it
  // would write (colour, depth).
  struct PassLayer {
    std::uint64_t key = 0;
    std::uint32_t dim = 0;
    float alpha = 0.0f;
    float depth = 0.0f;
    glm::vec3 color{0.0f};
  };
  static constexpr std::uint32_t kMaxPixelLayers = 64;
  static constexpr std::uint32_t kOverflow = 0xFFFFFFFFu;

  // Stochastic passes re-traverse the same rays: gather each pixel's ordered
  // layers once per frame (the collect filter, as the exact path), then let
  // every pass make only the acceptance test, with the same keys (seed, pass,
  // pixel, object, primitive or shared edge) as the filter. A pixel with more
  // than kMaxPixelLayers layers before an opaque one is marked and traced by
  // the filter in each pass instead. Rows are gathered in fixed chunks and
  // joined in order: the same lists for any thread count.
  void gather_layers(const Threading& threading) {
    const int w = camera_.width, h = camera_.height;
    const RTCScene scene = geometry_->scene->handle();
    constexpr std::size_t kRows = 8;
    const std::size_t chunks = (std::size_t(h) + kRows - 1) / kRows;
    std::vector<std::vector<PassLayer>> chunk_layers(chunks);
    std::vector<std::uint32_t> counts(std::size_t(w) * h, 0);
    const glm::mat3 inv3(inverse_);
    parallel_for(std::size_t(h), kRows, threading, [&](std::size_t y0, std::size_t y1) {
      std::vector<PassLayer>& mine = chunk_layers[y0 / kRows];
      SurfaceQuery q;
      init_query(q, material_, QueryMode::Collect);
      for (std::size_t y = y0; y < y1; ++y)
        for (int x = 0; x < w; ++x) {
          const Ray wr = camera_.ray(float(x) + 0.5f, float(y) + 0.5f);
          Ray orr;
          orr.origin = glm::vec3(inverse_ * glm::vec4(wr.origin, 1.0f));
          orr.direction = inv3 * wr.direction;
          const std::size_t first = mine.size();
          std::uint32_t n = 0;
          bool overflow = false;
          for_each_surface_layer(
              scene, q, shader_, wr, orr, wr.t_min, wr.t_max, [&](const SurfaceLayer& l) {
                if (n == kMaxPixelLayers) {
                  overflow = true;
                  return false;
                }
                PassLayer p;
                p.key = material_.random_key(l.prim, l.u, l.v, p.dim);
                p.alpha = l.alpha;
                p.depth = camera_.depth_along(wr, l.t) + options_.depth_offset;
                p.color = l.color;
                mine.push_back(p);
                ++n;
                return l.alpha < 1.0f;  // nothing behind an opaque layer is ever drawn
              });
          if (overflow) mine.resize(first);
          counts[y * std::size_t(w) + std::size_t(x)] = overflow ? kOverflow : n;
        }
    });
    layer_offsets_.assign(counts.size() + 1, 0);
    for (std::size_t i = 0; i < counts.size(); ++i)
      layer_offsets_[i + 1] = layer_offsets_[i] + (counts[i] == kOverflow ? 0 : counts[i]);
    overflow_.assign(counts.size(), 0);
    for (std::size_t i = 0; i < counts.size(); ++i) overflow_[i] = counts[i] == kOverflow;
    layers_.reserve(layer_offsets_.back());
    for (const auto& c : chunk_layers) layers_.insert(layers_.end(), c.begin(), c.end());
  }

  void render_from_layers(RTCScene scene, const TileContext& ctx, PassBuffer& out) const {
    SurfaceQuery q;
    init_query(q, material_, QueryMode::Stochastic);
    const glm::mat3 inv3(inverse_);
    const auto w = std::uint32_t(camera_.width);
    for (int y = ctx.tile.y0; y < ctx.tile.y1; ++y)
      for (int x = ctx.tile.x0; x < ctx.tile.x1; ++x) {
        const std::uint32_t pixel = std::uint32_t(y) * w + std::uint32_t(x);
        const RandomStream rng(seed_, ctx.pass, pixel, object_id_);
        if (overflow_[pixel]) {
          const Ray wr = camera_.ray(float(x) + 0.5f, float(y) + 0.5f);
          Ray orr;
          orr.origin = glm::vec3(inverse_ * glm::vec4(wr.origin, 1.0f));
          orr.direction = inv3 * wr.direction;
          q.lanes[0].rng = rng;
          q.lanes[0].world_dir = wr.direction;
          SurfaceHit h;
          if (!nearest_hit(scene, q, orr, wr.t_min, wr.t_max, h)) continue;
          const glm::vec3 p = wr.origin + h.t * wr.direction;
          const glm::vec3 c = shader_.color(material_, h.prim, h.u, h.v, h.ng, p, wr.direction);
          out.write(x, y, glm::vec4(c, 1.0f), camera_.depth_along(wr, h.t) + options_.depth_offset);
          continue;
        }
        for (std::size_t k = layer_offsets_[pixel]; k < layer_offsets_[pixel + 1]; ++k) {
          const PassLayer& l = layers_[k];
          if (rng.uniform(l.key, l.dim) < l.alpha) {
            out.write(x, y, glm::vec4(l.color, 1.0f), l.depth);
            break;
          }
        }
      }
  }

  // Nearest (accepted) hits, 16 rays at a time over 4x4 pixel blocks of the
  // tile (partial blocks at the tile's border mask their missing lanes).
  void render_blocks(RTCScene scene, SurfaceQuery& q, bool stochastic, const TileContext& ctx,
                     PassBuffer& out) const {
    const glm::mat3 inv3(inverse_);
    alignas(64) int valid[16];
    Ray wr[16], orr[16];
    float t0[16], t1[16];
    SurfaceHit hits[16];
    bool ok[16];
    for (int by = ctx.tile.y0; by < ctx.tile.y1; by += 4) {
      for (int bx = ctx.tile.x0; bx < ctx.tile.x1; bx += 4) {
        for (int i = 0; i < 16; ++i) {
          const int x = bx + (i & 3), y = by + (i >> 2);
          valid[i] = (x < ctx.tile.x1 && y < ctx.tile.y1) ? -1 : 0;
          wr[i] = camera_.ray(float(std::min(x, ctx.tile.x1 - 1)) + 0.5f,
                              float(std::min(y, ctx.tile.y1 - 1)) + 0.5f);
          orr[i].origin = glm::vec3(inverse_ * glm::vec4(wr[i].origin, 1.0f));
          orr[i].direction = inv3 * wr[i].direction;
          t0[i] = wr[i].t_min;
          t1[i] = wr[i].t_max;
          q.lanes[i].world_dir = wr[i].direction;
          if (stochastic && valid[i])
            q.lanes[i].rng = RandomStream(
                seed_, ctx.pass, std::uint32_t(y) * std::uint32_t(camera_.width) + std::uint32_t(x),
                object_id_);
        }
        nearest_hits16(scene, q, valid, orr, t0, t1, hits, ok);
        for (int i = 0; i < 16; ++i) {
          if (!ok[i]) continue;
          const SurfaceHit& h = hits[i];
          const glm::vec3 p = wr[i].origin + h.t * wr[i].direction;
          const glm::vec3 c = shader_.color(material_, h.prim, h.u, h.v, h.ng, p, wr[i].direction);
          out.write(bx + (i & 3), by + (i >> 2), glm::vec4(c, 1.0f),
                    camera_.depth_along(wr[i], h.t) + options_.depth_offset);
        }
      }
    }
  }

  // Front-to-back "over" of every layer: C += T α c, T *= 1 − α, stopping
  // once T falls to the termination threshold. Written premultiplied, alpha
  // 1 − T, at the depth of the nearest layer.
  void composite(RTCScene scene, SurfaceQuery& q, const Ray& wr, const Ray& orr, int x, int y,
                 PassBuffer& out) const {
    glm::vec3 c(0.0f);
    float transmittance = 1.0f;
    float first_t = -1.0f;
    const float stop = options_.termination;
    for_each_surface_layer(scene, q, shader_, wr, orr, wr.t_min, wr.t_max,
                           [&](const SurfaceLayer& l) {
                             if (first_t < 0.0f) first_t = l.t;
                             c += transmittance * l.alpha * l.color;
                             transmittance *= 1.0f - l.alpha;
                             return transmittance > stop;
                           });
    if (first_t < 0.0f) return;
    out.write(x, y, glm::vec4(c, 1.0f - transmittance),
              camera_.depth_along(wr, first_t) + options_.depth_offset);
  }

  std::shared_ptr<const SurfaceGeometry> geometry_;
  SurfaceMaterial material_;
  SurfaceOptions options_;
  CameraFrame camera_;
  std::vector<Light> lights_;
  SurfaceShader shader_;
  std::uint64_t seed_;
  std::uint32_t object_id_;
  glm::mat4 inverse_;
  // Stochastic with reused layers: per pixel (y * width + x) its layers in
  // [layer_offsets_[i], layer_offsets_[i + 1]), or overflow_[i].
  FrameVector<std::size_t> layer_offsets_;
  std::vector<std::uint8_t> overflow_;
  FrameVector<PassLayer> layers_;
};

}  // namespace

std::unique_ptr<Drawable> make_surface_drawable(std::shared_ptr<const SurfaceGeometry> geometry,
                                                const SurfaceMaterial& material,
                                                const SurfaceOptions& options,
                                                const FrameContext& frame) {
  return std::make_unique<SurfaceDrawable>(std::move(geometry), material, options, frame);
}

}  // namespace tsubu::detail
