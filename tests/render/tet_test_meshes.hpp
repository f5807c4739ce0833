// Meshes and oracles shared by the tetrahedra tests, built in code.
#pragma once

#include <cmath>
#include <cstring>
#include <vector>

#include "render/tet_mesh.hpp"
#include "render/tet_walk.hpp"
#include "tsubu/core/random.hpp"
#include "tsubu/filter/structured_to_tetrahedra.hpp"

namespace tsubu::test {

// n^3 nodes on [lo, lo + size]^3, value = a . p + b, cut into tetrahedra.
inline UnstructuredVolumeObject cube_of_tets(unsigned n,
                                             TetrahedraSplit split = TetrahedraSplit::Five,
                                             glm::vec3 a = {1, 2, 3}, float b = 0.5f,
                                             glm::vec3 lo = glm::vec3(0.0f), float size = 1.0f) {
  StructuredVolumeObject g;
  g.dims = glm::uvec3(n);
  g.origin = lo;
  g.spacing = glm::vec3(size / float(n - 1));
  Array<float> v(g.node_count());
  for (unsigned k = 0; k < n; ++k)
    for (unsigned j = 0; j < n; ++j)
      for (unsigned i = 0; i < n; ++i)
        v[g.index(i, j, k)] = glm::dot(a, lo + g.spacing * glm::vec3(i, j, k)) + b;
  g.values = v;
  return structured_to_tetrahedra(g, split);
}

// The segments of one object-space ray.
struct WalkResult {
  std::vector<detail::TetSegment> segments;
  detail::WalkCounters counters;
  double length() const {
    double s = 0.0;
    for (const auto& g : segments) s += double(g.t1) - double(g.t0);
    return s;
  }
  // True when the segments are ordered and do not overlap.
  bool ordered() const {
    for (std::size_t i = 1; i < segments.size(); ++i)
      if (segments[i].t0 < segments[i - 1].t1) return false;
    for (const auto& g : segments)
      if (!(g.t1 > g.t0) || !std::isfinite(g.v0) || !std::isfinite(g.v1)) return false;
    return true;
  }
};

inline WalkResult walk_ray(const detail::TetMesh& mesh, glm::vec3 origin, glm::vec3 dir,
                           const std::vector<std::uint32_t>& start = {}, float t_min = 0.0f) {
  WalkResult r;
  const glm::vec3 o(glm::dvec3(origin) - mesh.origin);
  detail::TetWalker(mesh, o, dir)
      .walk(
          t_min, INFINITY, start,
          [&](const detail::TetSegment& s) {
            r.segments.push_back(s);
            return true;
          },
          &r.counters);
  return r;
}

// Chord length of a ray through an axis-aligned box (0 if it misses).
inline double chord(glm::vec3 o, glm::vec3 d, const Bounds& box, float t_min = 0.0f) {
  Ray r{o, d, t_min, INFINITY};
  float t0, t1;
  return clip_ray_to_box(r, box, t0, t1) ? double(t1) - double(t0) : 0.0;
}

inline double tet_volume(const detail::TetMesh& m, std::size_t t) {
  const glm::uvec4& v = m.tets[t];
  const glm::dvec3 a(glm::vec3(m.nodes[v[0]])), b(glm::vec3(m.nodes[v[1]])),
      c(glm::vec3(m.nodes[v[2]])), d(glm::vec3(m.nodes[v[3]]));
  return std::abs(glm::dot(glm::cross(b - a, c - a), d - a)) / 6.0;
}
inline double total_volume(const detail::TetMesh& m) {
  double s = 0.0;
  for (std::size_t t = 0; t < m.tets.size(); ++t) s += tet_volume(m, t);
  return s;
}

// A deterministic random unit vector (hash of i).
inline glm::vec3 random_direction(std::uint64_t i) {
  const float z = 2.0f * to_unit_float(mix64(2 * i + 11)) - 1.0f;
  const float phi = 6.2831853f * to_unit_float(mix64(2 * i + 12));
  const float s = std::sqrt(std::max(0.0f, 1.0f - z * z));
  return {s * std::cos(phi), s * std::sin(phi), z};
}

// The ray (mesh-origin-relative o, d) walked twice, with the entry hint and
// counters `with` and with counters `without` and no hint: whether the two
// give the same segments, bit for bit.
inline bool same_walk_with_hint(const detail::TetMesh& mesh, glm::vec3 o, glm::vec3 d,
                                detail::EntryHint& hint, detail::WalkCounters& with,
                                detail::WalkCounters& without) {
  std::vector<detail::TetSegment> a, b;
  const auto into = [](std::vector<detail::TetSegment>& out) {
    return [&out](const detail::TetSegment& s) {
      out.push_back(s);
      return true;
    };
  };
  detail::TetWalker(mesh, o, d).walk(0.0f, INFINITY, {}, into(a), &with, &hint);
  detail::TetWalker(mesh, o, d).walk(0.0f, INFINITY, {}, into(b), &without);
  bool same = a.size() == b.size();
  for (std::size_t i = 0; same && i < a.size(); ++i)
    same = a[i].cell == b[i].cell && std::memcmp(&a[i].t0, &b[i].t0, 4 * sizeof(float)) == 0;
  return same;
}

}  // namespace tsubu::test
