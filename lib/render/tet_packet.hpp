// Four or eight rays walked at once, one in each SSE or AVX2 lane
// (internal): the step of BasicTetWalker<SseLanes> (tet_walk.hpp) done for
// the rays by the same instructions, so that their cell -> node -> sides ->
// next cell chains run side by side instead of one after the other. A lone
// walk is bound by that chain's latency (two dependent loads and ~20 cycles
// of arithmetic per step) and interleaving whole walkers did not help (the
// cursors spilled); in four lanes one packet step costs about what one ray's
// step did, and eight lanes (AVX2) halve the step's instructions per ray.
//
// Same bytes as the scalar walk, ray by ray: every lane does the float
// operations of BasicTetWalker<SseLanes>::step on its own ray in the same
// order (the face is kept transposed: vertex k of the rays in one
// register), and whatever that step does off its common path (a side
// product that is 0 or no face that fits, a boundary exit, the step limit)
// is done by the scalar step itself on that lane, from the state before the
// packet step. Entry into the mesh (start) is the scalar walker's.
// TetWalk.LaneWalkGivesTheScalarSegments compares the two segment by
// segment, in every form.
//
// Rays are taken in their index order as lanes free up, so each ray's
// segments come in order, but the rays' segments interleave: the callbacks
// take the lane.
#pragma once

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstring>
#include <optional>
#include <span>

#include "render/lane_mask8.hpp"
#include "render/tet_walk.hpp"

#if defined(__SSE2__)
#include <immintrin.h>
#endif

namespace tsubu::detail {

// Where one ray's walk starts (filled by the caller's `begin`).
struct TetRayStart {
  glm::vec3 o{0.0f}, d{0.0f, 0.0f, 1.0f};  // mesh-space origin and direction
  float t_min = 0.0f, t_max = INFINITY;
  std::span<const std::uint32_t> start_cells;
};

// The most lanes a walk takes: eight rays in AVX2 lanes (TetPacket<8>).
inline constexpr int kTetWideLanes = 8;

// Walks rays 0 .. count - 1 in lanes: Lanes (4 or kTetWideLanes) is the most
// the caller has room for (lane indices 0 .. Lanes - 1). Eight lanes need
// the AVX2 form (tet_lanes_avx2()); without it the walk takes four.
//   begin(lane, i, TetRayStart&) -> bool: ray i takes `lane`; false skips the
//     ray (then neither segments nor end come for it);
//   on_segment(lane, const TetSegment&) -> bool: as TetWalker::walk's;
//   end(lane, i): ray i's walk is over (called once per begun ray).
// Optionally on_segment.lanes(first, lanes, t0, t1, v0, v1) -> int: after
//   each step, for each four lanes first .. first + 3 (first = 0, and 4 with
//   eight lanes), of the lanes (bits, lane first + l at bit l) whose next
//   segments are [t0[l], t1[l]] with values v0[l], v1[l] (the arrays start at
//   lane first), the lanes whose segments it took at once, as bits: it may
//   take a segment only where on_segment would get exactly that segment
//   (t1 > t0 within the ray's [t_min, t_max], a mesh with node values) and
//   return true; those lanes walk on without on_segment.
// Optionally on_segment.lanes8(lanes, t0, t1, v0, v1) -> int: the same for
//   all eight lanes in one call (lane l at bit l), used instead of `lanes`
//   by the eight-lane (AVX2) walk; and bits 8-15 (lane l at bit 8 + l): of
//   the lanes taken, those whose segment on_segment would have answered
//   false (the ray is done; then its end comes, and the lane takes the next ray).
//   A lanes8 taking a sixth argument gets the lanes' cells (const
//   std::uint32_t*, each lane's TetSegment::cell).
// hint: as TetWalker::walk's, used by the rays in index order.
template <int Lanes = 4, class Begin, class OnSegment, class End>
void walk_rays_in_lanes(const TetMesh& mesh, int count, Begin&& begin, OnSegment&& on_segment,
                        End&& end, EntryHint* hint = nullptr);

#if defined(__SSE2__)
// step8's and walk8's attributes: AVX2, and with GCC not vectorised by the
// compiler (see step8; clang has no optimize attribute).
#if defined(__GNUC__) && !defined(__clang__)
#define TSUBU_TET_STEP8_ATTRIBUTES __attribute__((target("avx2"), optimize("no-tree-vectorize")))
#else
#define TSUBU_TET_STEP8_ATTRIBUTES __attribute__((target("avx2")))
#endif

// Whether the lanes' step runs in its AVX2 (VEX) form: the CPU has AVX2 and
// set_tet_lanes_avx2(false) was not called (for tests: both forms give the
// same bytes).
bool tet_lanes_avx2();
void set_tet_lanes_avx2(bool on);

template <int W>
class TetPacket {
 public:
  static_assert(W == 4 || W == 8);
  using Walker = BasicTetWalker<SseLanes>;
  using Cursor = Walker::Cursor;

