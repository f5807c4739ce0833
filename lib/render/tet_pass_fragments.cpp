#include "render/tet_pass_fragments.hpp"

#include <optional>
#include <vector>

namespace tsubu::detail {

TetPassFragments gather_pass_fragments(const TetVolumeFrame& f, const TetMeshFootprint& footprint,
                                       std::uint64_t seed, std::uint32_t object,
                                       std::uint32_t passes, bool with_cells,
                                       const Threading& threading, TetPassFragments reuse) {
  TetPassFragments out = std::move(reuse);
  const int w = f.cam.width, h = f.cam.height;
  out.passes = passes;
  out.pixels = std::size_t(w) * std::size_t(h);
  const std::size_t n = out.pixels * passes;
  if (out.fragment_capacity < n) {
    out.fragments.reset();  // free the old array before allocating the new one
    out.fragments.reset(new TetFragment[n]);
    out.fragment_capacity = n;
  }
  if (with_cells && out.cell_capacity < n) {
    out.cells.reset();
    out.cells.reset(new std::uint32_t[n]);
    out.cell_capacity = n;
  }
  TetFragment* frags = out.fragments.get();
  std::uint32_t* cells = with_cells ? out.cells.get() : nullptr;
  const std::size_t pixels = out.pixels;
  // Rows in parallel; a row range's pixels walked eight at a time (four
  // without AVX2), one in each lane (walk_rays_in_lanes).
  parallel_for(std::size_t(h), 4, threading, [&](std::size_t y0, std::size_t y1) {
    if (passes == 0) return;
    // No fragment in any pass: a pixel whose ray misses the mesh.
    const auto none = [&](std::size_t index) {
      for (std::uint32_t k = 0; k < passes; ++k)
        frags[std::size_t(k) * pixels + index] = TetFragment{INFINITY, 0.0f};
    };
    const auto cover = footprint.cover(0, int(y0), w, int(y1));
    if (cover == TetMeshFootprint::Cover::None) {
      for (std::size_t i = y0 * std::size_t(w); i < y1 * std::size_t(w); ++i) none(i);
      return;
    }
    const bool test = cover == TetMeshFootprint::Cover::Some;
    std::vector<std::uint32_t> orders(std::size_t(kTetWideLanes) * passes);
    EntryHint hint;  // the previous pixel's entry face
    const Tile rows{0, int(y0), w, int(y1), 0};
    struct Pixel : TetLanePixel {
      std::optional<PassFragmentSampler> sampler;
      std::size_t index = 0;
    };
    Pixel lanes[kTetWideLanes];
    walk_rays_in_lanes<kTetWideLanes>(
        *f.mesh, int(y1 - y0) * w,
        [&](int lane, int i, TetRayStart& r) {
          const int x = i % w, y = int(y0) + i / w;
          if (test && !footprint.may_meet(x, y)) {
            none(std::size_t(y) * std::size_t(w) + std::size_t(x));
            return false;
          }
          Pixel& p = lanes[lane];
          f.start_lane(rows, i, p);
          p.index = std::size_t(p.y) * std::size_t(w) + std::size_t(p.x);
          p.sampler.emplace(f, RandomStream(seed, 0, std::uint32_t(p.index), object), passes,
                            &orders[std::size_t(lane) * passes]);
          p.moved = f.ray_start(p.o, p.d, INFINITY, r, p.back);
          return true;
        },
        [&](int lane, const TetSegment& segment) {
          Pixel& p = lanes[lane];
          TetSegment s = segment;
          if (!f.lane_segment(p, s)) return true;
          const std::size_t pixel = p.index;
          auto on_fragment = [&](std::uint32_t pass, float t, float u, std::uint32_t cell) {
            const std::size_t i = std::size_t(pass) * pixels + pixel;
            frags[i] = TetFragment{t, u};
            if (cells) cells[i] = cell;
          };
          return p.sampler->segment(s, on_fragment);
        },
        [&](int lane, int) {
          // The passes the light went through: order[found, passes) after the walk.
          const Pixel& p = lanes[lane];
          const std::uint32_t* order = &orders[std::size_t(lane) * passes];
          for (std::uint32_t k = p.sampler->found(); k < passes; ++k)
            frags[std::size_t(order[k]) * pixels + p.index] = TetFragment{INFINITY, 0.0f};
        },
        &hint);
  });
  return out;
}

}  // namespace tsubu::detail
