// Four rays walked at once, one in each SSE lane (internal): the step of
// BasicTetWalker<SseLanes> (tet_walk.hpp) done for four rays by the same
// instructions, so that the four cell -> node -> sides -> next cell chains
// run side by side instead of one after the other. A lone walk is bound by
// that chain's latency (two dependent loads and ~20 cycles of arithmetic per
// step) and interleaving whole walkers did not help (the cursors spilled);
// in lanes, one packet step costs about what one ray's step did.
//
// Same bytes as the scalar walk, ray by ray: every lane does the float
// operations of BasicTetWalker<SseLanes>::step on its own ray in the same
// order (the face is kept transposed: vertex k of the four rays in one
// register), and whatever that step does off its common path (a side
// product that is 0 or no face that fits, a boundary exit, the step limit)
// is done by the scalar step itself on that lane, from the state before the
// packet step. Entry into the mesh (start) is the scalar walker's.
// TetWalk.PacketWalkGivesTheScalarSegments compares the two segment by
// segment.
//
// Rays are taken in their index order as lanes free up, so each ray's
// segments come in order, but the rays' segments interleave: the callbacks
// take the lane.
#pragma once

#include <cstdint>
#include <cstring>
#include <optional>
#include <span>

#include "render/tet_walk.hpp"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace tsubu::detail {

// Where one ray's walk starts (filled by the caller's `begin`).
struct TetRayStart {
  glm::vec3 o{0.0f}, d{0.0f, 0.0f, 1.0f};  // mesh-space origin and direction
  float t_min = 0.0f, t_max = INFINITY;
  std::span<const std::uint32_t> start_cells;
};

// Walks rays 0 .. count - 1 in four lanes.
//   begin(lane, i, TetRayStart&) -> bool: ray i takes `lane`; false skips the
//     ray (then neither segments nor end come for it);
//   on_segment(lane, const TetSegment&) -> bool: as TetWalker::walk's;
//   end(lane, i): ray i's walk is over (called once per begun ray).
// Optionally on_segment.lanes(lanes, t0, t1, v0, v1) -> int: after each step
//   of the lanes (bits) whose next segments are [t0[l], t1[l]] with values
//   v0[l], v1[l], the lanes whose segments it took at once, as bits: it may
//   take a segment only where on_segment would get exactly that segment
//   (t1 > t0 within the ray's [t_min, t_max], a mesh with node values) and
//   return true; those lanes walk on without on_segment.
// hint: as TetWalker::walk's, used by the rays in index order.
template <class Begin, class OnSegment, class End>
void walk_rays_in_lanes(const TetMesh& mesh, int count, Begin&& begin, OnSegment&& on_segment,
                        End&& end, EntryHint* hint = nullptr);

#if defined(__SSE2__)
// Whether the lanes' step runs in its AVX2 (VEX) form: the CPU has AVX2 and
// set_tet_lanes_avx2(false) was not called (for tests: both forms give the
// same bytes).
bool tet_lanes_avx2();
void set_tet_lanes_avx2(bool on);

class TetPacket {
 public:
  using Walker = BasicTetWalker<SseLanes>;
  using Cursor = Walker::Cursor;

  template <class Begin, class OnSegment, class End>
  static void walk(const TetMesh& mesh, int count, Begin& begin, OnSegment& on_segment, End& end,
                   EntryHint* hint);

 private:
  // One lane's callback in the form the scalar walker takes.
  template <class OnSegment>
  struct LaneSegment {
    OnSegment* f;
    int lane;
    bool operator()(const TetSegment& s) const { return (*f)(lane, s); }
  };

  // The lanes' state, transposed: [k][l] is face vertex k of lane l.
  struct alignas(64) State {
    alignas(16) float x[3][4], y[3][4], z[3][4], q[3][4], v[3][4], s[3][4];
    alignas(16) std::uint32_t g[3][4];
    alignas(16) float ox[4], oy[4], oz[4], dx[4], dy[4], dz[4], inv_dd[4];
    alignas(16) float t_in[4], v_in[4];
    alignas(16) std::uint32_t cell[4], apex[4];
  };
  // A lane's segment of the last packet step.
  struct alignas(16) Out {
    float t0[4], t1[4], v0[4], v1[4];
  };

