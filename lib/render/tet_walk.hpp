// The per-ray walk through a prepared tetrahedral mesh (internal), shared by
// the exact and the stochastic tetrahedra renderers and meant for a later
// multi-object exact compositor: it reports the ordered segments
// [t0, t1] x (value at t0, value at t1) of one ray between t_min and t_max.
//
// Exit faces are chosen from Plücker side products on edges (Platis &
// Theoharis, "Fast ray-tetrahedron intersection using Plücker coordinates",
// J. Graphics Tools 8(4), 2003). For the ray (o, d) and the edge from node i
// to node j, side(i, j) = d . ((p_i - o) x (p_j - o)): its sign tells on
// which side of the edge the ray passes. It is always computed in one
// canonical direction, from the lower global node index to the higher, and
// negated for the other direction, so every cell around an edge sees the same
// value. A cell's exit face is then a function of the signs on the edges it
// shares with its neighbours, the next cell's entry face is exactly this exit
// face, and the ray cannot slip through a crack between two cells. The
// canonical direction costs nothing: without FMA contraction, p_j x p_i is
// computed from the same two products per component as p_i x p_j, subtracted
// the other way round, so it is exactly the negation (up to the sign of a
// zero), and so is its dot product with d; the walk therefore computes
// d . (p_i x p_j) in whatever order the face holds the two ends.
//
// Ties: a side product that is exactly 0 (the ray meets the edge line: a ray
// through a vertex, along a face or an edge) takes the sign the ray would have
// if its origin moved by e*u + e^2*w, with u, w perpendicular to d and e -> 0
// (simulation of simplicity, Edelsbrunner & Mücke 1990): the sign of
// u . ((p_i - p_j) x d), else of w . ((p_i - p_j) x d). That is one consistent
// perturbed ray for the whole mesh. Only an edge parallel to the ray keeps
// sign 0; it never opens a face. If a degenerate (flat) cell still leaves no
// face consistent, the face with the largest smallest margin is taken.
//
// The crossing point of a face and the value there come from the same
// products: the barycentric weight of a face vertex is the side product of the
// opposite edge (clamped at 0), so the point and the value are interpolated
// linearly on the face; t never decreases along the walk. On a boundary face
// the walk asks Embree for the next front-facing boundary face (non-convex
// meshes, holes). Cost per step: one cell, one node and one neighbour load,
// three cross and dot products, done as one in the lanes of the face's three
// vertices (tet_lanes.hpp: SSE2, or its scalar twin with the same bytes).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <span>
#include <utility>

#include "render/tet_lanes.hpp"
#include "render/tet_mesh.hpp"

namespace tsubu::detail {

struct TetSegment {
  std::uint32_t cell;
  float t0, t1;  // ray parameters (the ray's own units)
  float v0, v1;  // values at t0 and t1 (node values linear along the segment, or the cell value)
};

struct WalkCounters {
  std::uint64_t steps = 0;    // cells visited
  std::uint64_t entries = 0;  // times the ray entered the mesh
  std::uint64_t hinted = 0;   // entries found by the EntryHint, without Embree
  bool truncated = false;     // stopped by the step limit (a degenerate cycle)
};

inline constexpr int kTetFaceVerts[4][3] = {{1, 2, 3}, {0, 2, 3}, {0, 1, 3}, {0, 1, 2}};

// For the signs of three side products as bits (p: lanes > 0, n: lanes < 0;
// a zero lane in neither), the k with s_{k+1} > 0 and s_k < 0 (at most one
// exists), or -1. Index p | n << 3.
inline constexpr auto kExitBySigns = [] {
  std::array<std::int8_t, 64> t{};
  for (int i = 0; i < 64; ++i) {
    int s[3];
    for (int l = 0; l < 3; ++l) s[l] = ((i >> l) & 1) - ((i >> (l + 3)) & 1);
    t[std::size_t(i)] = -1;
    for (int k = 0; k < 3; ++k)
      if (s[(k + 1) % 3] > 0 && s[k] < 0) t[std::size_t(i)] = std::int8_t(k);
  }
  return t;
}();
inline constexpr int kNextLane[3] = {1, 2, 0};
inline constexpr int kPrevLane[3] = {2, 0, 1};
// The same table giving the lane the exit face leaves out, k + 2 (mod 3), or
// -1: what the next cell depends on, one load after the signs.
inline constexpr auto kLeftOutBySigns = [] {
  std::array<std::int8_t, 64> t{};
  for (std::size_t i = 0; i < 64; ++i)
    t[i] =
        kExitBySigns[i] < 0 ? std::int8_t(-1) : std::int8_t(kNextLane[kNextLane[kExitBySigns[i]]]);
  return t;
}();

// The boundary face a neighbouring ray entered through (kept per tile by a
// caller walking pixel after pixel): on a convex mesh it is tested before
// Embree is asked, which gives the same face when the ray crosses it.
struct EntryHint {
  std::uint32_t boundary = kNoNeighbor;  // index into TetMesh::boundary_codes
};

template <class Lanes>
class BasicTetWalker {
  template <int>
  friend class TetPacket;  // the same step for rays in lanes (tet_packet.hpp)

