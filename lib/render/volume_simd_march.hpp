// The exact march of volume_ray_integrator.hpp (RayMarch::step and the
// compositing of integrate_exact) for a uniform grid, run for 8 rays at once
// in the lanes of AVX2 registers: trilinear fetch (float values: corner pairs
// by 64-bit loads; other types by gathers), the transfer function's entry
// pairs by 64-bit loads from its tables, compositing and termination per lane.
// A lane whose ray ends takes the next ray of the tile, so the lanes stay
// full while rays end at different depths. Unshaded, each round takes two
// samples of each lane's ray, the two the scalar march visits next: k and
// k + 1, or k's leap's landing where k is in a transparent cube of bricks
// (march_exact_simd_pairs); shaded, one (march_exact_simd). Internal to the
// library.
//
// Same bytes as the scalar march. Every lane runs the scalar code's float
// operations in the scalar code's order (no reassociation; the target is
// "avx2" without "fma", so nothing can be contracted into a fused
// multiply-add, and the project builds with -ffp-contract=off as well); the
// rare cases call the scalar code itself: the partial last step
// (VolumeClassifier::partial_opacity) and a gradient near a face
// (GridSampler::gradient); a leap past a transparent cube of bricks is
// simd_past_brick, RayMarch::past_brick's operations in lanes. With VolumeGradient::NodeDifferences
// the gradient comes from the cached node gradients (simd_node_gradient, the operations of
// interpolate_gradient) in every cell, from the float values themselves in interior cells
// (simd_value_node_gradient); those hits are queued and shaded 24 at a time (simd_queue_hits,
// simd_flush_hits: only the opacity decides termination, and each ray's w c are added in sample
// order). VolumeSimd.* in tests/render/volume_simd_test.cpp compare the two paths byte for byte.
//
// The round's pieces (fetch, classification, compositing, leaps) are in
// volume_simd_round.hpp (the lanes' state and hand-overs in volume_simd_lanes.hpp); this
// file puts them together into the two marches.
#pragma once

#include <immintrin.h>

#include "render/volume_simd_round.hpp"

