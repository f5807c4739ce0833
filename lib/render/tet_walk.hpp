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
// face, and the ray cannot slip through a crack between two cells.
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
// three cross and dot products.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <span>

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
  bool truncated = false;     // stopped by the step limit (a degenerate cycle)
};

class TetWalker {
 public:
  // A mesh-space ray; d need not be unit length, t is in units of d.
  TetWalker(const TetMesh& mesh, const glm::vec3& o, const glm::vec3& d) : m_(mesh), o_(o), d_(d) {
    const float dd = glm::dot(d, d);
    inv_dd_ = dd > 0.0f ? 1.0f / dd : 0.0f;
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
  template <class OnSegment>
  void walk(float t_min, float t_max, std::span<const std::uint32_t> start_cells,
            OnSegment&& on_segment, WalkCounters* counters = nullptr) const;

 private:
  struct Face {
    std::uint32_t g[3];
    glm::vec3 p[3];  // positions relative to the ray origin
    float q[3];      // ray parameter of each vertex's foot on the ray: p . d / (d . d)
    float v[3];
    float s[3];  // side(g0, g1), side(g1, g2), side(g2, g0): the ray passes with all >= 0
  };

 public:
  // The same walk one cell at a time, so that a caller can interleave several
  // rays and overlap their memory loads (a step is bound by the latency of
  // the cell -> node chain): walk() is start() then step() until it returns
  // false, then finish().
  struct Cursor {
    std::uint32_t cell = kNoCell;
    int apex_local = 0;
    Face face{};
    float t_in = 0.0f, v_in = 0.0f, t_min = 0.0f, t_max = 0.0f;
    std::uint64_t steps_left = 0, steps = 0, entries = 0;
    bool cell_data = false, truncated = false;
  };
  // false when the ray has nothing to walk (then finish() still counts).
  template <class OnSegment>
  bool start(Cursor& c, float t_min, float t_max, std::span<const std::uint32_t> start_cells,
             OnSegment& on_segment) const;
  // One cell; false when the walk is over.
  template <class OnSegment>
  bool step(Cursor& c, OnSegment& on_segment) const;
  static void finish(const Cursor& c, WalkCounters* counters) {
    if (!counters) return;
    counters->steps += c.steps, counters->entries += c.entries;
    counters->truncated = counters->truncated || c.truncated;
  }
  // Loads what the cursor's next step needs early, before the caller steps
  // other rays: the apex node of its cell (whose record the last step prefetched).
  void prefetch(const Cursor& c) const {
    __builtin_prefetch(&m_.nodes[at(m_.tets[c.cell], c.apex_local)]);
  }

 private:
  // Emits [t0, t1] clipped to [t_min, t_max]; false when the walk should stop.
  template <class OnSegment>
  bool emit(const Cursor& c, std::uint32_t cell, float t0, float t1, float v0, float v1,
            OnSegment& on_segment) const;
  // Enters through boundary face b found by Embree at t_hit.
  void enter(Cursor& c, std::uint32_t b, float t_hit, float t_floor) const;
  // Leaves the cursor's cell through its local face `exit_local` at t_out;
  // false when the ray has left the mesh for good.
  bool leave(Cursor& c, int exit_local, float t_out) const;

  // Entry i of a cell's 4 ids. glm's operator[] is a switch on i, and i
  // (the apex, the exit face) is random along a walk: as a branch it
  // mispredicts; an indexed load does not branch.
  static std::uint32_t at(const glm::uvec4& v, int i) {
    return reinterpret_cast<const std::uint32_t*>(&v)[i];
  }
  glm::vec3 rel(std::uint32_t node) const { return glm::vec3(m_.nodes[node]) - o_; }
  float side(std::uint32_t gi, const glm::vec3& pi, std::uint32_t gj, const glm::vec3& pj) const {
    // Canonical direction (lower id first), selected without a branch: the
    // order of the two ids is random along a walk, a branch would mispredict.
    const bool flip = gi > gj;
    const glm::vec3 a = flip ? pj : pi, b = flip ? pi : pj;
    const float v = glm::dot(d_, glm::cross(a, b));
    return flip ? -v : v;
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
  // weights vanish (a face seen edge-on).
  bool cross_face(const Face& f, float& t, float& v) const {
    const float w0 = std::max(f.s[1], 0.0f), w1 = std::max(f.s[2], 0.0f),
                w2 = std::max(f.s[0], 0.0f);
    const float sum = w0 + w1 + w2;
    if (!(sum > 0.0f)) return false;
    const float inv = 1.0f / sum;
    // t of the crossing point p = sum w_k p_k / sum w_k is p . d / (d . d),
    // i.e. the same weights on the vertices' own ray parameters (3 products
    // instead of the point's 9 and a dot product).
    t = (w0 * f.q[0] + w1 * f.q[1] + w2 * f.q[2]) * inv;
    v = (w0 * f.v[0] + w1 * f.v[1] + w2 * f.v[2]) * inv;
    return true;
  }
  // Loads face `local` of `cell` and orients it so the ray passes positively.
  Face load_face(std::uint32_t cell, int local) const;
  // The perturbed ray passes through the (oriented) face.
  bool passes(const Face& f) const {
    for (int k = 0; k < 3; ++k) {
      const int j = (k + 1) % 3;
      if (sign(f.s[k], f.g[k], f.p[k], f.g[j], f.p[j]) <= 0) return false;
    }
    return true;
  }
  // ... and goes into the mesh through boundary face b: a positively
  // oriented face's normal (p1 - p0) x (p2 - p0) points along d.
  bool enters(const Face& f, std::uint32_t b) const {
    return passes(f) &&
           glm::dot(m_.boundary_normals[b], glm::cross(f.p[1] - f.p[0], f.p[2] - f.p[0])) < 0.0f;
  }

  const TetMesh& m_;
  glm::vec3 o_, d_, u_, w_;
  float inv_dd_;
};

inline constexpr int kTetFaceVerts[4][3] = {{1, 2, 3}, {0, 2, 3}, {0, 1, 3}, {0, 1, 2}};

// For each pattern of the signs (s0, s1, s2) in {-1, 0, 1}^3, the k with
// s_{k+1} > 0 and s_k < 0 (at most one exists), or -1.
inline constexpr auto kExitByPattern = [] {
  std::array<int, 27> t{};
  for (int i = 0; i < 27; ++i) {
    const int s[3] = {i / 9 - 1, (i / 3) % 3 - 1, i % 3 - 1};
    t[std::size_t(i)] = -1;
    for (int k = 0; k < 3; ++k)
      if (s[(k + 1) % 3] > 0 && s[k] < 0) t[std::size_t(i)] = k;
  }
  return t;
}();

inline TetWalker::Face TetWalker::load_face(std::uint32_t cell, int local) const {
  Face f;
  const glm::uvec4& v = m_.tets[cell];
  for (int k = 0; k < 3; ++k) {
    f.g[k] = at(v, kTetFaceVerts[local][k]);
    const glm::vec4 n = m_.nodes[f.g[k]];
    f.p[k] = glm::vec3(n) - o_;
    f.q[k] = glm::dot(f.p[k], d_) * inv_dd_;
    f.v[k] = n.w;
  }
  int votes = 0;
  for (int k = 0; k < 3; ++k) {
    const int j = (k + 1) % 3;
    f.s[k] = side(f.g[k], f.p[k], f.g[j], f.p[j]);
    votes += sign(f.s[k], f.g[k], f.p[k], f.g[j], f.p[j]);
  }
  if (votes < 0 || (votes == 0 && f.s[0] + f.s[1] + f.s[2] < 0.0f)) {
    // Reverse (g0, g1, g2) to (g0, g2, g1): the sides become -s2, -s1, -s0.
    std::swap(f.g[1], f.g[2]);
    std::swap(f.p[1], f.p[2]);
    std::swap(f.q[1], f.q[2]);
    std::swap(f.v[1], f.v[2]);
    const float s0 = f.s[0], s1 = f.s[1], s2 = f.s[2];
    f.s[0] = -s2, f.s[1] = -s1, f.s[2] = -s0;
  }
  return f;
}

template <class OnSegment>
bool TetWalker::emit(const Cursor& c, std::uint32_t cell, float t0, float t1, float v0, float v1,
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

// Embree's choice among faces meeting at an edge or a node need not be the
// one the perturbed ray crosses; then the faces around the hit face's nodes
// are searched for the one it does cross.
inline void TetWalker::enter(Cursor& c, std::uint32_t b, float t_hit, float t_floor) const {
  std::uint32_t code = m_.boundary_codes[b];
  c.face = load_face(code >> 2, int(code & 3));
  if (!enters(c.face, b)) {
    bool found = false;
    for (int k = 0; k < 3 && !found; ++k) {
      const std::uint32_t n = c.face.g[k];
      for (std::uint32_t i = m_.boundary_star_offsets[n];
           i < m_.boundary_star_offsets[n + 1] && !found; ++i) {
        const std::uint32_t b2 = m_.boundary_star[i];
        if (b2 == b) continue;
        const std::uint32_t c2 = m_.boundary_codes[b2];
        const Face f2 = load_face(c2 >> 2, int(c2 & 3));
        if (enters(f2, b2)) c.face = f2, code = c2, found = true;
      }
    }
    if (!found) c.face = load_face(code >> 2, int(code & 3));
  }
  c.cell = code >> 2;
  c.apex_local = int(code & 3);
  float v = 0.0f;
  if (!cross_face(c.face, c.t_in, v))
    c.t_in = t_hit, v = (c.face.v[0] + c.face.v[1] + c.face.v[2]) / 3.0f;
  c.t_in = std::max(c.t_in, t_floor);
  c.v_in = v;
  ++c.entries;
}

inline bool TetWalker::leave(Cursor& c, int exit_local, float t_out) const {
  const std::uint32_t nb = at(m_.neighbors[c.cell], exit_local);
  if (nb != kNoNeighbor) {
    c.cell = nb >> 2;
    c.apex_local = int(nb & 3);
    return true;
  }
  std::uint32_t code;
  float t_hit;
  if (!m_.next_entry(o_, d_, t_out, c.t_max, c.cell * 4 + std::uint32_t(exit_local), code, t_hit))
    return false;
  enter(c, code, t_hit, t_out);
  return true;
}

template <class OnSegment>
bool TetWalker::start(Cursor& c, float t_min, float t_max,
                      std::span<const std::uint32_t> start_cells, OnSegment& on_segment) const {
  c = Cursor{};
  c.t_min = t_min, c.t_max = t_max, c.t_in = t_min;
  if (!(t_min < t_max) || m_.tets.empty()) return false;
  c.cell_data = !m_.cell_values.empty();
  c.steps_left = 2 * std::uint64_t(m_.tets.size()) + 64;
  // A ray starting inside the mesh (camera inside): the start cell's exit
  // face is the crossed face whose positive orientation (its normal along d)
  // points out of the cell, away from the opposite vertex; the other crossed
  // face is the entry. Deciding by orientation, not by the two t (which are
  // equal, up to rounding, when the ray grazes the cell at the eye), keeps the
  // walk going forward.
  for (const std::uint32_t start_cell : start_cells) {
    int exit_local = -1;
    float t_exit = 0.0f, v_exit = 0.0f, t_back = 0.0f, v_back = 0.0f;
    bool has_back = false;
    float exit_score = 0.0f;
    Face exit_face{};
    for (int f = 0; f < 4; ++f) {
      const Face F = load_face(start_cell, f);
      float t, v;
      if (!passes(F) || !cross_face(F, t, v)) continue;
      const glm::vec3 apex = rel(at(m_.tets[start_cell], f));
      // < 0: the face's positive normal points away from the cell.
      const float out = glm::dot(glm::cross(F.p[1] - F.p[0], F.p[2] - F.p[0]), apex - F.p[0]);
      const bool better = exit_local < 0 || out < exit_score || (out == exit_score && t > t_exit);
      if (better) {
        if (exit_local >= 0) has_back = true, t_back = t_exit, v_back = v_exit;
        exit_local = f, t_exit = t, v_exit = v, exit_face = F, exit_score = out;
      } else {
        has_back = true, t_back = t, v_back = v;
      }
    }
    if (exit_local >= 0 && !(exit_score < 0.0f) && has_back)
      continue;  // degenerate: try the next cell
    if (exit_local >= 0) {
      c.cell = start_cell;
      ++c.entries;
      const float t_out = std::max(t_exit, t_min);
      float v_start = v_exit;
      if (has_back && t_exit > t_back)
        v_start = v_back + (v_exit - v_back) * ((t_min - t_back) / (t_exit - t_back));
      c.face = exit_face;
      c.t_in = t_out;
      c.v_in = v_exit;
      return emit(c, c.cell, t_min, t_out, v_start, v_exit, on_segment) &&
             leave(c, exit_local, t_out);
    }
  }
  std::uint32_t code;
  float t_hit;
  if (!m_.next_entry(o_, d_, t_min, t_max, kNoNeighbor, code, t_hit)) return false;
  enter(c, code, t_hit, t_min);
  return true;
}

template <class OnSegment>
bool TetWalker::step(Cursor& c, OnSegment& on_segment) const {
  if (c.steps_left-- == 0) {
    c.truncated = true;
    return false;
  }
  ++c.steps;
  const Face& face = c.face;
  const glm::uvec4 tv = m_.tets[c.cell];
  const std::uint32_t ga = at(tv, c.apex_local);
  const glm::vec4 an = m_.nodes[ga];
  const glm::vec3 pa = glm::vec3(an) - o_;
  float ts[3];
  int sg[3];
  for (int k = 0; k < 3; ++k) {
    ts[k] = side(face.g[k], face.p[k], ga, pa);
    sg[k] = sign(ts[k], face.g[k], face.p[k], ga, pa);
  }
  // Exit through face (g_k, g_k+1, apex) when the ray passes left of
  // g_k+1 -> apex and of apex -> g_k, i.e. side(g_k+1, apex) > 0 and
  // side(g_k, apex) < 0. At most one k can hold.
  // The exit face from the three signs, by table (no data-dependent branch
  // in the common case): index = 9 (sg0 + 1) + 3 (sg1 + 1) + (sg2 + 1).
  int k = kExitByPattern[9 * (sg[0] + 1) + 3 * (sg[1] + 1) + (sg[2] + 1)];
  if (k < 0) {
    float best = -INFINITY;
    for (int j = 0; j < 3; ++j) {
      const float score = std::min(ts[(j + 1) % 3], -ts[j]);
      if (score > best) best = score, k = j;
    }
    if (k < 0) k = 0;  // NaN scores: cannot happen for finite input, but never index -1
  }
  const int k1 = (k + 1) % 3, k2 = (k + 2) % 3;
  const std::uint32_t gx = face.g[k2];  // the vertex the exit face leaves out
  // The exit face (g_k, g_k+1, apex) replaces the entry face in place (the
  // walk ends anyway if emit stops it): one copy of the record per step.
  Face& next = c.face;
  {
    const std::uint32_t g0 = face.g[k], g1 = face.g[k1];
    const glm::vec3 p0 = face.p[k], p1 = face.p[k1];
    const float q0 = face.q[k], q1 = face.q[k1], v0 = face.v[k], v1 = face.v[k1], s0 = face.s[k];
    next.g[0] = g0, next.g[1] = g1, next.g[2] = ga;
    next.p[0] = p0, next.p[1] = p1, next.p[2] = pa;
    next.q[0] = q0, next.q[1] = q1, next.q[2] = glm::dot(pa, d_) * inv_dd_;
    next.v[0] = v0, next.v[1] = v1, next.v[2] = an.w;
    next.s[0] = s0, next.s[1] = ts[k1], next.s[2] = -ts[k];
  }
  float t_out, v_out;
  if (!cross_face(next, t_out, v_out)) t_out = c.t_in, v_out = c.v_in;
  t_out = std::max(t_out, c.t_in);
  const int exit_local = (tv[1] == gx) | ((tv[2] == gx) << 1) | ((tv[3] == gx) * 3);
  // Fetch the next cell while the caller integrates this segment: the walk
  // is bound by the latency of the cell -> node chain, not by arithmetic.
  const std::uint32_t nb = at(m_.neighbors[c.cell], exit_local);
  if (nb != kNoNeighbor) {
    __builtin_prefetch(&m_.tets[nb >> 2]);
    __builtin_prefetch(&m_.neighbors[nb >> 2]);
  }
  if (!emit(c, c.cell, c.t_in, t_out, c.v_in, v_out, on_segment)) return false;
  c.t_in = t_out;
  c.v_in = v_out;
  return leave(c, exit_local, t_out);
}

template <class OnSegment>
void TetWalker::walk(float t_min, float t_max, std::span<const std::uint32_t> start_cells,
                     OnSegment&& on_segment, WalkCounters* counters) const {
  Cursor c;
  if (start(c, t_min, t_max, start_cells, on_segment))
    while (step(c, on_segment)) {
    }
  finish(c, counters);
}

}  // namespace tsubu::detail
