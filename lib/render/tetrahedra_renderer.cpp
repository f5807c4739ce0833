#include "tsubu/render/tetrahedra_renderer.hpp"

#include "render/ray_segments.hpp"
#include "render/tet_volume_frame.hpp"

namespace tsubu {

namespace {

class TetrahedraDrawable final : public Drawable, public RayTraversable {
 public:
  TetrahedraDrawable(detail::TetVolumeFrame f, float early_termination)
      : f_(std::move(f)), early_(early_termination), medium_(f_.table, f_.tf, true) {}

  // Shaded cells are not traced: the fused media carry no per-cell shading
  // yet, so a shaded mesh is drawn by its own passes (hybrid or stochastic).
  const RayTraversable* ray_traversable() const override { return f_.shaded ? nullptr : this; }
  void trace(int x, int y, float t0, float t1, float stop_alpha, RayContent& out) const override {
    detail::trace_tet_segments(f_, medium_, x, y, t0, t1, stop_alpha, out);
  }

  DrawableTraits traits() const override {
    DrawableTraits t;
    t.translucent = true;
    t.empty = f_.empty;
    t.shaded = f_.shaded;
    return t;
  }

  void render_tile(const TileContext& ctx, PassBuffer& out) const override {
    if (f_.shaded)
      render<true>(ctx, out);
    else
      render<false>(ctx, out);
  }

 private:
  // The tile's pixels walked eight at a time (four without AVX2), one in each
  // lane (walk_rays_in_lanes): the walks' cell chains run side by side. One
  // pixel's walk after the other, with whole walkers interleaved, had been
  // slower (the interleaved cursors lived in memory).
  template <bool Shaded>
  void render(const TileContext& ctx, PassBuffer& out) const {
    const detail::PreIntegration& table = *f_.table;
    detail::EntryHint hint;  // the previous pixel's entry face
    struct Pixel : detail::TetLanePixel {
      using TetLanePixel::TetLanePixel;
      glm::vec4 acc{0.0f};  // premultiplied colour and alpha
      float t_first = 0.0f;
    };
    Pixel pixels[detail::kTetWideLanes] = {Pixel(table), Pixel(table), Pixel(table), Pixel(table),
                                           Pixel(table), Pixel(table), Pixel(table), Pixel(table)};
    detail::walk_rays_in_lanes<detail::kTetWideLanes>(
        *f_.mesh, (ctx.tile.x1 - ctx.tile.x0) * (ctx.tile.y1 - ctx.tile.y0),
        [&](int lane, int i, detail::TetRayStart& r) {
          Pixel& p = pixels[lane];
          f_.start_lane(ctx.tile, i, p, table);
          p.acc = glm::vec4(0.0f), p.t_first = 0.0f;
          p.moved = f_.ray_start(p.o, p.d, INFINITY, r, p.back);
          return true;
        },
        // Front-to-back "over": C += (1 - A) c_i, A += (1 - A) a_i (the four
        // lanes at once). Forced inline: with the sweep's zero-run test GCC
        // called the lambda out of line (+4% instructions, 606-650 against
        // 571-587 CPU-ms per 512^2 frame).
        [&](int lane, const detail::TetSegment& segment) __attribute__((always_inline)) {
          Pixel& p = pixels[lane];
          detail::TetSegment s = segment;
          if (!f_.lane_segment(p, s)) return true;
          const float u0 = f_.normalize(s.v0), u1 = f_.normalize(s.v1);
          glm::vec4 c = p.sweep.segment(u0, u1, s.t1 - s.t0);
          if (!(c.a > 0.0f)) return true;
          if constexpr (Shaded) {
            // Shade the segment's mean colour at its midpoint, then premultiply again.
            const glm::vec3 q = p.world.origin + (0.5f * (s.t0 + s.t1)) * p.world.direction;
            c = glm::vec4(
                c.a * f_.shade_cell(table.mean_color(u0, u1), s.cell, q, p.world.direction), c.a);
          }
          if (p.acc.a == 0.0f) p.t_first = s.t0;
          p.acc += (1.0f - p.acc.a) * c;
          return p.acc.a < early_;
        },
        [&](int lane, int) {
          const Pixel& p = pixels[lane];
          if (p.acc.a > 0.0f) out.write(p.x, p.y, p.acc, f_.depth(p.world, p.t_first));
        },
        &hint);
  }

  detail::TetVolumeFrame f_;
  float early_;
  detail::TetMedium medium_;
};

}  // namespace

TetrahedraRenderer::TetrahedraRenderer() : TetrahedraRenderer(Params{}) {}
TetrahedraRenderer::TetrahedraRenderer(Params p)
    : params_(std::move(p)), cache_(std::make_shared<detail::TetVolumeCache>()) {}

std::unique_ptr<Drawable> TetrahedraRenderer::prepare(const Object& object,
                                                      const FrameContext& frame) const {
  if (!(params_.early_termination > 0.0f && params_.early_termination <= 1.0f))
    throw invalid_argument("TetrahedraRenderer early termination must be in (0, 1]");
  return std::make_unique<TetrahedraDrawable>(
      detail::make_tet_volume_frame(object, frame, params_, *cache_, "TetrahedraRenderer"),
      params_.early_termination);
}

}  // namespace tsubu
