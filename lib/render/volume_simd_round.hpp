// The pieces of one round of the SIMD volume march (volume_simd_march.hpp),
// 8 rays in the lanes of AVX2 registers (internal; the lanes' state, set-up
// and hand-overs are in volume_simd_lanes.hpp): the grid's constants, a
// sample's position and cell, the prefetch, the classification, the colour,
// the compositing, the partial last step and the leap past a transparent
// cube of bricks (simd_past_brick). Each does the scalar march's float
// operations in the scalar order (same bytes); the marches themselves, which
// put these together, are in volume_simd_march.hpp.
#pragma once

#include <immintrin.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>

#include "render/march_values.hpp"
#include "render/volume_ray_integrator.hpp"
#include "render/volume_simd_lanes.hpp"
#include "render/volume_simd_ops.hpp"
#include "render/volume_simd_shade.hpp"

namespace tsubu::detail {

// The grid's, macro-cells' and transfer function's constants in lanes.
struct SimdGridLanes {
  __m256 ds, half, hix, hiy, hiz, vlo, vhi, vscale;
  __m256i cmx, cmy, cmz, sy, sz, gox, goy, goz, nbx, nby, byte, vlast, vnode_max[3];
  __m256d dds;
  const int* empty;         // the macro-cells' radii as 32-bit words (null: no skipping)
  const float* entry_rows;  // VolumeClassifier::entry_rows
  // VolumeLayout::Bricked (null: strided values): the bricks, their count per
  // axis, and whether a sample's brick is its macro-cell (same size).
  const float* bricks;
  __m256i bbx, bby;
  bool brick_is_macro;
  int sh;
  bool pairs;                   // float values with x-stride 1: corner pairs by 64-bit loads
  bool slab_x, slab_y, slab_z;  // the axes with two nodes or more
};

// bricked: whether the march reads vol.bricks (the exact unshaded march; the
// shaded one reads strided values for its gradients' stencil).
template <class T>
TSUBU_AVX2_INLINE SimdGridLanes simd_grid_lanes(const VolumeView<T, UniformMap>& vol,
                                                bool bricked = false) {
  const GridSampler<T>& g = vol.grid;
  const VolumeClassifier& cls = *vol.cls;
  SimdGridLanes G;
  G.ds = _mm256_set1_ps(vol.ds), G.half = _mm256_set1_ps(0.5f);
  G.hix = _mm256_set1_ps(g.hi.x), G.hiy = _mm256_set1_ps(g.hi.y), G.hiz = _mm256_set1_ps(g.hi.z);
  G.vlo = _mm256_set1_ps(cls.lo()), G.vhi = _mm256_set1_ps(cls.hi());
  G.vscale = _mm256_set1_ps(cls.scale());
  G.cmx = _mm256_set1_epi32(g.cell_max.x), G.cmy = _mm256_set1_epi32(g.cell_max.y);
  G.cmz = _mm256_set1_epi32(g.cell_max.z);
  G.sy = _mm256_set1_epi32(std::int32_t(g.stride_y));
  G.sz = _mm256_set1_epi32(std::int32_t(g.stride_z));
  G.gox = _mm256_set1_epi32(std::int32_t(g.ox)), G.goy = _mm256_set1_epi32(std::int32_t(g.oy));
  G.goz = _mm256_set1_epi32(std::int32_t(g.oz));
  G.nbx = _mm256_set1_epi32(vol.cells ? vol.cells->bricks.x : 0);
  G.nby = _mm256_set1_epi32(vol.cells ? vol.cells->bricks.y : 0);
  G.byte = _mm256_set1_epi32(0xff);
  G.vlast = _mm256_set1_epi32(cls.last() - 1);
  G.vnode_max[0] = _mm256_set1_epi32(std::max(g.dims.x - 1, 0));
  G.vnode_max[1] = _mm256_set1_epi32(std::max(g.dims.y - 1, 0));
  G.vnode_max[2] = _mm256_set1_epi32(std::max(g.dims.z - 1, 0));
  G.dds = _mm256_set1_pd(double(vol.ds));
  G.empty = reinterpret_cast<const int*>(vol.empty);
  G.entry_rows = cls.entry_rows();
  G.sh = vol.cells ? vol.cells->shift : 0;
  G.bricks = bricked && std::is_same_v<T, float> ? vol.bricks : nullptr;
  G.bbx = _mm256_set1_epi32(vol.brick_count.x), G.bby = _mm256_set1_epi32(vol.brick_count.y);
  G.brick_is_macro = G.bricks && vol.cells && vol.empty && G.sh == MarchBricks::kShift &&
                     vol.cells->bricks == vol.brick_count;
  G.pairs = std::is_same_v<T, float> && g.ox == 1;
  G.slab_x = g.dims.x > 1, G.slab_y = g.dims.y > 1, G.slab_z = g.dims.z > 1;
  return G;
}

// Sample k of each lane's ray (RayMarch::step): its distance, index-space
// position, cell (GridSampler::locate) and node index, whether its
// macro-cell is skipped (all ones) or not, and the macro-cell's Chebyshev
// radius (0 where it is not skipped).
struct SimdSampleAt {
  __m256 s, px, py, pz, fx, fy, fz;
  __m256i ix, iy, iz, base, empty, radius;
};

// RayMarch::step's distance and index-space position of the lanes' samples
// at kf (k + 1/2 for a full step): s = s0 + kf * ds, p = o + s * d.
// simd_sample_at and simd_past_brick's check both take it, so that the
// check sees the march's own positions.
struct SimdSamplePosition {
  __m256 s, p[3];
};
TSUBU_AVX2_INLINE __m256 simd_full_kf(const SimdGridLanes& G, __m256i k) {
  return _mm256_add_ps(_mm256_cvtepi32_ps(k), G.half);
}
TSUBU_AVX2_INLINE SimdSamplePosition simd_sample_position(const SimdLanes& L,
                                                          const SimdGridLanes& G, __m256 kf) {
  SimdSamplePosition q;
  q.s = _mm256_add_ps(simd_ldf(L.s0), _mm256_mul_ps(kf, G.ds));
  q.p[0] = _mm256_add_ps(simd_ldf(L.ox), _mm256_mul_ps(q.s, simd_ldf(L.dx)));
  q.p[1] = _mm256_add_ps(simd_ldf(L.oy), _mm256_mul_ps(q.s, simd_ldf(L.dy)));
  q.p[2] = _mm256_add_ps(simd_ldf(L.oz), _mm256_mul_ps(q.s, simd_ldf(L.dz)));
  return q;
}

// The first node of cells (ix, iy, iz) in MarchBricks (b: their bricks'
// numbers): b kBrick + the node within the brick.
TSUBU_AVX2_INLINE __m256i simd_brick_node(__m256i b, __m256i ix, __m256i iy, __m256i iz) {
  const __m256i m = _mm256_set1_epi32(MarchBricks::kCells - 1);
  const __m256i ly = _mm256_and_si256(iy, m);
  const __m256i local = _mm256_add_epi32(
      _mm256_add_epi32(_mm256_and_si256(ix, m),
                       _mm256_add_epi32(_mm256_slli_epi32(ly, MarchBricks::kShift), ly)),
      _mm256_mullo_epi32(_mm256_and_si256(iz, m),
                         _mm256_set1_epi32(std::int32_t(MarchBricks::kSlice))));
  return _mm256_add_epi32(
      _mm256_mullo_epi32(b, _mm256_set1_epi32(std::int32_t(MarchBricks::kBrick))), local);
}
// The bricks' numbers of cells (ix, iy, iz), brick edges 2^sh cells, nbx x
// nby bricks a layer.
TSUBU_AVX2_INLINE __m256i simd_brick_of(__m256i ix, __m256i iy, __m256i iz, int sh, __m256i nbx,
                                        __m256i nby) {
  return _mm256_add_epi32(
      _mm256_mullo_epi32(_mm256_add_epi32(_mm256_mullo_epi32(_mm256_srai_epi32(iz, sh), nby),
                                          _mm256_srai_epi32(iy, sh)),
                         nbx),
      _mm256_srai_epi32(ix, sh));
}

TSUBU_AVX2_INLINE SimdSampleAt simd_sample_at(const SimdLanes& L, const SimdGridLanes& G, __m256i k,
                                              __m256i tail) {
  SimdSampleAt p;
  const __m256 kf =
      _mm256_blendv_ps(simd_full_kf(G, k), simd_ldf(L.kf_tail), _mm256_castsi256_ps(tail));
  const SimdSamplePosition q = simd_sample_position(L, G, kf);
  p.s = q.s, p.px = q.p[0], p.py = q.p[1], p.pz = q.p[2];
  p.fx = simd_locate_axis(p.px, G.hix, G.cmx, p.ix);
  p.fy = simd_locate_axis(p.py, G.hiy, G.cmy, p.iy);
  p.fz = simd_locate_axis(p.pz, G.hiz, G.cmz, p.iz);
  p.empty = p.radius = _mm256_setzero_si256();
  __m256i brick = _mm256_setzero_si256();
  if (G.empty) {
    brick = simd_brick_of(p.ix, p.iy, p.iz, G.sh, G.nbx, G.nby);
    const __m256i e = _mm256_and_si256(_mm256_i32gather_epi32(G.empty, brick, 1), G.byte);
    p.radius = e;
    p.empty =
        _mm256_xor_si256(_mm256_cmpeq_epi32(e, _mm256_setzero_si256()), _mm256_set1_epi32(-1));
  }
  if (G.bricks) {
    // The macro-cell's number is the brick's where both are 16³ cells.
    if (!G.brick_is_macro)
      brick = simd_brick_of(p.ix, p.iy, p.iz, MarchBricks::kShift, G.bbx, G.bby);
    p.base = simd_brick_node(brick, p.ix, p.iy, p.iz);
  } else {
    p.base = _mm256_add_epi32(
        p.ix, _mm256_add_epi32(_mm256_mullo_epi32(p.iy, G.sy), _mm256_mullo_epi32(p.iz, G.sz)));
  }
  return p;
}

// The 4 rows of the cells whose first nodes are at `at` (the rows y + 1, z
// + 1 and both line_y, line_z and line_yz bytes on). Touches no value.
template <class T>
TSUBU_AVX2_INLINE void simd_prefetch_rows(const T* values, __m256i at, std::ptrdiff_t line_y,
                                          std::ptrdiff_t line_z, std::ptrdiff_t line_yz) {
  alignas(32) const T* p[8];
  simd_lane_pointers(values, at, p);
  for (int l = 0; l < 8; ++l) {
    const char* q = reinterpret_cast<const char*>(p[l]);
    _mm_prefetch(q, _MM_HINT_T0);
    _mm_prefetch(q + line_y, _MM_HINT_T0);
    _mm_prefetch(q + line_z, _MM_HINT_T0);
    _mm_prefetch(q + line_yz, _MM_HINT_T0);
  }
}

// Prefetches the cells `ahead` steps on of the lanes' samples at `base`:
// the loads of a round wait on memory otherwise (a 256³ float volume is far
// larger than the caches). The node `ahead` steps on is about base + pf_step
// (a per-ray offset, exact to a node per axis); a prefetch never faults, so
// nothing is clamped. Touches no value: the image does not depend on it.
template <class T>
TSUBU_AVX2_INLINE void simd_prefetch_cells(const T* values, SimdLanes& L, __m256i base,
                                           std::ptrdiff_t line_y, std::ptrdiff_t line_z,
                                           std::ptrdiff_t line_yz) {
  const __m256i at = _mm256_add_epi32(base, simd_ldi(L.pf_step));
  simd_sti(L.pf, at);
  simd_prefetch_rows(values, at, line_y, line_z, line_yz);
}

// simd_prefetch_cells for the bricked values (VolumeLayout::Bricked): the
// cells `ahead` (object distance) on along the lanes' rays from p, located
// as the march locates them (a node offset is no use across bricks), their 4
// rows. Touches no value.
TSUBU_AVX2_INLINE void simd_prefetch_bricks(const SimdGridLanes& G, const SimdLanes& L,
                                            const SimdSampleAt& p, __m256 ahead) {
  __m256i c[3];
  simd_locate_axis(_mm256_add_ps(p.px, _mm256_mul_ps(ahead, simd_ldf(L.dx))), G.hix, G.cmx, c[0]);
  simd_locate_axis(_mm256_add_ps(p.py, _mm256_mul_ps(ahead, simd_ldf(L.dy))), G.hiy, G.cmy, c[1]);
  simd_locate_axis(_mm256_add_ps(p.pz, _mm256_mul_ps(ahead, simd_ldf(L.dz))), G.hiz, G.cmz, c[2]);
  const __m256i at = simd_brick_node(
      simd_brick_of(c[0], c[1], c[2], MarchBricks::kShift, G.bbx, G.bby), c[0], c[1], c[2]);
  // The rows (y + 1, z) and (y + 1, z + 1) end a float later than they start.
  constexpr std::ptrdiff_t row = (MarchBricks::kRow + 1) * sizeof(float),
                           slice = MarchBricks::kSlice * sizeof(float);
  simd_prefetch_rows(G.bricks, at, row, slice, slice + row);
}

// The rows beyond the cells simd_prefetch_cells just prefetched (L.pf) that
// a shaded sample's interior gradient from the values reads
// (simd_value_node_gradient_batches): y - 1 and y + 2 at z and z + 1, z - 1
// and z + 2 at y and y + 1. Touches no value.
template <class T>
TSUBU_AVX2_INLINE void simd_prefetch_stencil(const T* values, const SimdLanes& L,
                                             std::ptrdiff_t line_y, std::ptrdiff_t line_z) {
  for (int l = 0; l < 8; ++l) {
    const char* q = reinterpret_cast<const char*>(values + L.pf[l]);
    _mm_prefetch(q - line_y, _MM_HINT_T0);
    _mm_prefetch(q - line_y + line_z, _MM_HINT_T0);
    _mm_prefetch(q + 2 * line_y, _MM_HINT_T0);
    _mm_prefetch(q + 2 * line_y + line_z, _MM_HINT_T0);
    _mm_prefetch(q - line_z, _MM_HINT_T0);
    _mm_prefetch(q - line_z + line_y, _MM_HINT_T0);
    _mm_prefetch(q + 2 * line_z, _MM_HINT_T0);
    _mm_prefetch(q + 2 * line_z + line_y, _MM_HINT_T0);
  }
}

// The lanes' rows of VolumeClassifier::entry_rows (entries ti and ti + 1):
// their pointers, and their 16-byte halves as 4 vectors, lane l's in the low
// and lane l + 4's in the high half of vector l.
struct SimdEntries {
  alignas(32) const float* p[8];
};
TSUBU_AVX2_INLINE void simd_entry_halves(const SimdEntries& e, int half, __m256 (&h)[4]) {
  for (int l = 0; l < 4; ++l)
    h[l] = _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_load_ps(e.p[l] + 4 * half)),
                                _mm_load_ps(e.p[l + 4] + 4 * half), 1);
}
// From halves (u, u', w, w'): the lanes' u and u' (second = false) or w and w'.
TSUBU_AVX2_INLINE void simd_entry_pair(const __m256 (&h)[4], bool second, __m256& x0, __m256& x1) {
  const __m256 t0 = second ? _mm256_unpackhi_ps(h[0], h[1]) : _mm256_unpacklo_ps(h[0], h[1]);
  const __m256 t1 = second ? _mm256_unpackhi_ps(h[2], h[3]) : _mm256_unpacklo_ps(h[2], h[3]);
  x0 = _mm256_shuffle_ps(t0, t1, _MM_SHUFFLE(1, 0, 1, 0));
  x1 = _mm256_shuffle_ps(t0, t1, _MM_SHUFFLE(3, 2, 3, 2));
}

