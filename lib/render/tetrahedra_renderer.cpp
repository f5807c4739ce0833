#include "tsubu/render/tetrahedra_renderer.hpp"

#include <bit>

#include "render/ray_segments.hpp"
#include "render/tet_footprint.hpp"
#include "render/tet_volume_frame.hpp"

namespace tsubu {

namespace {

class TetrahedraDrawable final : public Drawable, public RayTraversable {
 public:
  TetrahedraDrawable(detail::TetVolumeFrame f, float early_termination)
      : f_(std::move(f)),
        early_(early_termination),
        medium_(f_.table, f_.tf, true),
        footprint_(*f_.mesh, f_.inv_model, f_.cam) {}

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
  // A pixel in a lane: its rays, where its walk starts, what it has gathered.
  struct Pixel : detail::TetLanePixel {
    glm::vec4 acc{0.0f};  // premultiplied colour and alpha
    float t_first = 0.0f;
  };
  // The lanes' segments (eight lanes, or four without AVX2). Most lie in a
  // run of table intervals without extinction (71% of an exact frame's):
  // `lanes` takes those of four lanes at once (the sweeps' state in lanes),
  // the others come one lane at a time, to composite().
  template <bool Shaded>
  struct Segments : detail::TetZeroRunBatch<Segments<Shaded>> {
    const TetrahedraDrawable& d;
    Pixel* pixels;
    detail::TetZeroRunLanes runs;
    bool fma = false;  // composite_fma (detail::fma_exp())
    bool operator()(int lane, const detail::TetSegment& segment) {
#if defined(__x86_64__)
      if (fma) return d.composite_fma<Shaded>(pixels[lane], runs.sweeps, lane, segment);
#endif
      return d.composite_std<Shaded>(pixels[lane], runs.sweeps, lane, segment);
    }
    // The batch (TetZeroRunBatch) takes the lanes whose segments lie in the
    // zero run of their sweep: segments composite() would leave empty. With
    // eight lanes and FmaExp, unshaded, it composites the other whole
    // segments too, in AVX2 lanes (composite8).
#if defined(__x86_64__)
    int lanes8(int mask, const float* t0, const float* t1, const float* v0, const float* v1) {
      if constexpr (!Shaded)
        if (fma) return d.composite8(pixels, runs, mask, t0, t1, v0, v1);
      return runs.take8(mask, t0, t1, v0, v1);
    }
#endif
  };

  // Front-to-back "over" of lane pixel p's segment: C += (1 - A) c_i,
  // A += (1 - A) a_i (the four channels at once); false when p is opaque
  // enough to stop. Out of line, in two forms: with std::exp, and compiled
  // for AVX2 and FMA with glibc's expf inline (FmaExp, the same bits) where
  // glibc's expf is that one.
  template <bool Shaded, class Exp>
  [[gnu::always_inline]] bool composite(Pixel& p, detail::PreIntegration::SweepLanes& sweeps,
                                        int lane, const detail::TetSegment& segment) const {
    detail::TetSegment s = segment;
    if (!f_.lane_segment(p, s)) return true;
    glm::vec4 c = sweeps.segment(lane, s.v0, s.v1, s.t1 - s.t0, Exp{});
    if (!(c.a > 0.0f)) return true;
    if constexpr (Shaded) {
      // Shade the segment's mean colour at its midpoint, then premultiply again.
      const glm::vec3 q = p.world.origin + (0.5f * (s.t0 + s.t1)) * p.world.direction;
      const glm::vec3 color = f_.table->mean_color(f_.normalize(s.v0), f_.normalize(s.v1));
      c = glm::vec4(c.a * f_.shade_cell(color, s.cell, q, p.world.direction), c.a);
    }
    return over(p, c, s.t0);
  }
  // p's segment from t0 of premultiplied colour and opacity c (c.a > 0).
  [[gnu::always_inline]] bool over(Pixel& p, const glm::vec4& c, float t0) const {
    if (p.acc.a == 0.0f) p.t_first = t0;
#if defined(__SSE2__)
    // glm's acc += (1 - acc.a) c in one register.
    const __m128 acc = _mm_loadu_ps(&p.acc.x);
    const __m128 w =
        _mm_sub_ps(_mm_set1_ps(1.0f), _mm_shuffle_ps(acc, acc, _MM_SHUFFLE(3, 3, 3, 3)));
    _mm_storeu_ps(&p.acc.x, _mm_add_ps(acc, _mm_mul_ps(w, _mm_loadu_ps(&c.x))));
#else
    p.acc += (1.0f - p.acc.a) * c;
#endif
    return p.acc.a < early_;
  }
  template <bool Shaded>
  [[gnu::noinline]] bool composite_std(Pixel& p, detail::PreIntegration::SweepLanes& sweeps,
                                       int lane, const detail::TetSegment& segment) const {
    return composite<Shaded, detail::StdExp>(p, sweeps, lane, segment);
  }
#if defined(__x86_64__)
  template <bool Shaded>
  [[gnu::noinline]] __attribute__((target("avx2,fma"))) bool composite_fma(
      Pixel& p, detail::PreIntegration::SweepLanes& sweeps, int lane,
      const detail::TetSegment& segment) const {
    return composite<Shaded, detail::FmaExp>(p, sweeps, lane, segment);
  }
  // The eight-lane walk's batch, unshaded, with FmaExp: the segments in a
  // zero run taken, the other whole segments composited in AVX2 lanes
  // (TetZeroRunLanes::take_segments8: composite()'s colour and opacity of
  // each, bit for bit), then over() lane by lane. Returns the lanes taken,
  // and in bits 8-15 those of them whose pixel became opaque enough to stop
  // (walk_rays_in_lanes' lanes8).
  [[gnu::noinline]] __attribute__((target("avx2,fma"))) int composite8(
      Pixel* pixels, detail::TetZeroRunLanes& runs, int mask, const float* t0, const float* t1,
      const float* v0, const float* v1) const {
    glm::vec4 c[detail::kTetWideLanes];
    int drawn;
    const int taken = runs.take_segments8(mask, t0, t1, v0, v1, c, drawn);
    int finished = 0;
    for (int b = drawn; b != 0; b &= b - 1) {
      const int l = std::countr_zero(unsigned(b));
      if (!over(pixels[l], c[l], t0[l])) finished |= 1 << l;
    }
    return taken | finished << 8;
  }
#endif