  static void load_lane(State& P, int l, const Cursor& c, const Walker& w);
  // Lane l's step done by the scalar walker (out of line: it is rare, and
  // the step is large).
  template <class Seg>
  [[gnu::noinline]] static bool scalar_step(State& P, int l, const Walker& w, Cursor& c, Seg& seg) {
    store_lane(P, l, c);
    const bool more = w.step(c, seg);
    if (more) load_lane(P, l, c, w);
    return more;
  }
  static void store_lane(const State& P, int l, Cursor& c);
  // One step of the four lanes; the lanes in `scalar` (bits) and those the
  // step finds off the common path keep their state. Returns the lanes that
  // must take the scalar step. step_avx2 is the same code in the VEX
  // encoding (three-operand forms: no register copies), the same bytes.
  [[gnu::always_inline]] static int step_body(const TetMesh& m, State& P, int scalar, Out& out);
  static int step(const TetMesh& m, State& P, int scalar, Out& out) {
    return step_body(m, P, scalar, out);
  }
  __attribute__((target("avx2"))) static int step_avx2(const TetMesh& m, State& P, int scalar,
                                                      Out& out) {
    return step_body(m, P, scalar, out);
  }
};

inline void TetPacket::load_lane(State& P, int l, const Cursor& c, const Walker& w) {
  alignas(16) float f[6][4];
  _mm_store_ps(f[0], c.face.x.v), _mm_store_ps(f[1], c.face.y.v), _mm_store_ps(f[2], c.face.z.v);
  _mm_store_ps(f[3], c.face.q.v), _mm_store_ps(f[4], c.face.v.v), _mm_store_ps(f[5], c.face.s.v);
  for (int k = 0; k < 3; ++k) {
    P.x[k][l] = f[0][k], P.y[k][l] = f[1][k], P.z[k][l] = f[2][k];
    P.q[k][l] = f[3][k], P.v[k][l] = f[4][k], P.s[k][l] = f[5][k];
    P.g[k][l] = c.face.g[k];
  }
  P.ox[l] = w.o_.x, P.oy[l] = w.o_.y, P.oz[l] = w.o_.z;
  P.dx[l] = w.d_.x, P.dy[l] = w.d_.y, P.dz[l] = w.d_.z;
  P.inv_dd[l] = w.inv_dd_;
  P.t_in[l] = c.t_in, P.v_in[l] = c.v_in;
  P.cell[l] = c.cell, P.apex[l] = std::uint32_t(c.apex_local);
}

inline void TetPacket::store_lane(const State& P, int l, Cursor& c) {
  c.face.x = SseLanes::set(P.x[0][l], P.x[1][l], P.x[2][l], 0.0f);
  c.face.y = SseLanes::set(P.y[0][l], P.y[1][l], P.y[2][l], 0.0f);
  c.face.z = SseLanes::set(P.z[0][l], P.z[1][l], P.z[2][l], 0.0f);
  c.face.q = SseLanes::set(P.q[0][l], P.q[1][l], P.q[2][l], 0.0f);
  c.face.v = SseLanes::set(P.v[0][l], P.v[1][l], P.v[2][l], 0.0f);
  c.face.s = SseLanes::set(P.s[0][l], P.s[1][l], P.s[2][l], 0.0f);
  for (int k = 0; k < 3; ++k) c.face.g[k] = P.g[k][l];
  c.t_in = P.t_in[l], c.v_in = P.v_in[l];
  c.cell = P.cell[l], c.apex_local = int(P.apex[l]);
}