// The value of the samples p in the lanes `sampling` and its opacity
// (VolumeClassifier::locate and opacity: table index ti, fraction tt,
// opacity a, before the partial last step's correction); returns the lanes
// with non-zero opacity (a NaN value has none). `cell`: the corners read;
// `rows`: the lanes' table rows (for simd_color).
template <class T>
TSUBU_AVX2_INLINE __m256i simd_classify(const GridSampler<T>& g, const SimdGridLanes& G,
                                        __m256i sampling, const SimdSampleAt& p, SimdCell& cell,
                                        __m256i& ti, __m256& tt, __m256& a, SimdEntries& rows) {
  const __m256i ones = _mm256_set1_epi32(-1), izero = _mm256_setzero_si256();
  // Float values: the corner pairs (x, x + 1) by 64-bit loads where x has
  // two nodes or more (Zen 3 runs them faster than the gathers).
  if constexpr (std::is_same_v<T, float>) {
    if (G.bricks)
      cell = simd_fetch_cell_pairs(G.bricks, p.base, MarchBricks::kRow, MarchBricks::kSlice);
    else if (G.pairs)
      cell = simd_fetch_cell_pairs(g.values, p.base, g.oy, g.oz);
    else
      cell = simd_fetch_cell(g.values, p.base, ones, G.gox, G.goy, G.goz, true);
  } else {
    cell = simd_fetch_cell(g.values, p.base, ones, G.gox, G.goy, G.goz, true);
  }
  const __m256 v = simd_interpolate(cell, p.fx, p.fy, p.fz);
  __m256i cand = sampling;
  if constexpr (std::is_floating_point_v<T>)
    cand = _mm256_and_si256(cand, _mm256_castps_si256(_mm256_cmp_ps(v, v, _CMP_ORD_Q)));
  // VolumeClassifier::locate (a NaN lane gets index 0: not a candidate).
  const __m256 vc = _mm256_min_ps(G.vhi, _mm256_max_ps(G.vlo, v));
  const __m256 tf = _mm256_mul_ps(_mm256_sub_ps(vc, G.vlo), G.vscale);
  ti = _mm256_max_epi32(_mm256_min_epi32(_mm256_cvttps_epi32(tf), G.vlast), izero);
  tt = _mm256_sub_ps(tf, _mm256_cvtepi32_ps(ti));
  // The table entries ti and ti + 1 of each lane: its row's first half.
  simd_lane_pointers(G.entry_rows, _mm256_slli_epi32(ti, 3), rows.p);
  __m256 h[4], e0, e1;
  simd_entry_halves(rows, 0, h);
  simd_entry_pair(h, false, e0, e1);
  a = simd_lerp(e0, e1, tt);
  return _mm256_and_si256(cand,
                          _mm256_castps_si256(_mm256_cmp_ps(a, _mm256_setzero_ps(), _CMP_GT_OQ)));
}