 public:
  // A mesh-space ray; d need not be unit length, t is in units of d.
  BasicTetWalker(const TetMesh& mesh, const glm::vec3& o, const glm::vec3& d)
      : m_(mesh),
        o_(o),
        d_(d),
        o4_(Lanes::set(o.x, o.y, o.z, 0.0f)),
        dx_(Lanes::splat(d.x)),
        dy_(Lanes::splat(d.y)),
        dz_(Lanes::splat(d.z)) {
    const float dd = glm::dot(d, d);
    inv_dd_ = dd > 0.0f ? 1.0f / dd : 0.0f;
    inv_dd4_ = Lanes::splat(inv_dd_);
    const glm::vec3 a = glm::abs(d);
    const glm::vec3 axis = a.x <= a.y && a.x <= a.z ? glm::vec3(1, 0, 0)
                           : a.y <= a.z             ? glm::vec3(0, 1, 0)
                                                    : glm::vec3(0, 0, 1);
    u_ = glm::cross(d, axis);
    w_ = glm::cross(d, u_);
  }

  // Calls on_segment(const TetSegment&) for each segment of positive length
  // in [t_min, t_max], front to back; on_segment returns false to stop.
  // start_cells: the cells holding o + t_min d (camera inside the mesh; from
  // TetMesh::locate_all), tried in order until the (perturbed) ray crosses
  // one; when empty or none is crossed, the walk starts at the first
  // boundary entry.
  // hint: see EntryHint (null: always ask Embree).
  template <class OnSegment>
  void walk(float t_min, float t_max, std::span<const std::uint32_t> start_cells,
            OnSegment&& on_segment, WalkCounters* counters = nullptr,
            EntryHint* hint = nullptr) const;

 private:
  // A face as the ray sees it: vertex k in lane k (lane 3 unused), ordered so
  // that the ray passes with every side >= 0.
  struct Face {
    Lanes x, y, z;  // positions relative to the ray origin
    Lanes q;        // ray parameter of each vertex's foot on the ray: p . d / (d . d)
    Lanes v;        // values
    Lanes s;        // side(g0, g1), side(g1, g2), side(g2, g0)
    // Node ids. Indexed by the exit lane, which is random along a walk: an
    // array load and store, not a branch (three scalars chosen by `?:`
    // compiled to two mispredicted branches per step: 10% slower).
    std::uint32_t g[3];
    glm::vec3 p(int k) const { return {x.get(k), y.get(k), z.get(k)}; }
  };

 public:
  // The same walk one cell at a time: walk() is start() then step() until it
  // returns false, then finish().
  struct Cursor {
    std::uint32_t cell = kNoCell;
    int apex_local = 0;
    Face face{};
    float t_in = 0.0f, v_in = 0.0f, t_min = 0.0f, t_max = 0.0f;
    std::uint64_t steps_left = 0, steps = 0, entries = 0, hinted = 0;
    bool cell_data = false, truncated = false;
  };
  // false when the ray has nothing to walk (then finish() still counts).
  template <class OnSegment>
  bool start(Cursor& c, float t_min, float t_max, std::span<const std::uint32_t> start_cells,
             OnSegment& on_segment, EntryHint* hint = nullptr) const;
  // One cell; false when the walk is over.
  template <class OnSegment>
  [[gnu::always_inline]] bool step(Cursor& c, OnSegment& on_segment) const;
  static void finish(const Cursor& c, WalkCounters* counters) {
    if (!counters) return;
    counters->steps += c.steps, counters->entries += c.entries, counters->hinted += c.hinted;
    counters->truncated = counters->truncated || c.truncated;
  }