  // The tile's pixels walked eight at a time (four without AVX2), one in each
  // lane (walk_rays_in_lanes): the walks' cell chains run side by side. One
  // pixel's walk after the other, with whole walkers interleaved, had been
  // slower (the interleaved cursors lived in memory).
  template <bool Shaded>
  void render(const TileContext& ctx, PassBuffer& out) const {
    // A pixel whose ray misses the mesh writes nothing: a tile outside the
    // mesh's footprint has nothing to do, and on its edge each pixel is tested.
    const Tile& tile = ctx.tile;
    const auto cover = footprint_.cover(tile.x0, tile.y0, tile.x1, tile.y1);
    if (cover == detail::TetMeshFootprint::Cover::None) return;
    const bool test = cover == detail::TetMeshFootprint::Cover::Some;
    const detail::PreIntegration& table = *f_.table;
    detail::EntryHint hint;  // the previous pixel's entry face
    Pixel pixels[detail::kTetWideLanes];
    Segments<Shaded> segments{
        {}, *this, pixels, {detail::PreIntegration::SweepLanes(table, f_.value_runs)}};
#if defined(__x86_64__)
    segments.fma = detail::fma_exp();
#endif
    const bool node_values = f_.mesh->cell_values.empty();
    detail::walk_rays_in_lanes<detail::kTetWideLanes>(
        *f_.mesh, (ctx.tile.x1 - ctx.tile.x0) * (ctx.tile.y1 - ctx.tile.y0),
        [&](int lane, int i, detail::TetRayStart& r) __attribute__((always_inline)) {
          const int width = tile.x1 - tile.x0;
          if (test && !footprint_.may_meet(tile.x0 + i % width, tile.y0 + i / width)) return false;
          Pixel& p = pixels[lane];
          f_.start_lane(tile, i, p);
          p.acc = glm::vec4(0.0f), p.t_first = 0.0f;
          p.moved = f_.ray_start(p.o, p.d, INFINITY, r, p.back);
          segments.runs.begin(lane, r.t_min, r.t_max, !p.moved && node_values);
          return true;
        },
        segments,
        [&](int lane, int) {
          const Pixel& p = pixels[lane];
          if (p.acc.a > 0.0f) out.write(p.x, p.y, p.acc, f_.depth(p.world, p.t_first));
        },
        &hint);
  }

  detail::TetVolumeFrame f_;
  float early_;
  detail::TetMedium medium_;
  detail::TetMeshFootprint footprint_;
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