// The partial last step's opacity (VolumeClassifier::partial_opacity, scalar)
// in the lanes `th`; the others keep a.
TSUBU_AVX2_INLINE __m256 simd_partial_opacity(const VolumeClassifier& cls, SimdLanes& L, int th,
                                              __m256i ti, __m256 tt, __m256 a) {
  _mm256_store_ps(L.alpha, a);
  simd_sti(L.ti, ti);
  _mm256_store_ps(L.t, tt);
  for (int l = 0; l < 8; ++l)
    if (th >> l & 1)
      L.alpha[l] = cls.partial_opacity(VolumeClassifier::Lookup{L.ti[l], L.t[l]}, L.rem[l]);
  return simd_ldf(L.alpha);
}

// VolumeClassifier::color of the lanes' rows (simd_classify), lerped by tt.
TSUBU_AVX2_INLINE void simd_color(const SimdEntries& rows, __m256 tt, __m256& cr, __m256& cg,
                                  __m256& cb) {
  __m256 h[4], r0, r1, g0, g1, b0, b1;
  simd_entry_halves(rows, 0, h);
  simd_entry_pair(h, true, r0, r1);
  simd_entry_halves(rows, 1, h);
  simd_entry_pair(h, false, g0, g1);
  simd_entry_pair(h, true, b0, b1);
  cr = simd_lerp(r0, r1, tt), cg = simd_lerp(g0, g1, tt), cb = simd_lerp(b0, b1, tt);
}