 private:
  // Where the walk goes on after entering through a boundary face.
  struct Entry {
    Face face;
    std::uint32_t cell;
    int apex_local;
    float t_in, v_in;
    std::uint32_t boundary;  // the face's index in TetMesh::boundary_codes
  };
  // Emits [t0, t1] clipped to [t_min, t_max]; false when the walk should stop.
  template <class OnSegment>
  bool emit(const Cursor& c, std::uint32_t cell, float t0, float t1, float v0, float v1,
            OnSegment& on_segment) const {
    return emit_inline(c, cell, t0, t1, v0, v1, on_segment);
  }
  // The same, always inlined (the lanes' walk: each lane's segment code in
  // place; the scalar step leaves the choice to the compiler, as before).
  template <class OnSegment>
  [[gnu::always_inline]] bool emit_inline(const Cursor& c, std::uint32_t cell, float t0, float t1,
                                          float v0, float v1, OnSegment& on_segment) const;
  // Enters through boundary face b found by Embree at t_hit. Returned by
  // value (not written through the cursor) so that the cursor can stay in
  // registers in the step loop.
  Entry enter(std::uint32_t b, float t_hit, float t_floor) const;
  // Enters through boundary face b if the (perturbed) ray goes into the mesh
  // through it, well inside [t_min, t_max]: on a convex mesh, the face Embree
  // would lead to (the one front-facing face the ray's line crosses).
  bool enter_by_hint(std::uint32_t b, float t_min, float t_max, Entry& e) const;
  // The same for a face whose wound sides s_k (side(p_k, p_k+1) of
  // TetMesh::boundary_nodes[b]'s positions p relative to the origin, as
  // enter_near computes them) are all < 0: load_face's face is then these
  // nodes in the reverse order from the cell's first face vertex, with the
  // sides negated (the same floats: the sides of the reversed edges are
  // exactly the negations, and none is 0), so they are not computed again.
  bool enter_by_sides(std::uint32_t b, float s0, float s1, float s2, float t_min, float t_max,
                      Entry& e) const;
  // The entry through oriented face e.face of boundary face b, if well inside [t_min, t_max].
  bool enter_face(std::uint32_t b, float t_min, float t_max, Entry& e) const;
  // The same from face b or a boundary face near it (on a convex mesh): a
  // walk over the boundary, from each front-facing face across the edge the
  // ray passes furthest outside of, until a face the ray passes inside of
  // every edge, given to enter_by_hint. Only enter_by_hint decides; the
  // walk's three side products per face (no load_face, no ties) only choose
  // the face it is given, and a walk that leaves the front faces or takes
  // more than kHintFaces faces gives up (Embree is asked).
  bool enter_near(std::uint32_t b, float t_min, float t_max, Entry& e) const;
  static constexpr int kHintFaces = 8;
  // Leaves the cursor's cell through its local face `exit_local` at t_out
  // to `nb`, its neighbour entry there (neighbors[c.cell][exit_local]);
  // false when the ray has left the mesh for good.
  [[gnu::always_inline]] bool leave(Cursor& c, int exit_local, std::uint32_t nb, float t_out) const;
  // The boundary case of leave: the next entry after leaving `cell` through
  // its boundary face `exit_local` (not inlined, and not given the cursor,
  // which then stays in registers).
  [[gnu::noinline]] bool reenter(std::uint32_t cell, int exit_local, float t_out, float t_max,
                                 Entry& e) const;

