// The exact march of volume_ray_integrator.hpp (RayMarch::step and the
// compositing of integrate_exact) for a uniform grid, run for 8 rays at once
// in the lanes of AVX2 registers: trilinear fetch (float values: corner pairs
// by 64-bit loads; other types by gathers), the transfer function's entry
// pairs by 64-bit loads from its tables, compositing and termination per lane.
// A lane whose ray ends takes the next ray of the tile, so the lanes stay
// full while rays end at different depths. Internal to the library.
//
// Same bytes as the scalar march. Every lane runs the scalar code's float
// operations in the scalar code's order (no reassociation; the target is
// "avx2" without "fma", so nothing can be contracted into a fused
// multiply-add, and the project builds with -ffp-contract=off as well); the
// rare cases call the scalar code itself: a skipped macro-cell
// (RayMarch::past_brick), the partial last step
// (VolumeClassifier::partial_opacity) and a gradient near a face
// (GridSampler::gradient). With VolumeGradient::NodeDifferences the gradient
// comes from the cached node gradients (simd_node_gradient, the operations
// of interpolate_gradient) in every cell, from the float values themselves
// in interior cells (simd_value_node_gradient); those hits are queued and
// shaded 8 at a time (simd_queue_hits, simd_flush_hits: only the opacity
// decides termination, and each ray's w c are added in sample order).
// VolumeSimd.* in tests/render/volume_simd_test.cpp compare the two paths
// byte for byte.
#pragma once

#include <immintrin.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>

#include "render/volume_ray_integrator.hpp"
#include "render/volume_simd_ops.hpp"
#include "render/volume_simd_shade.hpp"

