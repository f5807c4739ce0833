// The rays' entries into the mesh for BasicTetWalker (internal; included by
// tet_walk.hpp, inside namespace tsubu::detail, and only there): a ray's
// start (from the cells that hold an eye inside the mesh, the boundary hint, then
// Embree), the entry hint that walks over the boundary faces, the entry built
// from the probe's sides, and the re-entry after the ray leaves a
// non-convex mesh. The walk itself (the step, the exit choice) stays in
// tet_walk.hpp.
#if !defined(TSUBU_TET_WALK_ENTRIES)
#error "tet_walk_entries.inl is included by tet_walk.hpp only"
#endif

// Embree's choice among faces meeting at an edge or a node need not be the
// one the perturbed ray crosses; then the faces around the hit face's nodes
// are searched for the one it does cross.
template <class Lanes>
typename BasicTetWalker<Lanes>::Entry BasicTetWalker<Lanes>::enter(std::uint32_t b, float t_hit,
                                                                   float t_floor) const {
  std::uint32_t code = m_.boundary_codes[b];
  Entry e;
  e.face = load_face(code >> 2, int(code & 3));
  if (!enters(e.face, b)) {
    bool found = false;
    for (int k = 0; k < 3 && !found; ++k) {
      const std::uint32_t n = e.face.g[k];
      for (std::uint32_t i = m_.boundary_star_offsets[n];
           i < m_.boundary_star_offsets[n + 1] && !found; ++i) {
        const std::uint32_t b2 = m_.boundary_star[i];
        if (b2 == b) continue;
        const std::uint32_t c2 = m_.boundary_codes[b2];
        const Face f2 = load_face(c2 >> 2, int(c2 & 3));
        if (enters(f2, b2)) e.face = f2, code = c2, b = b2, found = true;
      }
    }
    if (!found) e.face = load_face(code >> 2, int(code & 3));
  }
  e.boundary = b;
  e.cell = code >> 2;
  e.apex_local = int(code & 3);
  float v = 0.0f;
  if (!cross_face(e.face, e.t_in, v))
    e.t_in = t_hit, v = (e.face.v.get(0) + e.face.v.get(1) + e.face.v.get(2)) / 3.0f;
  e.t_in = std::max(e.t_in, t_floor);
  e.v_in = v;
  return e;
}

template <class Lanes>
bool BasicTetWalker<Lanes>::reenter(std::uint32_t cell, int exit_local, float t_out, float t_max,
                                    Entry& e) const {
  if (m_.convex) return false;  // a ray leaves a convex region once
  std::uint32_t code;
  float t_hit;
  if (!m_.next_entry(o_, d_, t_out, t_max, cell * 4 + std::uint32_t(exit_local), code, t_hit))
    return false;
  e = enter(code, t_hit, t_out);
  return true;
}

template <class Lanes>
template <class OnSegment>
bool BasicTetWalker<Lanes>::start(Cursor& c, float t_min, float t_max,
                                  std::span<const std::uint32_t> start_cells, OnSegment& on_segment,
                                  EntryHint* hint) const {
  // Every field but the face, which is written before start returns true
  // and read only then (`c = Cursor{}` zeroed ~190 bytes on the stack and
  // copied them: ~25 instructions a ray).
  c.cell = kNoCell, c.apex_local = 0, c.v_in = 0.0f;
  c.t_min = t_min, c.t_max = t_max, c.t_in = t_min;
  c.steps_left = 0, c.steps = 0, c.entries = 0, c.hinted = 0;
  c.cell_data = false, c.truncated = false;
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
      const glm::vec3 p0 = F.p(0);
      // < 0: the face's positive normal points away from the cell.
      const float out = glm::dot(glm::cross(F.p(1) - p0, F.p(2) - p0), apex - p0);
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
             leave(c, exit_local, at(m_.neighbors[c.cell], exit_local), t_out);
    }
  }
  Entry e;
  if (hint && m_.convex && hint->boundary < m_.boundary_codes.size() &&
      enter_near(hint->boundary, t_min, t_max, e)) {
    ++c.hinted;
  } else {
    std::uint32_t code;
    float t_hit;
    if (!m_.next_entry(o_, d_, t_min, t_max, kNoNeighbor, code, t_hit)) return false;
    e = enter(code, t_hit, t_min);
  }
  if (hint) hint->boundary = e.boundary;
  c.face = e.face, c.cell = e.cell, c.apex_local = e.apex_local, c.t_in = e.t_in, c.v_in = e.v_in;
  ++c.entries;
  return true;
}

template <class Lanes>
bool BasicTetWalker<Lanes>::enter_by_hint(std::uint32_t b, float t_min, float t_max,
                                          Entry& e) const {
  const std::uint32_t code = m_.boundary_codes[b];
  e.face = load_face(code >> 2, int(code & 3));
  return enters(e.face, b) && enter_face(b, t_min, t_max, e);
}

