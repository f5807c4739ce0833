#include "tsubu/render/stochastic_tetrahedra_renderer.hpp"

#include <bit>

#include "render/ray_segments.hpp"
#include "render/tet_footprint.hpp"
#include "render/tet_pass_fragments.hpp"
#include "render/tet_volume_frame.hpp"
#include "tsubu/core/random.hpp"

namespace tsubu {

namespace {

class StochasticTetrahedraDrawable final : public Drawable, public RayTraversable {
 public:
  StochasticTetrahedraDrawable(detail::TetVolumeFrame f, const FrameContext& frame,
                               const StochasticTetrahedraRenderer::Params& params,
                               std::shared_ptr<detail::TetFragmentPool> pool)
      : f_(std::move(f)),
        seed_(frame.seed),
        object_id_(frame.object_id),
        medium_(f_.table, f_.tf, false),
        footprint_(*f_.mesh, f_.inv_model, f_.cam),
        pool_(std::move(pool)),
        share_walk_(params.share_walk),
        shared_walk_bytes_(params.shared_walk_bytes) {}

  // One walk per pixel for all the passes that fit the memory bound.
  void begin_passes(std::uint32_t pass_count, const Threading& threading) override {
    if (shared_.fragments) return;
    const std::size_t per_pass = std::size_t(f_.cam.width) * std::size_t(f_.cam.height) *
                                 detail::pass_fragment_bytes(f_.shaded);
    const std::size_t fit = per_pass > 0 ? shared_walk_bytes_ / per_pass : 0;
    const auto passes = std::uint32_t(std::min<std::size_t>(pass_count, fit));
    if (share_walk_ && !f_.empty && passes >= 2)
      shared_ = detail::gather_pass_fragments(f_, footprint_, seed_, object_id_, passes, f_.shaded,
                                              threading, pool_->take());
  }
  ~StochasticTetrahedraDrawable() override {
    if (shared_.fragments) pool_->give(std::move(shared_));
  }

  // Fused compositing: the limit of the passes below (docs/fused.md).
  // Shaded cells are not traced: the fused media carry no per-cell shading
  // yet, so a shaded mesh is drawn by its own passes (hybrid or stochastic).
  const RayTraversable* ray_traversable() const override { return f_.shaded ? nullptr : this; }
  void trace(int x, int y, float t0, float t1, float stop_alpha, RayContent& out) const override {
    detail::trace_tet_segments(f_, medium_, x, y, t0, t1, stop_alpha, out);
  }

  DrawableTraits traits() const override {
    DrawableTraits t;
    t.stochastic = true;
    t.empty = f_.empty;
    t.shaded = f_.shaded;
    return t;
  }

  void render_tile(const TileContext& ctx, PassBuffer& out) const override {
    if (ctx.pass < shared_.passes) {
      if (f_.shaded)
        render_shared<true>(ctx, out);
      else
        render_shared<false>(ctx, out);
    } else if (f_.shaded) {
      render_walk<true>(ctx, out);
    } else {
      render_walk<false>(ctx, out);
    }
  }

 private:
  // This pass's fragments from the frame's shared walk.
  template <bool Shaded>
  void render_shared(const TileContext& ctx, PassBuffer& out) const {
    const std::size_t w = std::size_t(f_.cam.width);
    for (int y = ctx.tile.y0; y < ctx.tile.y1; ++y)
      for (int x = ctx.tile.x0; x < ctx.tile.x1; ++x) {
        const std::size_t pixel = std::size_t(y) * w + std::size_t(x);
        const detail::TetFragment& fr = shared_.at(ctx.pass, pixel);
        if (!(fr.t < INFINITY)) continue;
        Ray world;
        glm::vec3 o, d;
        f_.pixel_ray(x, y, world, o, d);
        glm::vec3 c(f_.tf->sample_normalized(fr.u));
        if constexpr (Shaded)
          c = f_.shade_cell(c, shared_.cells[std::size_t(ctx.pass) * shared_.pixels + pixel],
                            world.origin + fr.t * world.direction, world.direction);
        out.write(x, y, glm::vec4(c, 1.0f), f_.depth(world, fr.t));
      }
  }