  // Entry i of a cell's 4 ids. glm's operator[] is a switch on i, and i
  // (the apex, the exit face) is random along a walk: as a branch it
  // mispredicts; an indexed load does not branch.
  static std::uint32_t at(const glm::uvec4& v, int i) {
    return reinterpret_cast<const std::uint32_t*>(&v)[i];
  }
  glm::vec3 rel(std::uint32_t node) const { return glm::vec3(m_.nodes[node]) - o_; }
  // side(i, j) from the ends' positions relative to the origin (see the top:
  // side(j, i) is exactly -side(i, j), no canonical order is needed).
  float side(const glm::vec3& pi, const glm::vec3& pj) const {
    return glm::dot(d_, glm::cross(pi, pj));
  }
  // The sign of side(i, j) for the perturbed ray.
  int sign(float s, std::uint32_t gi, const glm::vec3& pi, std::uint32_t gj,
           const glm::vec3& pj) const {
    const int r = int(s > 0.0f) - int(s < 0.0f);
    if (r != 0) [[likely]]
      return r;
    const bool flip = gi > gj;
    const glm::vec3 e = flip ? glm::cross(pj - pi, d_) : glm::cross(pi - pj, d_);
    float q = glm::dot(u_, e);
    if (q == 0.0f) q = glm::dot(w_, e);
    const int sg = int(q > 0.0f) - int(q < 0.0f);
    return flip ? -sg : sg;
  }
  // The point where the ray crosses a face, as t and value; false if the
  // weights vanish (a face seen edge-on). The weight of vertex k is the side
  // of the opposite edge, clamped at 0 (NaN counts 0).
  bool cross_face(const Face& f, float& t, float& v) const {
    const Lanes w = f.s.rot().positive_part();
    // t of the crossing point p = sum w_k p_k / sum w_k is p . d / (d . d),
    // i.e. the same weights on the vertices' own ray parameters (3 products
    // instead of the point's 9 and a dot product).
    float tw, vw, sum;
    Lanes::sum3(w * f.q, w * f.v, w, tw, vw, sum);
    if (!(sum > 0.0f)) return false;
    const float inv = 1.0f / sum;
    t = tw * inv;
    v = vw * inv;
    return true;
  }
  // Loads face `local` of `cell` and orients it so the ray passes positively.
  Face load_face(std::uint32_t cell, int local) const;
  // The perturbed ray passes through the (oriented) face.
  bool passes(const Face& f) const {
    for (int k = 0; k < 3; ++k) {
      const int j = kNextLane[k];
      if (sign(f.s.get(k), f.g[k], f.p(k), f.g[j], f.p(j)) <= 0) return false;
    }
    return true;
  }
  // ... and goes into the mesh through boundary face b: a positively
  // oriented face's normal (p1 - p0) x (p2 - p0) points along d.
  bool enters(const Face& f, std::uint32_t b) const {
    const glm::vec3 p0 = f.p(0);
    return passes(f) &&
           glm::dot(m_.boundary_normals[b], glm::cross(f.p(1) - p0, f.p(2) - p0)) < 0.0f;
  }
  // The exit k of a step whose signs have a zero (ties: the perturbed ray's
  // signs) or fit no face (a degenerate cell: the largest smallest margin).
  int exit_of_ties(const Face& f, const Lanes& ts, std::uint32_t ga, const glm::vec3& pa, int pos,
                   int neg) const;