// c += w v in the lanes of `mask`.
TSUBU_AVX2_INLINE void simd_add_weighted(float* c, __m256 w, __m256 v, __m256 mask) {
  _mm256_store_ps(
      c, _mm256_blendv_ps(simd_ldf(c), _mm256_add_ps(simd_ldf(c), _mm256_mul_ps(w, v)), mask));
}

// The first hit's distance: s in the lanes of `hmask` that have none yet.
TSUBU_AVX2_INLINE void simd_first_hit(SimdLanes& L, __m256 hmask, __m256 s) {
  const __m256 first = simd_ldf(L.first);
  _mm256_store_ps(
      L.first,
      _mm256_blendv_ps(
          first, s, _mm256_and_ps(hmask, _mm256_cmp_ps(first, _mm256_setzero_ps(), _CMP_LT_OQ))));
}

// integrate_exact's step for the lanes `hit` (opacity a, colour c, distance
// s) against the lanes' opacity A: w = (1 - A) α', C += w c, A += w, the
// first hit's distance. Returns the new A (C and first go to L).
TSUBU_AVX2_INLINE __m256 simd_composite_color(SimdLanes& L, __m256i hit, __m256 cr, __m256 cg,
                                              __m256 cb, __m256 a, __m256 s, __m256 A) {
  const __m256 hmask = _mm256_castsi256_ps(hit);
  const __m256 w = _mm256_mul_ps(_mm256_sub_ps(_mm256_set1_ps(1.0f), A), a);
  simd_add_weighted(L.r, w, cr, hmask);
  simd_add_weighted(L.g, w, cg, hmask);
  simd_add_weighted(L.b, w, cb, hmask);
  simd_first_hit(L, hmask, s);
  return _mm256_blendv_ps(A, _mm256_add_ps(A, w), hmask);
}