  // Where the walk of lane pixel p stops in segment s (accepted, with
  // opacity alpha): the fragment written. Out of line: once per pixel, and
  // the lanes' segment code is inlined once per lane.
  template <bool Shaded, class Pixel>
  [[gnu::noinline]] void stop(const Pixel& p, const detail::TetSegment& s, float u0, float u1,
                              float len, float alpha, PassBuffer& out) const {
    // Inverse transform: the optical depth D at the stopping point, given it
    // stops inside, is -ln(1 - xi alpha) in [0, tau len]; 1 - xi alpha >=
    // 2^-24, so ln is bounded.
    const float depth = -std::log1p(-p.rng.uniform(s.cell, 1) * alpha);
    const float x_frac = f_.table->fraction_at_depth(u0, u1, len, depth);
    const float t = s.t0 + x_frac * len;
    glm::vec3 c(f_.tf->sample_normalized(u0 + x_frac * (u1 - u0)));
    if constexpr (Shaded)
      c = f_.shade_cell(c, s.cell, p.world.origin + t * p.world.direction, p.world.direction);
    out.write(p.x, p.y, glm::vec4(c, 1.0f), f_.depth(p.world, t));
  }

  // One pass alone: accept segments one by one, the tile's pixels walked
  // eight at a time (four without AVX2), one in each lane
  // (walk_rays_in_lanes).
  struct Pixel : detail::TetLanePixel {
    RandomStream rng{0, 0, 0, 0};
  };
  // The lanes' segments: accepted or not one by one (a segment without
  // extinction is never accepted and draws nothing), those in a run of
  // table intervals without extinction (71% of the pass's) taken four lanes
  // at once by `lanes` (the packet walk's optional batch).
  template <bool Shaded>
  struct Segments : detail::TetZeroRunBatch<Segments<Shaded>> {
    const StochasticTetrahedraDrawable& d;
    Pixel* pixels;
    PassBuffer& out;
    detail::TetZeroRunLanes runs;
    // Inlined in each lane's copy of the lane loop (GCC would call it out
    // of line with eight lanes: the segment through memory).
    [[gnu::always_inline]] bool operator()(int lane, const detail::TetSegment& segment) {
      Pixel& p = pixels[lane];
      detail::TetSegment s = segment;
      if (!d.f_.lane_segment(p, s)) return true;
      float u0, u1;
      const float tau = runs.sweeps.mean_extinction(lane, s.v0, s.v1, u0, u1);
      if (!(tau > 0.0f)) return true;
      // alpha = 1 - exp(-tau len) <= tau len: a number not below the
      // optical depth rejects without the exponential (same decision).
      const float len = s.t1 - s.t0;
      const float xi = p.rng.uniform(s.cell, 0), optical = tau * len;
      if (!(xi < optical)) return true;
      const float alpha = detail::PreIntegration::opacity_of_depth(optical);
      if (!(xi < alpha)) return true;
      d.stop<Shaded>(p, s, u0, u1, len, alpha, out);
      return false;
    }
    // Zero-extinction segments (no random number, nothing accepted) are
    // taken by the batch (TetZeroRunBatch; with eight lanes, lanes8).
#if defined(__x86_64__)
    // The eight-lane walk's batch: take8, then operator()'s decision on the
    // whole segments it leaves, the random number first: where it is not
    // below a bound of the optical depth (SweepLanes::may_reach; ~9% of
    // them pass it) the segment is rejected without its mean extinction. A
    // lane accepted stops there, reported in bits 8-15 (walk_rays_in_lanes'
    // lanes8, which gives the lanes' cells for the random numbers).
    [[gnu::noinline]] __attribute__((target("avx2"))) int lanes8(int mask, const float* t0,
                                                                 const float* t1, const float* v0,
                                                                 const float* v1,
                                                                 const std::uint32_t* cells) {
      int whole;
      const int taken = runs.take8(mask, t0, t1, v0, v1, whole);
      int finished = 0;
      const int rest = whole & ~taken;
      if (rest == 0) return whole;
      detail::PreIntegration::SweepLanes::Bounds8 bounds;
      runs.sweeps.bounds8(v0, v1, bounds);
      for (int b = rest; b != 0; b &= b - 1) {
        const int l = std::countr_zero(unsigned(b));
        const Pixel& p = pixels[l];
        const float len = t1[l] - t0[l], xi = p.rng.uniform(cells[l], 0);
        if (!runs.sweeps.may_reach(l, bounds, v1[l], len, xi)) [[likely]]
          continue;
        if (!decide(l, detail::TetSegment{cells[l], t0[l], t1[l], v0[l], v1[l]}, xi))
          finished |= 1 << l;
      }
      return whole | finished << 8;
    }
    // operator()'s tests on lane l's whole segment s with its random number
    // xi (out of line: ~9% of lanes8's lanes come here, and the loop there
    // keeps its registers); false where it is accepted.
    [[gnu::noinline]] bool decide(int l, const detail::TetSegment& s, float xi) {
      float u0, u1;
      const float tau = runs.sweeps.mean_extinction(l, s.v0, s.v1, u0, u1);
      if (!(tau > 0.0f)) return true;
      const float len = s.t1 - s.t0, optical = tau * len;
      if (!(xi < optical)) return true;
      const float alpha = detail::PreIntegration::opacity_of_depth(optical);
      if (!(xi < alpha)) return true;
      d.stop<Shaded>(pixels[l], s, u0, u1, len, alpha, out);
      return false;
    }
#endif
  };