  // The packet loop (tet_packet_walk.inl): walk for four lanes, in the
  // build's instruction set (SSE2; the step in SSE2 or VEX by
  // tet_lanes_avx2()); walk8 for eight, compiled for AVX2 with step8 inline.
  template <class Begin, class OnSegment, class End>
  static void walk(const TetMesh& mesh, int count, Begin& begin, OnSegment& on_segment, End& end,
                   EntryHint* hint);
  template <class Begin, class OnSegment, class End>
  TSUBU_TET_STEP8_ATTRIBUTES static void walk8(const TetMesh& mesh, int count, Begin& begin,
                                               OnSegment& on_segment, End& end, EntryHint* hint);

 private:
  // One lane's callback in the form the scalar walker takes.
  template <class OnSegment>
  struct LaneSegment {
    OnSegment* f;
    int lane;
    [[gnu::always_inline]] bool operator()(const TetSegment& s) const { return (*f)(lane, s); }
  };

  // The lanes' state, transposed: [k][l] is face vertex k of lane l.
  struct alignas(64) State {
    alignas(32) float x[3][W], y[3][W], z[3][W], q[3][W], v[3][W], s[3][W];
    alignas(32) std::uint32_t g[3][W];
    alignas(32) float ox[W], oy[W], oz[W], dx[W], dy[W], dz[W], inv_dd[W];
    alignas(32) float t_in[W], v_in[W];
    alignas(32) std::uint32_t cell[W], apex[W];
  };
  // A lane's segment of the last packet step.
  struct alignas(32) Out {
    float t0[W], t1[W], v0[W], v1[W];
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
  // One step of the lanes; the lanes in `scalar` (bits) and those the step
  // finds off the common path keep their state. Returns the lanes that must
  // take the scalar step. Four lanes: step_body in SSE2 (step) or in the VEX
  // encoding (step_avx2: three-operand forms, no register copies), the same
  // bytes. Eight lanes: step8, AVX2 only.
  [[gnu::always_inline]] static int step_body(const TetMesh& m, State& P, int scalar, Out& out);
  static int step(const TetMesh& m, State& P, int scalar, Out& out) {
    return step_body(m, P, scalar, out);
  }
  __attribute__((target("avx2"))) static int step_avx2(const TetMesh& m, State& P, int scalar,
                                                       Out& out) {
    return step_body(m, P, scalar, out);
  }
  // Inlined into walk8, the one caller (both compiled for AVX2).
  [[gnu::always_inline]] TSUBU_TET_STEP8_ATTRIBUTES static int step8(const TetMesh& m, State& P,
                                                                     int scalar, Out& out);
};

template <int W>
inline void TetPacket<W>::load_lane(State& P, int l, const Cursor& c, const Walker& w) {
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

template <int W>
inline void TetPacket<W>::store_lane(const State& P, int l, Cursor& c) {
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

template <int W>
inline int TetPacket<W>::step_body(const TetMesh& m, State& P, int scalar, Out& out) {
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
  for (int k = 0; k < 3; ++k)
    pos[k] = _mm_cmpgt_ps(ts[k], zero), neg[k] = _mm_cmplt_ps(ts[k], zero);
  // The left-out vertex k2 (SseLanes::left_out_mask): s_{k2+2} > 0 and s_{k2+1} < 0.
  for (int j = 0; j < 3; ++j) m2[j] = _mm_and_ps(pos[(j + 2) % 3], neg[(j + 1) % 3]);
  // The common path: no side is 0 and a face fits (else the scalar step's ties).
  const __m128 nonzero = _mm_and_ps(
      _mm_and_ps(_mm_or_ps(pos[0], neg[0]), _mm_or_ps(pos[1], neg[1])), _mm_or_ps(pos[2], neg[2]));
  __m128i ok = _mm_castps_si128(_mm_and_ps(nonzero, _mm_or_ps(_mm_or_ps(m2[0], m2[1]), m2[2])));
  // The left-out vertex's id, and the neighbour across the face opposite it
  // (the cell's local index whose id matches: a cell holds it once).
  __m128i g[3], mi[3];
  for (int k = 0; k < 3; ++k) {
    g[k] = _mm_load_si128(reinterpret_cast<const __m128i*>(P.g[k]));
    mi[k] = _mm_castps_si128(m2[k]);
  }
  const __m128i gl =
      _mm_or_si128(_mm_or_si128(_mm_and_si128(mi[0], g[0]), _mm_and_si128(mi[1], g[1])),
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

// Eight 16-byte rows, transposed: a gets element 0 of rows 0..7, b element 1,
// and so on (rows 0..3 in the low half, 4..7 in the high half: lane order).
// Data movement only.
[[gnu::always_inline]] __attribute__((target("avx2"))) inline void tet_transpose_rows8(
    const float* const r[8], __m256& a, __m256& b, __m256& c, __m256& d) {
  const __m256 r0 =
      _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_loadu_ps(r[0])), _mm_loadu_ps(r[4]), 1);
  const __m256 r1 =
      _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_loadu_ps(r[1])), _mm_loadu_ps(r[5]), 1);
  const __m256 r2 =
      _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_loadu_ps(r[2])), _mm_loadu_ps(r[6]), 1);
  const __m256 r3 =
      _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_loadu_ps(r[3])), _mm_loadu_ps(r[7]), 1);
  const __m256 t0 = _mm256_unpacklo_ps(r0, r1), t1 = _mm256_unpacklo_ps(r2, r3);
  const __m256 t2 = _mm256_unpackhi_ps(r0, r1), t3 = _mm256_unpackhi_ps(r2, r3);
  a = _mm256_shuffle_ps(t0, t1, _MM_SHUFFLE(1, 0, 1, 0));
  b = _mm256_shuffle_ps(t0, t1, _MM_SHUFFLE(3, 2, 3, 2));
  c = _mm256_shuffle_ps(t2, t3, _MM_SHUFFLE(1, 0, 1, 0));
  d = _mm256_shuffle_ps(t2, t3, _MM_SHUFFLE(3, 2, 3, 2));
}