// The same with the colour from the lanes' table rows, lerped by tt.
TSUBU_AVX2_INLINE __m256 simd_composite(SimdLanes& L, const SimdEntries& rows, __m256i hit,
                                        __m256 tt, __m256 a, __m256 s, __m256 A) {
  __m256 cr, cg, cb;
  simd_color(rows, tt, cr, cg, cb);
  return simd_composite_color(L, hit, cr, cg, cb, a, s, A);
}

// The same step for a shaded march with a hit queue: the hits' classified
// colours and weights w = (1 - A) α' are queued (C += w c is added when the
// queue is shaded, SimdHitQueue::kFlushAt at a time), then A += w and the
// first hit's distance. Returns the new A.
template <class T>
TSUBU_AVX2_INLINE __m256 simd_composite_queued(const VolumeView<T, UniformMap>& vol,
                                               SimdHitQueue& q, SimdLanes& L,
                                               const SimdEntries& rows, __m256i hit, __m256 tt,
                                               __m256 a, const SimdSampleAt& p, __m256 A,
                                               const __m256i* vin_max) {
  __m256 cr, cg, cb;
  simd_color(rows, tt, cr, cg, cb);
  const __m256 hmask = _mm256_castsi256_ps(hit);
  const __m256 w = _mm256_mul_ps(_mm256_sub_ps(_mm256_set1_ps(1.0f), A), a);
  simd_queue_hits(q, simd_bits(hit), p.px, p.py, p.pz, p.s, cr, cg, cb, w);
  if (q.count >= SimdHitQueue::kFlushAt)
    simd_flush_hits(vol, q, SimdHitQueue::kFlushAt, L, vin_max);
  simd_first_hit(L, hmask, p.s);
  return _mm256_blendv_ps(A, _mm256_add_ps(A, w), hmask);
}