  template <bool Shaded>
  void render_walk(const TileContext& ctx, PassBuffer& out) const {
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
        {}, *this, pixels, out, {detail::PreIntegration::SweepLanes(table, f_.value_runs)}};
    const bool node_values = f_.mesh->cell_values.empty();
    detail::walk_rays_in_lanes<detail::kTetWideLanes>(
        *f_.mesh, (ctx.tile.x1 - ctx.tile.x0) * (ctx.tile.y1 - ctx.tile.y0),
        [&](int lane, int i, detail::TetRayStart& r) __attribute__((always_inline)) {
          const int width = tile.x1 - tile.x0;
          if (test && !footprint_.may_meet(tile.x0 + i % width, tile.y0 + i / width)) return false;
          Pixel& p = pixels[lane];
          f_.start_lane(tile, i, p);
          // Nothing behind a fragment already in the pass buffer can win the
          // depth test: stop the walk there.
          float t_max = INFINITY;
          const float z_there =
              out.depth[std::size_t(p.y) * std::size_t(out.width) + std::size_t(p.x)];
          const float cos = glm::dot(p.world.direction, f_.cam.forward);
          if (std::isfinite(z_there) && cos > 0.0f)
            t_max = (z_there - glm::dot(p.world.origin - f_.cam.eye, f_.cam.forward)) / cos;
          if (!(t_max > 0.0f)) return false;
          p.rng = RandomStream(
              seed_, ctx.pass,
              std::uint32_t(p.y) * std::uint32_t(f_.cam.width) + std::uint32_t(p.x), object_id_);
          p.moved = f_.ray_start(p.o, p.d, t_max, r, p.back);
          segments.runs.begin(lane, r.t_min, r.t_max, !p.moved && node_values);
          return true;
        },
        segments, [](int, int) {}, &hint);
  }

  detail::TetVolumeFrame f_;
  std::uint64_t seed_;
  std::uint32_t object_id_;
  detail::TetMedium medium_;
  detail::TetMeshFootprint footprint_;
  std::shared_ptr<detail::TetFragmentPool> pool_;
  bool share_walk_;
  std::size_t shared_walk_bytes_;
  detail::TetPassFragments shared_;  // passes [0, shared_.passes), or none
};

}  // namespace

StochasticTetrahedraRenderer::StochasticTetrahedraRenderer()
    : StochasticTetrahedraRenderer(Params{}) {}
StochasticTetrahedraRenderer::StochasticTetrahedraRenderer(Params p)
    : params_(std::move(p)),
      cache_(std::make_shared<detail::TetVolumeCache>()),
      pool_(std::make_shared<detail::TetFragmentPool>()) {}

StochasticTetrahedraRenderer::StochasticTetrahedraRenderer(const TetrahedraParams& p)
    : StochasticTetrahedraRenderer([&] {
        Params q;
        static_cast<TetrahedraParams&>(q) = p;
        return q;
      }()) {}

std::unique_ptr<Drawable> StochasticTetrahedraRenderer::prepare(const Object& object,
                                                                const FrameContext& frame) const {
  return std::make_unique<StochasticTetrahedraDrawable>(
      detail::make_tet_volume_frame(object, frame, params_, *cache_,
                                    "StochasticTetrahedraRenderer"),
      frame, params_, pool_);
}

}  // namespace tsubu
