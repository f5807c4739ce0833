#include "render/surface_drawable.hpp"

#include <cmath>
#include <vector>

#include "render/surface_hits.hpp"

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

class SurfaceDrawable final : public Drawable {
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

  DrawableTraits traits() const override {
    DrawableTraits t;
    t.stochastic = options_.mode == SurfaceMode::Stochastic && !options_.opaque;
    t.translucent = options_.mode == SurfaceMode::Exact && !options_.opaque;
    t.shaded = shader_.active();
    t.empty = !geometry_->scene;
    return t;
  }

  void render_tile(const TileContext& ctx, PassBuffer& out) const override {
    if (!geometry_->scene) return;
    const RTCScene scene = geometry_->scene->handle();
    const bool layered = options_.mode == SurfaceMode::Exact && !options_.opaque;
    const bool stochastic = options_.mode == SurfaceMode::Stochastic && !options_.opaque;
    // The query holds a batch of hits: one per tile, reused for every pixel.
    SurfaceQuery q;
    init_query(q, material_,
               layered      ? QueryMode::Collect
               : stochastic ? QueryMode::Stochastic
                            : QueryMode::Nearest);
    const glm::mat3 inv3(inverse_);
    for (int y = ctx.tile.y0; y < ctx.tile.y1; ++y) {
      for (int x = ctx.tile.x0; x < ctx.tile.x1; ++x) {
        const Ray wr = camera_.ray(float(x) + 0.5f, float(y) + 0.5f);
        Ray orr;
        orr.origin = glm::vec3(inverse_ * glm::vec4(wr.origin, 1.0f));
        orr.direction = inv3 * wr.direction;
        q.world_dir = wr.direction;
        if (layered) {
          composite(scene, q, wr, orr, x, y, out);
          continue;
        }
        if (stochastic)
          q.rng = RandomStream(seed_, ctx.pass,
                               std::uint32_t(y) * std::uint32_t(camera_.width) + std::uint32_t(x),
                               object_id_);
        SurfaceHit h;
        if (!nearest_hit(scene, q, orr, wr.t_min, wr.t_max, h)) continue;
        const glm::vec3 p = wr.origin + h.t * wr.direction;
        const glm::vec3 c = shader_.color(material_, h.prim, h.u, h.v, h.ng, p, wr.direction);
        out.write(x, y, glm::vec4(c, 1.0f), camera_.depth_along(wr, h.t) + options_.depth_offset);
      }
    }
  }

 private:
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
};

}  // namespace

std::unique_ptr<Drawable> make_surface_drawable(std::shared_ptr<const SurfaceGeometry> geometry,
                                                const SurfaceMaterial& material,
                                                const SurfaceOptions& options,
                                                const FrameContext& frame) {
  return std::make_unique<SurfaceDrawable>(std::move(geometry), material, options, frame);
}

}  // namespace tsubu::detail