// RayMarch::past_brick in lanes for the samples in cells (ix, iy, iz) whose
// macro-cells have Chebyshev radius r, the march at sample k, in the lanes
// `skip` (the others' results are not used): where the ray leaves the node
// box of the radius's cube (slab_exit), then the first sample past it, at
// least k + 1, brought back while the last sample it skips is outside the
// box (sample_within).
TSUBU_AVX2_INLINE __m256i simd_past_brick(const SimdLanes& L, const SimdGridLanes& G, __m256i ix,
                                          __m256i iy, __m256i iz, __m256i r, __m256i k,
                                          __m256i skip) {
  const int sh = G.sh;
  __m256 lo[3], hi[3];
  simd_cube_range(ix, r, sh, G.vnode_max[0], lo[0], hi[0]);
  simd_cube_range(iy, r, sh, G.vnode_max[1], lo[1], hi[1]);
  simd_cube_range(iz, r, sh, G.vnode_max[2], lo[2], hi[2]);
  __m256 exit = _mm256_set1_ps(std::numeric_limits<float>::infinity());
  if (G.slab_x) exit = simd_slab_exit(exit, lo[0], hi[0], L.ox, L.ivx);
  if (G.slab_y) exit = simd_slab_exit(exit, lo[1], hi[1], L.oy, L.ivy);
  if (G.slab_z) exit = simd_slab_exit(exit, lo[2], hi[2], L.oz, L.ivz);
  const __m256 rel = _mm256_sub_ps(exit, simd_ldf(L.s0));
  const __m256i nfull = simd_ldi(L.nf);
  const __m128i k_lo =
      simd_next_k(G.dds, _mm256_castps256_ps128(rel), _mm256_castsi256_si128(nfull));
  const __m128i k_hi =
      simd_next_k(G.dds, _mm256_extractf128_ps(rel, 1), _mm256_extracti128_si256(nfull, 1));
  __m256i kn = _mm256_max_epi32(_mm256_add_epi32(k, _mm256_set1_epi32(1)),
                                _mm256_inserti128_si256(_mm256_castsi128_si256(k_lo), k_hi, 1));
  // The last sample skipped, kn - 1 (never the partial one: kn <= n_full),
  // at RayMarch::step's position and GridSampler::locate's clamp, must lie
  // in the box (positions are monotone along the ray, so then every sample
  // skipped does); rounding of the exit can put it a little outside.
  const __m256 his[3] = {G.hix, G.hiy, G.hiz};
  for (;;) {
    const __m256i j = _mm256_sub_epi32(kn, _mm256_set1_epi32(1));
    const __m256i check = _mm256_and_si256(skip, _mm256_cmpgt_epi32(j, k));
    if (simd_bits(check) == 0) break;
    const SimdSamplePosition q = simd_sample_position(L, G, simd_full_kf(G, j));
    __m256 out = _mm256_setzero_ps();
    for (int a = 0; a < 3; ++a) {
      const __m256 x = simd_clamp_axis(q.p[a], his[a]);
      out = _mm256_or_ps(out, _mm256_or_ps(_mm256_cmp_ps(x, lo[a], _CMP_LT_OQ),
                                           _mm256_cmp_ps(x, hi[a], _CMP_GT_OQ)));
    }
    const __m256i bad = _mm256_and_si256(check, _mm256_castps_si256(out));
    if (simd_bits(bad) == 0) break;
    kn = _mm256_add_epi32(kn, bad);  // -1 in the lanes outside
  }
  return kn;
}

}  // namespace tsubu::detail
