#include "tsubu/render/stochastic_tetrahedra_renderer.hpp"

#include "render/ray_segments.hpp"
#include "render/tet_volume_frame.hpp"
#include "tsubu/core/random.hpp"

namespace tsubu {

namespace {

class StochasticTetrahedraDrawable final : public Drawable, public RayTraversable {
 public:
  StochasticTetrahedraDrawable(detail::TetVolumeFrame f, const FrameContext& frame)
      : f_(std::move(f)), seed_(frame.seed), object_id_(frame.object_id),
        medium_(f_.table, f_.tf, false) {}

  // Fused compositing: the limit of the passes below (docs/fused.md).
  const RayTraversable* ray_traversable() const override { return this; }
  void trace(int x, int y, float t0, float t1, float stop_alpha, RayContent& out) const override {
    detail::trace_tet_segments(f_, medium_, x, y, t0, t1, stop_alpha, out);
  }

  DrawableTraits traits() const override {
    DrawableTraits t;
    t.stochastic = true;
    t.empty = f_.empty;
    return t;
  }

  void render_tile(const TileContext& ctx, PassBuffer& out) const override {
    const detail::PreIntegration& table = *f_.table;
    for (int y = ctx.tile.y0; y < ctx.tile.y1; ++y)
      for (int x = ctx.tile.x0; x < ctx.tile.x1; ++x) {
        Ray world;
        glm::vec3 o, d;
        f_.pixel_ray(x, y, world, o, d);
        // Nothing behind a fragment already in the pass buffer can win the
        // depth test: stop the walk there.
        float t_max = INFINITY;
        const float z_there = out.depth[std::size_t(y) * std::size_t(out.width) + std::size_t(x)];
        const float cos = glm::dot(world.direction, f_.cam.forward);
        if (std::isfinite(z_there) && cos > 0.0f)
          t_max = (z_there - glm::dot(world.origin - f_.cam.eye, f_.cam.forward)) / cos;
        if (!(t_max > 0.0f)) continue;
        const RandomStream rng(seed_, ctx.pass,
                               std::uint32_t(y) * std::uint32_t(f_.cam.width) + std::uint32_t(x),
                               object_id_);
        const detail::TetWalker walker(*f_.mesh, o, d);
        walker.walk(0.0f, t_max, f_.start_cells(), [&](const detail::TetSegment& s) {
          const float u0 = f_.normalize(s.v0), u1 = f_.normalize(s.v1), len = s.t1 - s.t0;
          const float tau = table.mean_extinction(u0, u1);
          if (!(tau > 0.0f)) return true;
          const float alpha = -std::expm1(-tau * len);
          if (!(rng.uniform(s.cell, 0) < alpha)) return true;
          // Inverse transform: the optical depth D at the stopping
          // point, given it stops inside, is -ln(1 - xi alpha) in
          // [0, tau len]; 1 - xi alpha >= 2^-24, so ln is bounded.
          const float depth = -std::log1p(-rng.uniform(s.cell, 1) * alpha);
          const float x_frac = table.fraction_at_depth(u0, u1, len, depth);
          const float t = s.t0 + x_frac * len;
          const glm::vec4 c = f_.tf->sample_normalized(u0 + x_frac * (u1 - u0));
          out.write(x, y, glm::vec4(glm::vec3(c), 1.0f), f_.depth(world, t));
          return false;
        });
      }
  }

 private:
  detail::TetVolumeFrame f_;
  std::uint64_t seed_;
  std::uint32_t object_id_;
  detail::TetMedium medium_;
};

}  // namespace

StochasticTetrahedraRenderer::StochasticTetrahedraRenderer()
    : StochasticTetrahedraRenderer(Params{}) {}
StochasticTetrahedraRenderer::StochasticTetrahedraRenderer(Params p)
    : params_(std::move(p)), cache_(std::make_shared<detail::TetVolumeCache>()) {}

std::unique_ptr<Drawable> StochasticTetrahedraRenderer::prepare(const Object& object,
                                                                const FrameContext& frame) const {
  return std::make_unique<StochasticTetrahedraDrawable>(
      detail::make_tet_volume_frame(object, frame, params_, *cache_,
                                    "StochasticTetrahedraRenderer"),
      frame);
}

}  // namespace tsubu