namespace tsubu::detail {

// Marches every ray `next` gives (next(State&, SimdLanes&, lane) starts the
// next ray of the tile: into the lane itself, or into the state's `march`, a
// RayMarch<T, UniformMap> begun on it, and `ray`, its VolumeRay; see
// simd_load_lane) and hands each ray's composite to
// finish(State&, const Composite&). st_all has 16 states, one per lane.
// The grid's node count must fit in int32 (the caller checks).
// prefetch_steps: how many steps ahead of each lane's sample its cells are
// prefetched (0: none). The shaded march, one sample of each ray per round
// (the unshaded frames take march_exact_simd_pairs below).
template <class T, class State, class Next, class Finish>
TSUBU_AVX2 void march_exact_simd(const VolumeView<T, UniformMap>& vol, float termination,
                                 int prefetch_steps, State* st_all, Next&& next, Finish&& finish) {
  // Two groups of 8 lanes, stepped one after the other in each round: their
  // gathers are independent, so the core overlaps one group's memory
  // latency with the other's work (one group alone waits on its gathers).
  constexpr int kGroups = 2;
  SimdLanes lanes[kGroups]{};
  // With node gradients the hits are queued and shaded 24 at a time
  // (simd_queue_hits); the sample-difference gradient shades in the round.
  const bool queued = vol.node_gradients != nullptr;
  SimdHitQueue queue[kGroups]{};
  const float pf_ahead = float(prefetch_steps) * vol.ds;
  simd_load_groups<true>(vol, termination, pf_ahead, lanes, st_all, next, finish);

  const GridSampler<T>& g = vol.grid;
  const VolumeClassifier& cls = *vol.cls;
  const SimdGridLanes G = simd_grid_lanes(vol);
  const __m256 zero = _mm256_setzero_ps();
  const __m256i sy = G.sy, sz = G.sz;
  const __m256i ones = _mm256_set1_epi32(-1), izero = _mm256_setzero_si256();
  const __m256 vterm = _mm256_set1_ps(termination);
  // cell_gradient's interior: 1 <= i and i + 3 <= n, i.e. i < n - 2.
  const __m256i vin_max[3] = {_mm256_set1_epi32(g.dims.x - 2), _mm256_set1_epi32(g.dims.y - 2),
                              _mm256_set1_epi32(g.dims.z - 2)};
  const float ahead = pf_ahead;
  const std::ptrdiff_t line_y = g.oy * std::ptrdiff_t(sizeof(T)),
                       line_z = g.oz * std::ptrdiff_t(sizeof(T)), line_yz = line_y + line_z;
  const NodeGradients* ng = vol.node_gradients;
  // Their prefetch is for the gradient cache's reads: none in interior cells
  // where the shading takes the gradients from the values.
  const glm::vec4* grad_base =
      ng && g.dims.x > 1 && !simd_values_give_node_gradients(g) ? ng->g.data() : nullptr;
  const std::ptrdiff_t grad_y = ng ? ng->oy * std::ptrdiff_t(sizeof(glm::vec4)) : 0,
                       grad_z = ng ? ng->oz * std::ptrdiff_t(sizeof(glm::vec4)) : 0;

  for (int live = kGroups; live > 0;) {
    live = 0;
    for (int grp = 0; grp < kGroups; ++grp) {
      SimdLanes& L = lanes[grp];
      State* st = st_all + 8 * grp;
      const __m256i k = simd_ldi(L.k), n = simd_ldi(L.n);
      const __m256i active = _mm256_cmpgt_epi32(n, k);
      if (simd_bits(active) == 0) continue;
      ++live;
      // RayMarch::step: the sample's distance, index-space position, cell
      // and macro-cell.
      const __m256i tail = _mm256_cmpeq_epi32(k, simd_ldi(L.nf));
      const SimdSampleAt at = simd_sample_at(L, G, k, tail);
      const __m256 s = at.s, px = at.px, py = at.py, pz = at.pz, fx = at.fx, fy = at.fy, fz = at.fz;
      const __m256i ix = at.ix, iy = at.iy, iz = at.iz, base = at.base;
      const __m256i skip = _mm256_and_si256(at.empty, active);
      const __m256i sampling = _mm256_andnot_si256(skip, active);
      simd_sti(L.k, _mm256_sub_epi32(k, sampling));
      if (ahead > 0.0f) {
        simd_prefetch_cells(g.values, L, base, line_y, line_z, line_yz);
        // The node gradients of the same cells (same node index when x has
        // two nodes or more): shaded samples read them.
        if (grad_base) {
          for (int l = 0; l < 8; ++l) {
            const char* q = reinterpret_cast<const char*>(grad_base + L.pf[l]);
            _mm_prefetch(q, _MM_HINT_T0);
            _mm_prefetch(q + grad_y, _MM_HINT_T0);
            _mm_prefetch(q + grad_z, _MM_HINT_T0);
            _mm_prefetch(q + grad_y + grad_z, _MM_HINT_T0);
          }
        }
      }
      // The value and its opacity; nothing is fetched when every lane skips
      // its macro-cell.
      SimdCell cell;
      SimdEntries rows;
      __m256i ti = izero, hit = izero;
      __m256 tt = zero, a = zero;
      if (simd_bits(sampling)) hit = simd_classify(g, G, sampling, at, cell, ti, tt, a, rows);
      const int hm = simd_bits(hit);
      __m256i term = izero;
      if (hm) {
        if (const int th = hm & simd_bits(tail)) a = simd_partial_opacity(cls, L, th, ti, tt, a);
        // integrate_exact: w = (1 - A) α', C += w c (queued: when the hits
        // are shaded), A += w.
        const __m256 A = simd_ldf(L.a);
        __m256 An;
        if (queued) {
          An = simd_composite_queued(vol, queue[grp], L, rows, hit, tt, a, at, A, vin_max);
        } else {
          __m256 cr, cg, cb;
          simd_color(rows, tt, cr, cg, cb);
          simd_shade_round(vol, L, hit, hm, s, px, py, pz, fx, fy, fz, ix, iy, iz, base, cell, sy,
                           sz, vin_max, cr, cg, cb);
          An = simd_composite_color(L, hit, cr, cg, cb, a, s, A);
        }
        _mm256_store_ps(L.a, An);
        term = _mm256_and_si256(hit, _mm256_castps_si256(_mm256_cmp_ps(An, vterm, _CMP_GE_OQ)));
      }
      if (simd_bits(skip))
        simd_sti(L.k,
                 _mm256_blendv_epi8(simd_ldi(L.k),
                                    simd_past_brick(L, G, ix, iy, iz, at.radius, k, skip), skip));
      // Rays done: terminated, or no sample left.
      const __m256i more = _mm256_cmpgt_epi32(n, simd_ldi(L.k));
      const int dm =
          simd_bits(_mm256_and_si256(active, _mm256_or_si256(term, _mm256_xor_si256(more, ones))));
      if (dm && queued && queue[grp].count)
        simd_flush_hits(vol, queue[grp], queue[grp].count, L, vin_max);
      simd_finish_lanes<true>(vol, termination, pf_ahead, L, st, dm, next, finish);
    }
  }
}

// The unshaded exact march with two samples of each lane's ray per round: k
// and k1, the one the scalar march visits next (k + 1, or where k's
// macro-cell is skipped, the landing of its leap, so that a skip does not
// waste the round's second sample): one round's bookkeeping (termination,
// refill, loop control) for two samples, whose fetches are independent.
// Sample k1 counts only where k did not end the ray and k1 < n. Both are
// composited in the lane in sample order (the scalar operations in their
// order), so the bytes are the scalar march's. Same arguments as
// march_exact_simd. Shaded (node gradients whose interior cells come from
// float values, so nothing of the gradient cache is prefetched): each
// sample's hits are queued as in march_exact_simd, k's before k1's, and
// shaded SimdHitQueue::kFlushAt (24) at a time.
template <bool Shaded, class T, class State, class Next, class Finish>
TSUBU_AVX2 void march_exact_simd_pairs(const VolumeView<T, UniformMap>& vol, float termination,
                                       int prefetch_steps, State* st_all, Next&& next,
                                       Finish&& finish) {
  constexpr int kGroups = 2;
  SimdLanes lanes[kGroups]{};
  // Shaded: the hits are queued and shaded 24 at a time, as in march_exact_simd.
  SimdHitQueue queue[kGroups]{};
  const __m256i vin_max[3] = {_mm256_set1_epi32(vol.grid.dims.x - 2),
                              _mm256_set1_epi32(vol.grid.dims.y - 2),
                              _mm256_set1_epi32(vol.grid.dims.z - 2)};
  const float pf_ahead = float(prefetch_steps) * vol.ds;
  simd_load_groups<Shaded>(vol, termination, pf_ahead, lanes, st_all, next, finish);
  const GridSampler<T>& g = vol.grid;
  const VolumeClassifier& cls = *vol.cls;
  // Unshaded, the cells come from the bricks where the view has them.
  const SimdGridLanes G = simd_grid_lanes(vol, !Shaded);
  const __m256 zero = _mm256_setzero_ps();
  const __m256i ones = _mm256_set1_epi32(-1), izero = _mm256_setzero_si256(),
                ione = _mm256_set1_epi32(1);
  const __m256 vahead = _mm256_set1_ps(pf_ahead);
  const __m256 vterm = _mm256_set1_ps(termination);
  const float ahead = pf_ahead;
  const std::ptrdiff_t line_y = g.oy * std::ptrdiff_t(sizeof(T)),
                       line_z = g.oz * std::ptrdiff_t(sizeof(T)), line_yz = line_y + line_z;

  for (int live = kGroups; live > 0;) {
    live = 0;
    for (int grp = 0; grp < kGroups; ++grp) {
      SimdLanes& L = lanes[grp];
      State* st = st_all + 8 * grp;
      const __m256i k = simd_ldi(L.k), n = simd_ldi(L.n);
      const __m256i active = _mm256_cmpgt_epi32(n, k);
      if (simd_bits(active) == 0) continue;
      ++live;
      const __m256i nf = simd_ldi(L.nf);
      const __m256i tail0 = _mm256_cmpeq_epi32(k, nf);
      const SimdSampleAt p0 = simd_sample_at(L, G, k, tail0);
      const __m256i skip0 = _mm256_and_si256(p0.empty, active);
      const __m256i samp0 = _mm256_andnot_si256(p0.empty, active);
      // The second sample k1 is the one the scalar march visits after k:
      // k + 1, or where k's macro-cell is skipped, the landing of its leap
      // (RayMarch::past_brick); it exists where k1 < n.
      __m256i k1 = _mm256_add_epi32(k, ione);
      if (simd_bits(skip0))
        k1 = _mm256_blendv_epi8(k1, simd_past_brick(L, G, p0.ix, p0.iy, p0.iz, p0.radius, k, skip0),
                                skip0);
      const __m256i tail1 = _mm256_cmpeq_epi32(k1, nf);
      const SimdSampleAt p1 = simd_sample_at(L, G, k1, tail1);
      const __m256i valid1 = _mm256_and_si256(active, _mm256_cmpgt_epi32(n, k1));
      const __m256i skip1 = _mm256_and_si256(p1.empty, valid1);
      const __m256i samp1 = _mm256_andnot_si256(p1.empty, valid1);
      if (ahead > 0.0f) {
        if (G.bricks) {
          simd_prefetch_bricks(G, L, p0, vahead);
        } else {
          simd_prefetch_cells(g.values, L, p0.base, line_y, line_z, line_yz);
          // Shaded, the hits' gradients read the rows around the cells too.
          if constexpr (Shaded) simd_prefetch_stencil(g.values, L, line_y, line_z);
        }
      }
      __m256i ti0 = izero, ti1 = izero;
      __m256 tt0 = zero, tt1 = zero, a0 = zero, a1 = zero;
      SimdCell cell;
      SimdEntries rows0, rows1;
      const __m256i hit0 =
          simd_bits(samp0) ? simd_classify(g, G, samp0, p0, cell, ti0, tt0, a0, rows0) : izero;
      __m256i hit1 =
          simd_bits(samp1) ? simd_classify(g, G, samp1, p1, cell, ti1, tt1, a1, rows1) : izero;
      __m256i term = izero;
      if (simd_bits(_mm256_or_si256(hit0, hit1))) {
        if (const int th = simd_bits(_mm256_and_si256(hit0, tail0)))
          a0 = simd_partial_opacity(cls, L, th, ti0, tt0, a0);
        if (const int th = simd_bits(_mm256_and_si256(hit1, tail1)))
          a1 = simd_partial_opacity(cls, L, th, ti1, tt1, a1);
        // integrate_exact: w = (1 - A) α', C += w c, A += w; sample k, then
        // (where k did not end the ray) k1.
        __m256 A = simd_ldf(L.a);
        if (simd_bits(hit0)) {
          if constexpr (Shaded)
            A = simd_composite_queued(vol, queue[grp], L, rows0, hit0, tt0, a0, p0, A, vin_max);
          else
            A = simd_composite(L, rows0, hit0, tt0, a0, p0.s, A);
          term = _mm256_and_si256(hit0, _mm256_castps_si256(_mm256_cmp_ps(A, vterm, _CMP_GE_OQ)));
          hit1 = _mm256_andnot_si256(term, hit1);
        }
        if (simd_bits(hit1)) {
          if constexpr (Shaded)
            A = simd_composite_queued(vol, queue[grp], L, rows1, hit1, tt1, a1, p1, A, vin_max);
          else
            A = simd_composite(L, rows1, hit1, tt1, a1, p1.s, A);
          term = _mm256_or_si256(
              term,
              _mm256_and_si256(hit1, _mm256_castps_si256(_mm256_cmp_ps(A, vterm, _CMP_GE_OQ))));
        }
        _mm256_store_ps(L.a, A);
      }
      // The next sample: k1 + 1 where k1 was taken, past k1's leap where its
      // macro-cell was skipped, k1 where it does not exist (k1 >= n); lanes
      // without a ray keep k.
      __m256i kn = _mm256_sub_epi32(k1, samp1);
      if (simd_bits(skip1))
        kn = _mm256_blendv_epi8(
            kn, simd_past_brick(L, G, p1.ix, p1.iy, p1.iz, p1.radius, k1, skip1), skip1);
      kn = _mm256_blendv_epi8(k, kn, active);
      simd_sti(L.k, kn);
      // Rays done: terminated, or no sample left.
      const __m256i more = _mm256_cmpgt_epi32(n, kn);
      const int dm =
          simd_bits(_mm256_and_si256(active, _mm256_or_si256(term, _mm256_xor_si256(more, ones))));
      if constexpr (Shaded)
        if (dm && queue[grp].count) simd_flush_hits(vol, queue[grp], queue[grp].count, L, vin_max);
      simd_finish_lanes<Shaded>(vol, termination, pf_ahead, L, st, dm, next, finish);
    }
  }
}

}  // namespace tsubu::detail