inline int TetPacket::step_body(const TetMesh& m, State& P, int scalar, Out& out) {
  const glm::uvec4* tets = m.tets.data();
  const glm::uvec4* nbs = m.neighbors.data();
  const glm::vec4* nodes = m.nodes.data();
  const auto ids = [&](std::uint32_t c) { return reinterpret_cast<const float*>(&tets[c]); };
  const auto apex_id = [&](std::uint32_t c, std::uint32_t a) {
    return reinterpret_cast<const std::uint32_t*>(&tets[c])[a];
  };
  const std::uint32_t c0 = P.cell[0], c1 = P.cell[1], c2 = P.cell[2], c3 = P.cell[3];
  const std::uint32_t ga0 = apex_id(c0, P.apex[0]), ga1 = apex_id(c1, P.apex[1]),
                      ga2 = apex_id(c2, P.apex[2]), ga3 = apex_id(c3, P.apex[3]);
  // The apex nodes, transposed: x, y, z and the value of the four lanes.
  __m128 ax = _mm_loadu_ps(&nodes[ga0].x), ay = _mm_loadu_ps(&nodes[ga1].x),
         az = _mm_loadu_ps(&nodes[ga2].x), aw = _mm_loadu_ps(&nodes[ga3].x);
  _MM_TRANSPOSE4_PS(ax, ay, az, aw);
  // The cells' ids and neighbours, transposed by local index.
  __m128 t0 = _mm_loadu_ps(ids(c0)), t1 = _mm_loadu_ps(ids(c1)), t2 = _mm_loadu_ps(ids(c2)),
         t3 = _mm_loadu_ps(ids(c3));
  _MM_TRANSPOSE4_PS(t0, t1, t2, t3);
  __m128 n0 = _mm_loadu_ps(reinterpret_cast<const float*>(&nbs[c0])),
         n1 = _mm_loadu_ps(reinterpret_cast<const float*>(&nbs[c1])),
         n2 = _mm_loadu_ps(reinterpret_cast<const float*>(&nbs[c2])),
         n3 = _mm_loadu_ps(reinterpret_cast<const float*>(&nbs[c3]));
  _MM_TRANSPOSE4_PS(n0, n1, n2, n3);
  const __m128 dx = _mm_load_ps(P.dx), dy = _mm_load_ps(P.dy), dz = _mm_load_ps(P.dz);
  ax = _mm_sub_ps(ax, _mm_load_ps(P.ox));
  ay = _mm_sub_ps(ay, _mm_load_ps(P.oy));
  az = _mm_sub_ps(az, _mm_load_ps(P.oz));
  // The three sides, as the scalar step: dx (f.y az - ay f.z) + dy (f.z ax - az f.x)
  // + dz (f.x ay - ax f.y).
  __m128 fx[3], fy[3], fz[3], ts[3];
  for (int k = 0; k < 3; ++k) {
    fx[k] = _mm_load_ps(P.x[k]), fy[k] = _mm_load_ps(P.y[k]), fz[k] = _mm_load_ps(P.z[k]);
    const __m128 cx = _mm_sub_ps(_mm_mul_ps(fy[k], az), _mm_mul_ps(ay, fz[k]));
    const __m128 cy = _mm_sub_ps(_mm_mul_ps(fz[k], ax), _mm_mul_ps(az, fx[k]));
    const __m128 cz = _mm_sub_ps(_mm_mul_ps(fx[k], ay), _mm_mul_ps(ax, fy[k]));
    ts[k] = _mm_add_ps(_mm_add_ps(_mm_mul_ps(dx, cx), _mm_mul_ps(dy, cy)), _mm_mul_ps(dz, cz));
  }
  const __m128 zero = _mm_setzero_ps();
  __m128 pos[3], neg[3], m2[3];
  for (int k = 0; k < 3; ++k) pos[k] = _mm_cmpgt_ps(ts[k], zero), neg[k] = _mm_cmplt_ps(ts[k], zero);
  // The left-out vertex k2 (SseLanes::left_out_mask): s_{k2+2} > 0 and s_{k2+1} < 0.
  for (int j = 0; j < 3; ++j) m2[j] = _mm_and_ps(pos[(j + 2) % 3], neg[(j + 1) % 3]);
  // The common path: no side is 0 and a face fits (else the scalar step's ties).
  const __m128 nonzero = _mm_and_ps(_mm_and_ps(_mm_or_ps(pos[0], neg[0]), _mm_or_ps(pos[1], neg[1])),
                                    _mm_or_ps(pos[2], neg[2]));
  __m128i ok = _mm_castps_si128(_mm_and_ps(nonzero, _mm_or_ps(_mm_or_ps(m2[0], m2[1]), m2[2])));
  // The left-out vertex's id, and the neighbour across the face opposite it
  // (the cell's local index whose id matches: a cell holds it once).
  __m128i g[3], mi[3];
  for (int k = 0; k < 3; ++k) {
    g[k] = _mm_load_si128(reinterpret_cast<const __m128i*>(P.g[k]));
    mi[k] = _mm_castps_si128(m2[k]);
  }
  const __m128i gl = _mm_or_si128(_mm_or_si128(_mm_and_si128(mi[0], g[0]), _mm_and_si128(mi[1], g[1])),
                                  _mm_and_si128(mi[2], g[2]));
  const __m128i nb = _mm_or_si128(
      _mm_or_si128(_mm_and_si128(_mm_cmpeq_epi32(_mm_castps_si128(t0), gl), _mm_castps_si128(n0)),
                   _mm_and_si128(_mm_cmpeq_epi32(_mm_castps_si128(t1), gl), _mm_castps_si128(n1))),
      _mm_or_si128(_mm_and_si128(_mm_cmpeq_epi32(_mm_castps_si128(t2), gl), _mm_castps_si128(n2)),
                   _mm_and_si128(_mm_cmpeq_epi32(_mm_castps_si128(t3), gl), _mm_castps_si128(n3))));
  // A boundary exit and the lanes the caller keeps out take the scalar step.
  ok = _mm_andnot_si128(_mm_cmpeq_epi32(nb, _mm_set1_epi32(-1)), ok);
  const __m128i keep =
      _mm_setr_epi32(-(scalar & 1), -(scalar >> 1 & 1), -(scalar >> 2 & 1), -(scalar >> 3 & 1));
  ok = _mm_andnot_si128(keep, ok);
  const __m128 okf = _mm_castsi128_ps(ok);
  // The exit face replaces the entry face in place (the apex takes lane k2 of
  // each ray), as the scalar step's selects.
  const __m128 qa =
      _mm_mul_ps(_mm_add_ps(_mm_add_ps(_mm_mul_ps(ax, dx), _mm_mul_ps(ay, dy)), _mm_mul_ps(az, dz)),
                 _mm_load_ps(P.inv_dd));
  const __m128i ga = _mm_setr_epi32(int(ga0), int(ga1), int(ga2), int(ga3));
  const auto sel = [](__m128 mask, __m128 a, __m128 b) {
    return _mm_or_ps(_mm_and_ps(mask, a), _mm_andnot_ps(mask, b));
  };
  __m128 qn[3], vn[3], sn[3];
  const __m128 sign = _mm_set1_ps(-0.0f);
  for (int k = 0; k < 3; ++k) {
    const __m128 mk = _mm_and_ps(m2[k], okf);
    const __m128 mk1 = _mm_and_ps(m2[(k + 1) % 3], okf);  // the scalar m1 = m2.rot()
    _mm_store_ps(P.x[k], sel(mk, ax, fx[k]));
    _mm_store_ps(P.y[k], sel(mk, ay, fy[k]));
    _mm_store_ps(P.z[k], sel(mk, az, fz[k]));
    qn[k] = sel(mk, qa, _mm_load_ps(P.q[k]));
    vn[k] = sel(mk, aw, _mm_load_ps(P.v[k]));
    sn[k] = sel(mk1, ts[k], sel(mk, _mm_xor_ps(ts[(k + 1) % 3], sign), _mm_load_ps(P.s[k])));
    _mm_store_ps(P.q[k], qn[k]);
    _mm_store_ps(P.v[k], vn[k]);
    _mm_store_ps(P.s[k], sn[k]);
    const __m128i mki = _mm_castps_si128(mk);
    _mm_store_si128(reinterpret_cast<__m128i*>(P.g[k]),
                    _mm_or_si128(_mm_and_si128(mki, ga), _mm_andnot_si128(mki, g[k])));
  }
  // cross_face: w_k = max(s_{k+1}, 0) and the sums (w0 a0 + w1 a1) + w2 a2.
  const __m128 w0 = _mm_max_ps(sn[1], zero), w1 = _mm_max_ps(sn[2], zero),
               w2 = _mm_max_ps(sn[0], zero);
  const __m128 tw =
      _mm_add_ps(_mm_add_ps(_mm_mul_ps(w0, qn[0]), _mm_mul_ps(w1, qn[1])), _mm_mul_ps(w2, qn[2]));
  const __m128 vw =
      _mm_add_ps(_mm_add_ps(_mm_mul_ps(w0, vn[0]), _mm_mul_ps(w1, vn[1])), _mm_mul_ps(w2, vn[2]));
  const __m128 sum = _mm_add_ps(_mm_add_ps(w0, w1), w2);
  const __m128 has = _mm_cmpgt_ps(sum, zero);
  const __m128 one = _mm_set1_ps(1.0f);
  const __m128 inv = _mm_div_ps(one, sel(has, sum, one));  // 1 / sum where sum > 0
  const __m128 tin = _mm_load_ps(P.t_in), vin = _mm_load_ps(P.v_in);
  const __m128 tc = sel(has, _mm_mul_ps(tw, inv), tin), vc = sel(has, _mm_mul_ps(vw, inv), vin);
  const __m128 tout = _mm_max_ps(tin, tc);  // std::max(tc, t_in): t_in only if tc < t_in
  _mm_store_ps(out.t0, tin), _mm_store_ps(out.t1, tout);
  _mm_store_ps(out.v0, vin), _mm_store_ps(out.v1, vc);
  _mm_store_ps(P.t_in, sel(okf, tout, tin));
  _mm_store_ps(P.v_in, sel(okf, vc, vin));
  const int okbits = _mm_movemask_ps(okf);
  alignas(16) std::uint32_t next[4];
  _mm_store_si128(reinterpret_cast<__m128i*>(next), nb);
  for (int l = 0; l < 4; ++l)
    if (okbits >> l & 1) {
      const std::uint32_t c = next[l] >> 2;
      __builtin_prefetch(&tets[c]);
      __builtin_prefetch(&nbs[c]);
      P.cell[l] = c, P.apex[l] = next[l] & 3;
    }
  return ~okbits & 15;
}