  const TetMesh& m_;
  glm::vec3 o_, d_, u_, w_;
  float inv_dd_;
  Lanes o4_, dx_, dy_, dz_, inv_dd4_;
};

using TetWalker = BasicTetWalker<WalkLanes>;

template <int W>
class TetPacket;  // four or eight rays in lanes (tet_packet.hpp)

template <class Lanes>
typename BasicTetWalker<Lanes>::Face BasicTetWalker<Lanes>::load_face(std::uint32_t cell,
                                                                      int local) const {
  std::uint32_t g[3];
  glm::vec3 p[3];
  float q[3], v[3], s[3];
  const glm::uvec4& t = m_.tets[cell];
  for (int k = 0; k < 3; ++k) {
    g[k] = at(t, kTetFaceVerts[local][k]);
    const glm::vec4 n = m_.nodes[g[k]];
    p[k] = glm::vec3(n) - o_;
    q[k] = glm::dot(p[k], d_) * inv_dd_;
    v[k] = n.w;
  }
  int votes = 0;
  for (int k = 0; k < 3; ++k) {
    const int j = kNextLane[k];
    s[k] = side(p[k], p[j]);
    votes += sign(s[k], g[k], p[k], g[j], p[j]);
  }
  if (votes < 0 || (votes == 0 && s[0] + s[1] + s[2] < 0.0f)) {
    // Reverse (g0, g1, g2) to (g0, g2, g1): the sides become -s2, -s1, -s0.
    std::swap(g[1], g[2]);
    std::swap(p[1], p[2]);
    std::swap(q[1], q[2]);
    std::swap(v[1], v[2]);
    const float s0 = s[0], s1 = s[1], s2 = s[2];
    s[0] = -s2, s[1] = -s1, s[2] = -s0;
  }
  Face f;
  f.x = Lanes::set(p[0].x, p[1].x, p[2].x, 0.0f);
  f.y = Lanes::set(p[0].y, p[1].y, p[2].y, 0.0f);
  f.z = Lanes::set(p[0].z, p[1].z, p[2].z, 0.0f);
  f.q = Lanes::set(q[0], q[1], q[2], 0.0f);
  f.v = Lanes::set(v[0], v[1], v[2], 0.0f);
  f.s = Lanes::set(s[0], s[1], s[2], 0.0f);
  f.g[0] = g[0], f.g[1] = g[1], f.g[2] = g[2];
  return f;
}

template <class Lanes>
template <class OnSegment>
inline bool BasicTetWalker<Lanes>::emit_inline(const Cursor& c, std::uint32_t cell, float t0,
                                               float t1, float v0, float v1,
                                               OnSegment& on_segment) const {
  if (c.cell_data) v0 = v1 = m_.cell_values[cell];
  if (t1 <= c.t_min) return true;
  if (t0 >= c.t_max) return false;
  if (t1 > t0) {
    const bool last = t1 > c.t_max;
    if (t0 < c.t_min || last) {  // clip, interpolating the value (t1 > t0: no division by 0)
      const float slope = (v1 - v0) / (t1 - t0);
      if (t0 < c.t_min) v0 += slope * (c.t_min - t0), t0 = c.t_min;
      if (last) v1 = v0 + slope * (c.t_max - t0), t1 = c.t_max;
    }
    if (t1 > t0 && !on_segment(TetSegment{cell, t0, t1, v0, v1})) return false;
    return !last;
  }
  return true;
}

#define TSUBU_TET_WALK_ENTRIES
#include "render/tet_walk_entries.inl"
#undef TSUBU_TET_WALK_ENTRIES

template <class Lanes>
inline bool BasicTetWalker<Lanes>::leave(Cursor& c, int exit_local, std::uint32_t nb,
                                         float t_out) const {
  if (nb != kNoNeighbor) [[likely]] {
    c.cell = nb >> 2;
    c.apex_local = int(nb & 3);
    return true;
  }
  Entry e;
  if (!reenter(c.cell, exit_local, t_out, c.t_max, e)) return false;
  c.face = e.face, c.cell = e.cell, c.apex_local = e.apex_local, c.t_in = e.t_in, c.v_in = e.v_in;
  ++c.entries;
  return true;
}

template <class Lanes>
int BasicTetWalker<Lanes>::exit_of_ties(const Face& f, const Lanes& ts, std::uint32_t ga,
                                        const glm::vec3& pa, int pos, int neg) const {
  if ((pos | neg) != 7) {
    pos = neg = 0;
    for (int l = 0; l < 3; ++l) {
      const int sg = sign(ts.get(l), f.g[l], f.p(l), ga, pa);
      pos |= int(sg > 0) << l, neg |= int(sg < 0) << l;
    }
  }
  int k = kExitBySigns[std::size_t(pos | neg << 3)];
  if (k < 0) {
    float best = -INFINITY;
    for (int j = 0; j < 3; ++j) {
      const float score = std::min(ts.get(kNextLane[j]), -ts.get(j));
      if (score > best) best = score, k = j;
    }
    if (k < 0) k = 0;  // NaN scores: cannot happen for finite input, but never index -1
  }
  return k;
}

template <class Lanes>
template <class OnSegment>
inline bool BasicTetWalker<Lanes>::step(Cursor& c, OnSegment& on_segment) const {
  if (c.steps_left-- == 0) {
    c.truncated = true;
    return false;
  }
  ++c.steps;
  Face& f = c.face;
  const glm::uvec4 tv = m_.tets[c.cell];
  const std::uint32_t ga = at(m_.tets[c.cell], c.apex_local);  // a load, not a copy's element
  const Lanes an = Lanes::load(&m_.nodes[ga].x);
  const Lanes pa = an - o4_;  // lanes x, y, z relative to the origin, and the value
  const Lanes ax = pa.b0(), ay = pa.b1(), az = pa.b2();
  // The three sides side(g_k, apex) = d . (p_k x p_apex), lane k, as glm's
  // cross and dot products compute them.
  const Lanes ts =
      dx_ * (f.y * az - ay * f.z) + dy_ * (f.z * ax - az * f.x) + dz_ * (f.x * ay - ax * f.y);
  // Exit through face (g_k, g_k+1, apex) when the ray passes left of
  // g_k+1 -> apex and of apex -> g_k, i.e. side(g_k+1, apex) > 0 and
  // side(g_k, apex) < 0. At most one k can hold; the lane k2 = k + 2 the
  // exit face leaves out is found from the signs without a data-dependent
  // branch in the common case (below).
  // Off the critical path (while the node loads): for each lane, the local
  // index of its vertex in the cell and the neighbour across the face that
  // leaves it out, so that the next cell is picked from them by the signs.
  const glm::uvec4 nv = m_.neighbors[c.cell];
  int loc[3];
  std::uint32_t nbl[3];
  for (int l = 0; l < 3; ++l) {
    const std::uint32_t gl = f.g[l];
    loc[l] = Lanes::local_index(tv, gl);
    nbl[l] = at(nv, loc[l]);
  }
  const int pos = ts.positive_bits() & 7, neg = ts.negative_bits() & 7;
  int k2 = kLeftOutBySigns[std::size_t(pos | neg << 3)];
  // Lane k2 as a mask, straight from the sides (the same lane as the table's
  // when no side is 0 and a face fits), and the next cell picked by it: the
  // chain to the next cell has no movemask, table or stack load.
  Lanes m2 = ts.left_out_mask();
  std::uint32_t nb;
  if ((pos | neg) != 7 || k2 < 0) [[unlikely]] {
    k2 = kPrevLane[exit_of_ties(f, ts, ga, glm::vec3(pa.get(0), pa.get(1), pa.get(2)), pos, neg)];
    m2 = Lanes::mask_of(kLaneMasks[k2]);
    nb = nbl[k2];
  } else {
    nb = Lanes::pick(m2, nbl[0], nbl[1], nbl[2]);
  }
  const int exit_local = loc[k2];  // the face opposite the vertex the exit face leaves out
  // The exit face (g_k, g_k+1, apex) replaces the entry face in place: the
  // apex takes lane k2, which keeps the lanes' cyclic order, so the sides
  // become s_k (kept), side(g_k+1, apex) in lane k1 = k2 - 1 (the mask
  // rotated) and side(apex, g_k) = -side(g_k, apex) in lane k2.
  const Lanes m1 = m2.rot();
  f.g[k2] = ga;
  f.x = Lanes::select(m2, ax, f.x);
  f.y = Lanes::select(m2, ay, f.y);
  f.z = Lanes::select(m2, az, f.z);
  f.q = Lanes::select(m2, (ax * dx_ + ay * dy_ + az * dz_) * inv_dd4_, f.q);
  f.v = Lanes::select(m2, an.b3(), f.v);
  f.s = Lanes::select(m1, ts, Lanes::select(m2, -ts.rot(), f.s));
  float t_out, v_out;
  if (!cross_face(f, t_out, v_out)) t_out = c.t_in, v_out = c.v_in;
  t_out = std::max(t_out, c.t_in);
  // Fetch the next cell while the caller integrates this segment: the walk
  // is bound by the latency of the cell -> node chain, not by arithmetic.
  if (nb != kNoNeighbor) {
    __builtin_prefetch(&m_.tets[nb >> 2]);
    __builtin_prefetch(&m_.neighbors[nb >> 2]);
  }
  if (!emit(c, c.cell, c.t_in, t_out, c.v_in, v_out, on_segment)) return false;
  c.t_in = t_out;
  c.v_in = v_out;
  // nb, not a second load of neighbors[c.cell][exit_local], which hung
  // off the stack load of exit_local: one dependent load less per step.
  return leave(c, exit_local, nb, t_out);
}

template <class Lanes>
template <class OnSegment>
void BasicTetWalker<Lanes>::walk(float t_min, float t_max,
                                 std::span<const std::uint32_t> start_cells, OnSegment&& on_segment,
                                 WalkCounters* counters, EntryHint* hint) const {
  Cursor c;
  if (start(c, t_min, t_max, start_cells, on_segment, hint))
    while (step(c, on_segment)) {
    }
  finish(c, counters);
}

}  // namespace tsubu::detail