template <class Lanes>
bool BasicTetWalker<Lanes>::enter_by_sides(std::uint32_t b, float s0, float s1, float s2,
                                           float t_min, float t_max, Entry& e) const {
  const std::uint32_t code = m_.boundary_codes[b];
  const std::uint32_t g0 = at(m_.tets[code >> 2], kTetFaceVerts[code & 3][0]);
  const glm::uvec3& g = m_.boundary_nodes[b];
  // Face vertex k is wound vertex j - k; face side k, side(j - k, j - k - 1),
  // is -s[j - k - 1].
  const int j = g0 == g.x ? 0 : g0 == g.y ? 1 : 2;
  const int i0 = j, i1 = kPrevLane[j], i2 = kNextLane[j];
  const std::uint32_t n[3] = {g.x, g.y, g.z};
  const float s[3] = {s0, s1, s2};
  const glm::vec3 p0 = rel(n[i0]), p1 = rel(n[i1]), p2 = rel(n[i2]);
  Face& f = e.face;
  f.x = Lanes::set(p0.x, p1.x, p2.x, 0.0f);
  f.y = Lanes::set(p0.y, p1.y, p2.y, 0.0f);
  f.z = Lanes::set(p0.z, p1.z, p2.z, 0.0f);
  f.q = Lanes::set(glm::dot(p0, d_) * inv_dd_, glm::dot(p1, d_) * inv_dd_,
                   glm::dot(p2, d_) * inv_dd_, 0.0f);
  f.v = Lanes::set(m_.nodes[n[i0]].w, m_.nodes[n[i1]].w, m_.nodes[n[i2]].w, 0.0f);
  f.s = Lanes::set(-s[i1], -s[i2], -s[i0], 0.0f);
  f.g[0] = n[i0], f.g[1] = n[i1], f.g[2] = n[i2];
  // passes(f): every side > 0.
  if (!(glm::dot(m_.boundary_normals[b], glm::cross(p1 - p0, p2 - p0)) < 0.0f)) return false;
  return enter_face(b, t_min, t_max, e);
}

template <class Lanes>
bool BasicTetWalker<Lanes>::enter_face(std::uint32_t b, float t_min, float t_max, Entry& e) const {
  if (!cross_face(e.face, e.t_in, e.v_in)) return false;
  // Far from the ends of [t_min, t_max] (a 1e-4 of the mesh's size), where
  // Embree's t and this one could fall on different sides of an end.
  const float margin = 1e-4f * m_.bounds.diagonal() * std::sqrt(inv_dd_);
  if (!(e.t_in >= t_min + margin && e.t_in <= t_max - margin)) return false;
  const std::uint32_t code = m_.boundary_codes[b];
  e.cell = code >> 2;
  e.apex_local = int(code & 3);
  e.boundary = b;
  return true;
}

template <class Lanes>
bool BasicTetWalker<Lanes>::enter_near(std::uint32_t b, float t_min, float t_max, Entry& e) const {
  for (int n = 0; n < kHintFaces; ++n) {
    const bool facing = glm::dot(m_.boundary_normals[b], d_) < 0.0f;
    const glm::uvec3& g = m_.boundary_nodes[b];
    const glm::vec3 p0 = rel(g.x), p1 = rel(g.y), p2 = rel(g.z);
    // Wound counter-clockwise from outside: a ray going in through the
    // face has every side < 0; side > 0 is an edge it passes outside of.
    const float s[3] = {side(p0, p1), side(p1, p2), side(p2, p0)};
    const bool inside = s[0] < 0.0f && s[1] < 0.0f && s[2] < 0.0f;
    int out = -1;
    float most = 0.0f;
    for (int k = 0; k < 3; ++k)
      if (s[k] > most) most = s[k], out = k;
    const bool mixed = out >= 0 && (s[0] < 0.0f || s[1] < 0.0f || s[2] < 0.0f);
    if (n == 0) {
      // The hint's own face, tested as before unless the signs already
      // rule it out (strictly both signs: no orientation passes).
      if (inside ? enter_by_sides(b, s[0], s[1], s[2], t_min, t_max, e)
                 : !(facing && mixed) && enter_by_hint(b, t_min, t_max, e))
        return true;
    } else if (out < 0) {
      // A face near the hint, taken only where the ray passes well inside
      // it (each barycentric weight, the opposite side over their sum, at
      // least 2^-10): there Embree certainly finds this face too, which
      // keeps the walk's entries Embree's near the silhouette, where the
      // perturbed ray and Embree's edge rule could part.
      const float sum = s[0] + s[1] + s[2], inner = 0x1p-10f * sum;
      return facing && s[0] <= inner && s[1] <= inner && s[2] <= inner &&
             (inside ? enter_by_sides(b, s[0], s[1], s[2], t_min, t_max, e)
                     : enter_by_hint(b, t_min, t_max, e));
    }
    if (!facing || out < 0) return false;
    b = reinterpret_cast<const std::uint32_t*>(&m_.boundary_adjacent[b])[out];
    if (b == kNoNeighbor) return false;
  }
  return false;
}