// step_body for eight rays in AVX2 lanes: the same float operations on each
// lane, in the same order. Selects are blends by all-ones or all-zeros masks
// (the same bits as and/andnot/or); the apex id is picked from the transposed
// cell ids by the apex's local index, the next cell and apex kept as vectors.
// Not vectorised by GCC: it computes the row addresses in ymm registers
// (widen, multiply by 16, add, extract: ~12 cycles before the first load,
// 18% of the instructions); scalar loads of P.cell and shifts start the
// loads sooner with fewer instructions.
template <int W>
inline TSUBU_TET_STEP8_ATTRIBUTES int TetPacket<W>::step8(const TetMesh& m, State& P, int scalar,
                                                          Out& out) {
  static_assert(W == 8);
  const glm::uvec4* tets = m.tets.data();
  const glm::uvec4* nbs = m.neighbors.data();
  const glm::vec4* nodes = m.nodes.data();
  const __m256i cell = _mm256_load_si256(reinterpret_cast<const __m256i*>(P.cell));
  const __m256i apex = _mm256_load_si256(reinterpret_cast<const __m256i*>(P.apex));
  const float* rows[8];
  for (int l = 0; l < 8; ++l) rows[l] = reinterpret_cast<const float*>(&tets[P.cell[l]]);
  __m256 t0, t1, t2, t3;
  tet_transpose_rows8(rows, t0, t1, t2, t3);
  for (int l = 0; l < 8; ++l) rows[l] = reinterpret_cast<const float*>(&nbs[P.cell[l]]);
  __m256 n0, n1, n2, n3;
  tet_transpose_rows8(rows, n0, n1, n2, n3);
  // The apex's id: the cell id at the apex's local index.
  const __m256i ga = _mm256_or_si256(
      _mm256_or_si256(_mm256_and_si256(_mm256_cmpeq_epi32(apex, _mm256_setzero_si256()),
                                       _mm256_castps_si256(t0)),
                      _mm256_and_si256(_mm256_cmpeq_epi32(apex, _mm256_set1_epi32(1)),
                                       _mm256_castps_si256(t1))),
      _mm256_or_si256(
          _mm256_and_si256(_mm256_cmpeq_epi32(apex, _mm256_set1_epi32(2)), _mm256_castps_si256(t2)),
          _mm256_and_si256(_mm256_cmpeq_epi32(apex, _mm256_set1_epi32(3)),
                           _mm256_castps_si256(t3))));
  alignas(32) std::uint32_t gav[8];
  _mm256_store_si256(reinterpret_cast<__m256i*>(gav), ga);
  for (int l = 0; l < 8; ++l) rows[l] = &nodes[gav[l]].x;
  __m256 ax, ay, az, aw;
  tet_transpose_rows8(rows, ax, ay, az, aw);
  const __m256 dx = _mm256_load_ps(P.dx), dy = _mm256_load_ps(P.dy), dz = _mm256_load_ps(P.dz);
  ax = _mm256_sub_ps(ax, _mm256_load_ps(P.ox));
  ay = _mm256_sub_ps(ay, _mm256_load_ps(P.oy));
  az = _mm256_sub_ps(az, _mm256_load_ps(P.oz));
  // The face's positions are read where they are used (here and in the
  // selects below), not kept: nine more live registers spill.
  __m256 ts[3];
  for (int k = 0; k < 3; ++k) {
    const __m256 fx = _mm256_load_ps(P.x[k]), fy = _mm256_load_ps(P.y[k]),
                 fz = _mm256_load_ps(P.z[k]);
    const __m256 cx = _mm256_sub_ps(_mm256_mul_ps(fy, az), _mm256_mul_ps(ay, fz));
    const __m256 cy = _mm256_sub_ps(_mm256_mul_ps(fz, ax), _mm256_mul_ps(az, fx));
    const __m256 cz = _mm256_sub_ps(_mm256_mul_ps(fx, ay), _mm256_mul_ps(ax, fy));
    ts[k] = _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(dx, cx), _mm256_mul_ps(dy, cy)),
                          _mm256_mul_ps(dz, cz));
  }
  const __m256 zero = _mm256_setzero_ps();
  __m256 pos[3], neg[3], m2[3];
  for (int k = 0; k < 3; ++k)
    pos[k] = _mm256_cmp_ps(ts[k], zero, _CMP_GT_OQ),
    neg[k] = _mm256_cmp_ps(ts[k], zero, _CMP_LT_OQ);
  for (int j = 0; j < 3; ++j) m2[j] = _mm256_and_ps(pos[(j + 2) % 3], neg[(j + 1) % 3]);
  const __m256 nonzero =
      _mm256_and_ps(_mm256_and_ps(_mm256_or_ps(pos[0], neg[0]), _mm256_or_ps(pos[1], neg[1])),
                    _mm256_or_ps(pos[2], neg[2]));
  __m256i ok =
      _mm256_castps_si256(_mm256_and_ps(nonzero, _mm256_or_ps(_mm256_or_ps(m2[0], m2[1]), m2[2])));
  __m256i g[3];
  for (int k = 0; k < 3; ++k) g[k] = _mm256_load_si256(reinterpret_cast<const __m256i*>(P.g[k]));
  const __m256i gl =
      _mm256_or_si256(_mm256_or_si256(_mm256_and_si256(_mm256_castps_si256(m2[0]), g[0]),
                                      _mm256_and_si256(_mm256_castps_si256(m2[1]), g[1])),
                      _mm256_and_si256(_mm256_castps_si256(m2[2]), g[2]));
  const __m256i nb = _mm256_or_si256(
      _mm256_or_si256(_mm256_and_si256(_mm256_cmpeq_epi32(_mm256_castps_si256(t0), gl),
                                       _mm256_castps_si256(n0)),
                      _mm256_and_si256(_mm256_cmpeq_epi32(_mm256_castps_si256(t1), gl),
                                       _mm256_castps_si256(n1))),
      _mm256_or_si256(_mm256_and_si256(_mm256_cmpeq_epi32(_mm256_castps_si256(t2), gl),
                                       _mm256_castps_si256(n2)),
                      _mm256_and_si256(_mm256_cmpeq_epi32(_mm256_castps_si256(t3), gl),
                                       _mm256_castps_si256(n3))));
  ok = _mm256_andnot_si256(_mm256_cmpeq_epi32(nb, _mm256_set1_epi32(-1)), ok);
  const __m256i keep = lane_mask8(scalar);
  ok = _mm256_andnot_si256(keep, ok);
  const __m256 okf = _mm256_castsi256_ps(ok);
  const __m256 qa =
      _mm256_mul_ps(_mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(ax, dx), _mm256_mul_ps(ay, dy)),
                                  _mm256_mul_ps(az, dz)),
                    _mm256_load_ps(P.inv_dd));
  __m256 qn[3], vn[3], sn[3];
  const __m256 sign = _mm256_set1_ps(-0.0f);
  for (int k = 0; k < 3; ++k) {
    const __m256 mk = _mm256_and_ps(m2[k], okf);
    const __m256 mk1 = _mm256_and_ps(m2[(k + 1) % 3], okf);
    _mm256_store_ps(P.x[k], _mm256_blendv_ps(_mm256_load_ps(P.x[k]), ax, mk));
    _mm256_store_ps(P.y[k], _mm256_blendv_ps(_mm256_load_ps(P.y[k]), ay, mk));
    _mm256_store_ps(P.z[k], _mm256_blendv_ps(_mm256_load_ps(P.z[k]), az, mk));
    qn[k] = _mm256_blendv_ps(_mm256_load_ps(P.q[k]), qa, mk);
    vn[k] = _mm256_blendv_ps(_mm256_load_ps(P.v[k]), aw, mk);
    sn[k] = _mm256_blendv_ps(
        _mm256_blendv_ps(_mm256_load_ps(P.s[k]), _mm256_xor_ps(ts[(k + 1) % 3], sign), mk), ts[k],
        mk1);
    _mm256_store_ps(P.q[k], qn[k]);
    _mm256_store_ps(P.v[k], vn[k]);
    _mm256_store_ps(P.s[k], sn[k]);
    _mm256_store_si256(reinterpret_cast<__m256i*>(P.g[k]),
                       _mm256_castps_si256(_mm256_blendv_ps(_mm256_castsi256_ps(g[k]),
                                                            _mm256_castsi256_ps(ga), mk)));
  }
  const __m256 w0 = _mm256_max_ps(sn[1], zero), w1 = _mm256_max_ps(sn[2], zero),
               w2 = _mm256_max_ps(sn[0], zero);
  const __m256 tw = _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(w0, qn[0]), _mm256_mul_ps(w1, qn[1])),
                                  _mm256_mul_ps(w2, qn[2]));
  const __m256 vw = _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(w0, vn[0]), _mm256_mul_ps(w1, vn[1])),
                                  _mm256_mul_ps(w2, vn[2]));
  const __m256 sum = _mm256_add_ps(_mm256_add_ps(w0, w1), w2);
  const __m256 has = _mm256_cmp_ps(sum, zero, _CMP_GT_OQ);
  const __m256 one = _mm256_set1_ps(1.0f);
  const __m256 inv = _mm256_div_ps(one, _mm256_blendv_ps(one, sum, has));
  const __m256 tin = _mm256_load_ps(P.t_in), vin = _mm256_load_ps(P.v_in);
  const __m256 tc = _mm256_blendv_ps(tin, _mm256_mul_ps(tw, inv), has);
  const __m256 vc = _mm256_blendv_ps(vin, _mm256_mul_ps(vw, inv), has);
  const __m256 tout = _mm256_max_ps(tin, tc);
  _mm256_store_ps(out.t0, tin), _mm256_store_ps(out.t1, tout);
  _mm256_store_ps(out.v0, vin), _mm256_store_ps(out.v1, vc);
  _mm256_store_ps(P.t_in, _mm256_blendv_ps(tin, tout, okf));
  _mm256_store_ps(P.v_in, _mm256_blendv_ps(vin, vc, okf));
  const __m256i next_cell = _mm256_srli_epi32(nb, 2),
                next_apex = _mm256_and_si256(nb, _mm256_set1_epi32(3));
  const __m256i cells_next = _mm256_castps_si256(
      _mm256_blendv_ps(_mm256_castsi256_ps(cell), _mm256_castsi256_ps(next_cell), okf));
  _mm256_store_si256(reinterpret_cast<__m256i*>(P.cell), cells_next);
  _mm256_store_si256(reinterpret_cast<__m256i*>(P.apex),
                     _mm256_castps_si256(_mm256_blendv_ps(_mm256_castsi256_ps(apex),
                                                          _mm256_castsi256_ps(next_apex), okf)));
  // The rows' byte offsets in one shift (32 bits: past 2^28 cells an offset
  // wraps, and a prefetch of a wrong address is harmless).
  alignas(32) std::uint32_t row_off[8];
  _mm256_store_si256(reinterpret_cast<__m256i*>(row_off), _mm256_slli_epi32(cells_next, 4));
  for (int l = 0; l < 8; ++l) {
    __builtin_prefetch(reinterpret_cast<const char*>(tets) + row_off[l]);
    __builtin_prefetch(reinterpret_cast<const char*>(nbs) + row_off[l]);
  }
  return ~_mm256_movemask_ps(okf) & 255;
}