template <class Begin, class OnSegment, class End>
void TetPacket::walk(const TetMesh& mesh, int count, Begin& begin, OnSegment& on_segment, End& end,
                     EntryHint* hint) {
  State P;
  std::memset(static_cast<void*>(&P), 0, sizeof(P));
  std::optional<Walker> w[4];
  Cursor cur[4];
  int ray[4] = {-1, -1, -1, -1};
  int active = 0;  // lanes with a walk (bits)
  int next = 0;
  // Gives lane l the next ray that has something to walk, if any.
  const auto refill = [&](int l) {
    while (next < count) {
      const int i = next++;
      TetRayStart r;
      if (!begin(l, i, r)) continue;
      w[l].emplace(mesh, r.o, r.d);
      LaneSegment<OnSegment> seg{&on_segment, l};
      if (w[l]->start(cur[l], r.t_min, r.t_max, r.start_cells, seg, hint)) {
        load_lane(P, l, cur[l], *w[l]);
        ray[l] = i;
        active |= 1 << l;
        return;
      }
      end(l, i);
    }
    active &= ~(1 << l);
    P.cell[l] = 0, P.apex[l] = 0;  // a valid cell for the loads of an idle lane
  };
  for (int l = 0; l < 4; ++l) refill(l);
  const bool avx2 = tet_lanes_avx2();
  Out out;
  while (active != 0) {
    const std::uint32_t cells[4] = {P.cell[0], P.cell[1], P.cell[2], P.cell[3]};
    int held = ~active & 15;
    for (int l = 0; l < 4; ++l)
      if (cur[l].steps_left == 0) held |= 1 << l;  // the scalar step stops the walk
    const int scalar = (avx2 ? step_avx2(mesh, P, held, out) : step(mesh, P, held, out)) & active;
    int taken = 0;
    if constexpr (requires { on_segment.lanes(0, out.t0, out.t1, out.v0, out.v1); })
      taken = on_segment.lanes(active & ~scalar, out.t0, out.t1, out.v0, out.v1);
    // Unrolled: each lane's branches (the loop's own, the sweep's zero-run
    // test, the compositing) at their own address, so that each is
    // predicted from its own ray's history.
#pragma GCC unroll 4
    for (int l = 0; l < 4; ++l) {
      if (!(active >> l & 1)) continue;
      Cursor& c = cur[l];
      LaneSegment<OnSegment> seg{&on_segment, l};
      bool more;
      if (scalar >> l & 1) [[unlikely]] {
        more = scalar_step(P, l, *w[l], c, seg);
      } else {
        --c.steps_left, ++c.steps;
        if (taken >> l & 1) continue;
        more = w[l]->emit_inline(c, cells[l], out.t0[l], out.t1[l], out.v0[l], out.v1[l], seg);
      }
      if (!more) {
        end(l, ray[l]);
        refill(l);
      }
    }
  }
}

template <class Begin, class OnSegment, class End>
void walk_rays_in_lanes(const TetMesh& mesh, int count, Begin&& begin, OnSegment&& on_segment,
                        End&& end, EntryHint* hint) {
  TetPacket::walk(mesh, count, begin, on_segment, end, hint);
}
#else
template <class Begin, class OnSegment, class End>
void walk_rays_in_lanes(const TetMesh& mesh, int count, Begin&& begin, OnSegment&& on_segment,
                        End&& end, EntryHint* hint) {
  for (int i = 0; i < count; ++i) {
    TetRayStart r;
    if (!begin(0, i, r)) continue;
    TetWalker(mesh, r.o, r.d)
        .walk(r.t_min, r.t_max, r.start_cells,
              [&](const TetSegment& s) { return on_segment(0, s); }, nullptr, hint);
    end(0, i);
  }
}
#endif

}  // namespace tsubu::detail