namespace tsubu::detail {

// Per-lane state of the 8 rays in flight.
struct alignas(32) SimdLanes {
  float ox[8], oy[8], oz[8], dx[8], dy[8], dz[8];  // index-space ray
  float ivx[8], ivy[8], ivz[8];                    // 1 / d per axis
  float s0[8], rem[8], kf_tail[8];
  std::int32_t k[8], n[8], nf[8];  // sample, samples, full steps
  float r[8], g[8], b[8], a[8], first[8];
  // Scratch for the lanes that go back to scalar code.
  float s[8], px[8], py[8], pz[8], fx[8], fy[8], fz[8], t[8], alpha[8];
  std::int32_t ix[8], iy[8], iz[8], ti[8], pf[8];
  std::int32_t pf_step[8];  // node offset of the cell `ahead` steps on
  float cr[8], cg[8], cb[8], gx[8], gy[8], gz[8];
  // Shading: the object-space ray and the world view direction.
  float rox[8], roy[8], roz[8], rdx[8], rdy[8], rdz[8], vdx[8], vdy[8], vdz[8];
};

// Marches every ray `next` gives (next(State&) starts the next ray of the
// tile into the state and returns false when there is none) and hands each
// ray's composite to finish(State&, const Composite&). State has `march`
// (a RayMarch<T, UniformMap> begun on the ray) and `ray` (its VolumeRay);
// st_all has 16 of them, one per lane.
// The grid's node count must fit in int32 (the caller checks).
// prefetch_steps: how many steps ahead of each lane's sample its cells are
// prefetched (0: none).
template <bool Shaded, class T, class State, class Next, class Finish>
TSUBU_AVX2 void march_exact_simd(const VolumeView<T, UniformMap>& vol, float termination,
                                 int prefetch_steps, State* st_all, Next&& next, Finish&& finish) {
  // Two groups of 8 lanes, stepped one after the other in each round: their
  // gathers are independent, so the core overlaps one group's memory
  // latency with the other's work (one group alone waits on its gathers).
  constexpr int kGroups = 2;
  SimdLanes lanes[kGroups]{};
  // With node gradients the hits are queued and shaded 8 at a time
  // (simd_queue_hits); the sample-difference gradient shades in the round.
  const bool queued = Shaded && vol.node_gradients;
  SimdHitQueue queue[kGroups]{};
  const float pf_ahead = float(prefetch_steps) * vol.ds;
  const auto reset = [&](SimdLanes& L, int l) {
    L.k[l] = L.n[l] = L.nf[l] = 0;
    L.r[l] = L.g[l] = L.b[l] = L.a[l] = 0.0f;
    L.first[l] = -1.0f;
  };
  // Fills lane l with the next ray that has samples (rays too long for an
  // int32 sample count run the scalar march here).
  const auto load = [&](SimdLanes& L, State* st, int l) {
    reset(L, l);
    while (next(st[l])) {
      const auto& m = st[l].march;
      if (m.count() == 0) {
        finish(st[l], Composite{});
        continue;
      }
      if (m.count() >= (std::int64_t(1) << 30)) {
        finish(st[l], integrate_exact<Shaded>(vol, st[l].ray, termination));
        continue;
      }
      const auto& r = m.map_ray();
      L.ox[l] = r.o.x, L.oy[l] = r.o.y, L.oz[l] = r.o.z;
      L.dx[l] = r.d.x, L.dy[l] = r.d.y, L.dz[l] = r.d.z;
      L.ivx[l] = r.inv_d.x, L.ivy[l] = r.inv_d.y, L.ivz[l] = r.inv_d.z;
      const VolumeRay& vr = st[l].ray;
      L.rox[l] = vr.origin.x, L.roy[l] = vr.origin.y, L.roz[l] = vr.origin.z;
      L.rdx[l] = vr.direction.x, L.rdy[l] = vr.direction.y, L.rdz[l] = vr.direction.z;
      L.vdx[l] = vr.view_dir.x, L.vdy[l] = vr.view_dir.y, L.vdz[l] = vr.view_dir.z;
      L.s0[l] = m.s0();
      L.rem[l] = m.remainder();
      L.k[l] = std::int32_t(m.k());
      L.n[l] = std::int32_t(m.count());
      L.nf[l] = std::int32_t(m.full_steps());
      // RayMarch::step's tail sample: float(n_full) + 0.5 rem.
      L.kf_tail[l] = float(L.nf[l]) + 0.5f * L.rem[l];
      const auto node_step = [&](float d, std::ptrdiff_t o) {
        return std::int32_t(std::lround(pf_ahead * d)) * std::int32_t(o);
      };
      L.pf_step[l] = node_step(r.d.x, vol.grid.ox) + node_step(r.d.y, vol.grid.oy) +
                     node_step(r.d.z, vol.grid.oz);
      return;
    }
  };
  for (int grp = 0; grp < kGroups; ++grp)
    for (int l = 0; l < 8; ++l) load(lanes[grp], st_all + 8 * grp, l);

  const GridSampler<T>& g = vol.grid;
  const VolumeClassifier& cls = *vol.cls;
  const __m256 zero = _mm256_setzero_ps(), half = _mm256_set1_ps(0.5f), one = _mm256_set1_ps(1.0f);
  const __m256 ds = _mm256_set1_ps(vol.ds);
  const __m256 hix = _mm256_set1_ps(g.hi.x), hiy = _mm256_set1_ps(g.hi.y),
               hiz = _mm256_set1_ps(g.hi.z);
  const __m256i cmx = _mm256_set1_epi32(g.cell_max.x), cmy = _mm256_set1_epi32(g.cell_max.y),
                cmz = _mm256_set1_epi32(g.cell_max.z);
  const __m256i sy = _mm256_set1_epi32(std::int32_t(g.stride_y)),
                sz = _mm256_set1_epi32(std::int32_t(g.stride_z));
  const __m256i gox = _mm256_set1_epi32(std::int32_t(g.ox)),
                goy = _mm256_set1_epi32(std::int32_t(g.oy)),
                goz = _mm256_set1_epi32(std::int32_t(g.oz));
  const __m256i ones = _mm256_set1_epi32(-1), izero = _mm256_setzero_si256();
  const __m256 vlo = _mm256_set1_ps(cls.lo()), vhi = _mm256_set1_ps(cls.hi());
  const __m256 vscale = _mm256_set1_ps(cls.scale());
  const __m256i vlast = _mm256_set1_epi32(cls.last() - 1), ione = _mm256_set1_epi32(1);
  const float* alpha_tab = cls.alpha_table().data();
  const float* color_tab = cls.color_floats();
  const __m256 vterm = _mm256_set1_ps(termination);
  const int sh = vol.cells ? vol.cells->shift : 0;
  const __m256i nbx = _mm256_set1_epi32(vol.cells ? vol.cells->bricks.x : 0),
                nby = _mm256_set1_epi32(vol.cells ? vol.cells->bricks.y : 0);
  const __m256i byte = _mm256_set1_epi32(0xff);
  const int* empty = reinterpret_cast<const int*>(vol.empty);
  // cell_gradient's interior: 1 <= i and i + 3 <= n, i.e. i < n - 2.
  const __m256i vin_max[3] = {_mm256_set1_epi32(g.dims.x - 2), _mm256_set1_epi32(g.dims.y - 2),
                              _mm256_set1_epi32(g.dims.z - 2)};
  const __m256i vsize = _mm256_set1_epi32(vol.cells ? vol.cells->size : 0);
  const __m256i vnode_max[3] = {_mm256_set1_epi32(std::max(g.dims.x - 1, 0)),
                                _mm256_set1_epi32(std::max(g.dims.y - 1, 0)),
                                _mm256_set1_epi32(std::max(g.dims.z - 1, 0))};
  const __m256d dds = _mm256_set1_pd(double(vol.ds));
  const float ahead = pf_ahead;
  const std::ptrdiff_t line_y = g.oy * std::ptrdiff_t(sizeof(T)),
                       line_z = g.oz * std::ptrdiff_t(sizeof(T)), line_yz = line_y + line_z;
  const NodeGradients* ng = Shaded ? vol.node_gradients : nullptr;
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
      // RayMarch::step: the sample's distance and index-space position.
      const __m256i tail = _mm256_cmpeq_epi32(k, simd_ldi(L.nf));
      const __m256 kf = _mm256_blendv_ps(_mm256_add_ps(_mm256_cvtepi32_ps(k), half),
                                         simd_ldf(L.kf_tail), _mm256_castsi256_ps(tail));
      const __m256 s = _mm256_add_ps(simd_ldf(L.s0), _mm256_mul_ps(kf, ds));
      const __m256 px = _mm256_add_ps(simd_ldf(L.ox), _mm256_mul_ps(s, simd_ldf(L.dx)));
      const __m256 py = _mm256_add_ps(simd_ldf(L.oy), _mm256_mul_ps(s, simd_ldf(L.dy)));
      const __m256 pz = _mm256_add_ps(simd_ldf(L.oz), _mm256_mul_ps(s, simd_ldf(L.dz)));
      // GridSampler::locate.
      __m256i ix, iy, iz;
      const __m256 fx = simd_locate_axis(px, hix, cmx, ix);
      const __m256 fy = simd_locate_axis(py, hiy, cmy, iy);
      const __m256 fz = simd_locate_axis(pz, hiz, cmz, iz);
      // Empty macro-cells.
      __m256i skip = izero;
      if (empty) {
        const __m256i b = _mm256_add_epi32(
            _mm256_mullo_epi32(_mm256_add_epi32(_mm256_mullo_epi32(_mm256_srai_epi32(iz, sh), nby),
                                                _mm256_srai_epi32(iy, sh)),
                               nbx),
            _mm256_srai_epi32(ix, sh));
        const __m256i e = _mm256_and_si256(_mm256_i32gather_epi32(empty, b, 1), byte);
        skip = _mm256_andnot_si256(_mm256_cmpeq_epi32(e, izero), active);
      }
      const __m256i sampling = _mm256_andnot_si256(skip, active);
      simd_sti(L.k, _mm256_sub_epi32(k, sampling));
      // The value and its opacity.
      const __m256i base = _mm256_add_epi32(
          ix, _mm256_add_epi32(_mm256_mullo_epi32(iy, sy), _mm256_mullo_epi32(iz, sz)));
      // Prefetch the cells `ahead` steps on: the loads of a round wait on
      // memory otherwise (a 256³ float volume is far larger than the caches).
      // The node `ahead` steps on is about base + pf_step (a per-ray offset,
      // exact to a node per axis); a prefetch never faults, so nothing is
      // clamped. Touches no value: the image does not depend on it.
      if (ahead > 0.0f) {
        simd_sti(L.pf, _mm256_add_epi32(base, simd_ldi(L.pf_step)));
        for (int l = 0; l < 8; ++l) {
          const char* q = reinterpret_cast<const char*>(g.values + L.pf[l]);
          _mm_prefetch(q, _MM_HINT_T0);
          _mm_prefetch(q + line_y, _MM_HINT_T0);
          _mm_prefetch(q + line_z, _MM_HINT_T0);
          _mm_prefetch(q + line_yz, _MM_HINT_T0);
        }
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
      // Float values: the corner pairs (x, x + 1) by 64-bit loads where x
      // has two nodes or more (Zen 3 runs them faster than the gathers).
      // Nothing is fetched when every lane skips its macro-cell.
      SimdCell cell;
      __m256i ti = izero, hit = izero;
      __m256 tt = zero, a = zero;
      if (simd_bits(sampling)) {
        if constexpr (std::is_same_v<T, float>) {
          if (g.ox == 1)
            cell = simd_fetch_cell_pairs(g.values, base, g.oy, g.oz);
          else
            cell = simd_fetch_cell(g.values, base, ones, gox, goy, goz, true);
        } else {
          cell = simd_fetch_cell(g.values, base, ones, gox, goy, goz, true);
        }
        const __m256 v = simd_interpolate(cell, fx, fy, fz);
        __m256i cand = sampling;
        if constexpr (std::is_floating_point_v<T>)
          cand = _mm256_and_si256(cand, _mm256_castps_si256(_mm256_cmp_ps(v, v, _CMP_ORD_Q)));
        // VolumeClassifier::locate (a NaN lane gets index 0: not a candidate).
        const __m256 vc = _mm256_min_ps(vhi, _mm256_max_ps(vlo, v));
        const __m256 tf = _mm256_mul_ps(_mm256_sub_ps(vc, vlo), vscale);
        ti = _mm256_max_epi32(_mm256_min_epi32(_mm256_cvttps_epi32(tf), vlast), izero);
        tt = _mm256_sub_ps(tf, _mm256_cvtepi32_ps(ti));
        // The table entries ti and ti + 1 of each lane: one 64-bit load (the
        // colours' are the 6 floats from 3 ti on, three such pairs).
        simd_sti(L.ti, ti);
        const float* pa[8];
        for (int l = 0; l < 8; ++l) pa[l] = alpha_tab + L.ti[l];
        __m256 a0, a1;
        simd_load_pairs(pa, 0, a0, a1);
        a = simd_lerp(a0, a1, tt);
        hit = _mm256_and_si256(cand, _mm256_castps_si256(_mm256_cmp_ps(a, zero, _CMP_GT_OQ)));
      }
      const int hm = simd_bits(hit);
      __m256i term = izero;
      if (hm) {
        if (const int th = hm & simd_bits(tail)) {
          _mm256_store_ps(L.alpha, a);
          simd_sti(L.ti, ti);
          _mm256_store_ps(L.t, tt);
          for (int l = 0; l < 8; ++l)
            if (th >> l & 1)
              L.alpha[l] = cls.partial_opacity(VolumeClassifier::Lookup{L.ti[l], L.t[l]}, L.rem[l]);
          a = simd_ldf(L.alpha);
        }
        // VolumeClassifier::color.
        const float* pc[8];
        for (int l = 0; l < 8; ++l) pc[l] = color_tab + 3 * L.ti[l];
        __m256 r0, g0, b0, r1, g1, b1;
        simd_load_pairs(pc, 0, r0, g0);
        simd_load_pairs(pc, 2, b0, r1);
        simd_load_pairs(pc, 4, g1, b1);
        __m256 cr = simd_lerp(r0, r1, tt), cg = simd_lerp(g0, g1, tt), cb = simd_lerp(b0, b1, tt);
        if constexpr (Shaded) {
          if (!queued)
            simd_shade_round(vol, L, hit, hm, s, px, py, pz, fx, fy, fz, ix, iy, iz, base, cell, sy,
                             sz, vin_max, cr, cg, cb);
        }
        // integrate_exact: w = (1 - A) α', C += w c, A += w.
        const __m256 hmask = _mm256_castsi256_ps(hit);
        const __m256 A = simd_ldf(L.a);
        const __m256 w = _mm256_mul_ps(_mm256_sub_ps(one, A), a);
        if (queued) {
          SimdHitQueue& q = queue[grp];
          simd_queue_hits(q, hm, px, py, pz, s, cr, cg, cb, w);
          if (q.count >= 8) simd_flush_hits(vol, q, 8, L, vin_max);
        } else {
          _mm256_store_ps(
              L.r, _mm256_blendv_ps(simd_ldf(L.r),
                                    _mm256_add_ps(simd_ldf(L.r), _mm256_mul_ps(w, cr)), hmask));
          _mm256_store_ps(
              L.g, _mm256_blendv_ps(simd_ldf(L.g),
                                    _mm256_add_ps(simd_ldf(L.g), _mm256_mul_ps(w, cg)), hmask));
          _mm256_store_ps(
              L.b, _mm256_blendv_ps(simd_ldf(L.b),
                                    _mm256_add_ps(simd_ldf(L.b), _mm256_mul_ps(w, cb)), hmask));
        }
        const __m256 An = _mm256_blendv_ps(A, _mm256_add_ps(A, w), hmask);
        _mm256_store_ps(L.a, An);
        const __m256 first = simd_ldf(L.first);
        _mm256_store_ps(
            L.first, _mm256_blendv_ps(
                         first, s, _mm256_and_ps(hmask, _mm256_cmp_ps(first, zero, _CMP_LT_OQ))));
        term = _mm256_and_si256(hit, _mm256_castps_si256(_mm256_cmp_ps(An, vterm, _CMP_GE_OQ)));
      }
      if (simd_bits(skip)) {
        // RayMarch::past_brick in lanes: where the ray leaves the brick's
        // node box (slab_exit), then the first sample past it.
        __m256 exit = _mm256_set1_ps(std::numeric_limits<float>::infinity());
        if (g.dims.x > 1) exit = simd_slab_exit(exit, ix, L.ox, L.ivx, sh, vsize, vnode_max[0]);
        if (g.dims.y > 1) exit = simd_slab_exit(exit, iy, L.oy, L.ivy, sh, vsize, vnode_max[1]);
        if (g.dims.z > 1) exit = simd_slab_exit(exit, iz, L.oz, L.ivz, sh, vsize, vnode_max[2]);
        const __m256 rel = _mm256_sub_ps(exit, simd_ldf(L.s0));
        const __m256i nfull = simd_ldi(L.nf);
        const __m128i k_lo =
            simd_next_k(dds, _mm256_castps256_ps128(rel), _mm256_castsi256_si128(nfull));
        const __m128i k_hi =
            simd_next_k(dds, _mm256_extractf128_ps(rel, 1), _mm256_extracti128_si256(nfull, 1));
        const __m256i kn = _mm256_inserti128_si256(_mm256_castsi128_si256(k_lo), k_hi, 1);
        const __m256i kmax = _mm256_max_epi32(_mm256_add_epi32(k, ione), kn);
        simd_sti(L.k, _mm256_blendv_epi8(simd_ldi(L.k), kmax, skip));
      }
      // Rays done: terminated, or no sample left.
      const __m256i more = _mm256_cmpgt_epi32(n, simd_ldi(L.k));
      const int dm =
          simd_bits(_mm256_and_si256(active, _mm256_or_si256(term, _mm256_xor_si256(more, ones))));
      if (dm && queued && queue[grp].count)
        simd_flush_hits(vol, queue[grp], queue[grp].count, L, vin_max);
      for (int m = dm; m != 0; m &= m - 1) {
        const int l = __builtin_ctz(unsigned(m));
        Composite c;
        c.rgba = glm::vec4(L.r[l], L.g[l], L.b[l], L.a[l]);
        c.first_s = L.first[l];
        finish(st[l], c);
        load(L, st, l);
      }
    }
  }
}

}  // namespace tsubu::detail