#define TSUBU_TET_WALK walk
#define TSUBU_TET_WALK_ATTRIBUTES
#define TSUBU_TET_WALK_LANES 4
#include "render/tet_packet_walk.inl"
#undef TSUBU_TET_WALK
#undef TSUBU_TET_WALK_ATTRIBUTES
#undef TSUBU_TET_WALK_LANES
#define TSUBU_TET_WALK walk8
#define TSUBU_TET_WALK_ATTRIBUTES TSUBU_TET_STEP8_ATTRIBUTES
#define TSUBU_TET_WALK_LANES 8
#include "render/tet_packet_walk.inl"
#undef TSUBU_TET_WALK
#undef TSUBU_TET_WALK_ATTRIBUTES
#undef TSUBU_TET_WALK_LANES

template <int Lanes, class Begin, class OnSegment, class End>
void walk_rays_in_lanes(const TetMesh& mesh, int count, Begin&& begin, OnSegment&& on_segment,
                        End&& end, EntryHint* hint) {
  static_assert(Lanes == 4 || Lanes == kTetWideLanes);
  if constexpr (Lanes == kTetWideLanes)
    if (tet_lanes_avx2()) return TetPacket<8>::walk8(mesh, count, begin, on_segment, end, hint);
  TetPacket<4>::walk(mesh, count, begin, on_segment, end, hint);
}
#else
template <int Lanes, class Begin, class OnSegment, class End>
void walk_rays_in_lanes(const TetMesh& mesh, int count, Begin&& begin, OnSegment&& on_segment,
                        End&& end, EntryHint* hint) {
  for (int i = 0; i < count; ++i) {
    TetRayStart r;
    if (!begin(0, i, r)) continue;
    TetWalker(mesh, r.o, r.d)
        .walk(
            r.t_min, r.t_max, r.start_cells, [&](const TetSegment& s) { return on_segment(0, s); },
            nullptr, hint);
    end(0, i);
  }
}
#endif

}  // namespace tsubu::detail
