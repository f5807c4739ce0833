// What a ray hit on a surface looks like: opacity, base colour and normal of a
// triangle or a line segment at a hit, from the object's bindings (internal).
//
// Barycentrics are Embree's: a triangle (v0, v1, v2) hit at (u, v) is the
// point (1 - u - v) v0 + u v1 + v v2; a line segment hit at u is
// (1 - u) a + u b.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "render/surface_geometry.hpp"
#include "tsubu/render/light.hpp"

namespace tsubu::detail {

// Edge enhancement: a thin shell of opacity α seen at angle θ to its normal is
// crossed along a path 1/|cos θ| times longer than head-on, so its opacity is
// α' = 1 − (1 − α)^(1/|cos θ|) (the same law as the volume step correction
// α' = 1 − (1 − α)^(Δt/Δt₀)). `edge_factor` k generalises the exponent to
// 1/|cos θ|^k: k = 0 leaves α alone, k = 1 is the physical shell, larger k
// sharpens silhouettes further (the purpose of KVS's edge factor).
// Guards: |cos θ| is floored at 1e-4 (a surface exactly edge-on would give an
// infinite exponent); pow of a base in [0, 1] with exponent in [1, ∞] never
// gives NaN (an overflowed exponent gives base^∞ = 0, hence α' = 1).
inline float enhance_edge(float alpha, float abs_cos, float edge_factor) {
  if (!(edge_factor > 0.0f) || alpha <= 0.0f) return alpha;
  if (alpha >= 1.0f) return 1.0f;
  const float e = std::pow(std::max(abs_cos, 1e-4f), -edge_factor);
  return 1.0f - std::pow(1.0f - alpha, e);
}

struct SurfaceMaterial {
  bool curves = false;
  // Triangles.
  const glm::vec3* positions = nullptr;
  const glm::uvec3* triangles = nullptr;
  NormalBinding normal_binding = NormalBinding::None;
  const glm::vec3* normals = nullptr;
  // Lines (from SurfaceGeometry).
  const std::uint32_t* vertex_source = nullptr;
  const std::uint32_t* segment_first = nullptr;
  const std::uint32_t* segment_line = nullptr;
  // Colour and opacity.
  ColorBinding color_binding = ColorBinding::Object;
  const glm::u8vec3* colors = nullptr;
  glm::vec3 color{1.0f};
  ColorBinding opacity_binding = ColorBinding::Object;
  const float* opacities = nullptr;
  float opacity = 1.0f;
  float edge_factor = 0.0f;
  glm::mat3 normal_matrix{1.0f};  // object to world, inverse transpose

  static SurfaceMaterial of(const PolygonObject& o, const glm::mat4& model) {
    SurfaceMaterial m;
    m.positions = o.positions.data();
    m.triangles = o.triangles.data();
    m.normal_binding = o.normal_binding;
    m.normals = o.normals.data();
    m.color_binding = o.color_binding;
    m.colors = o.colors.data();
    m.color = glm::vec3(o.color) * (1.0f / 255.0f);
    m.opacity_binding = o.opacity_binding;
    m.opacities = o.opacities.data();
    m.opacity = o.opacity;
    m.normal_matrix = glm::transpose(glm::inverse(glm::mat3(model)));
    return m;
  }
  static SurfaceMaterial of(const LineObject& o, const SurfaceGeometry& g, const glm::mat4& model) {
    SurfaceMaterial m;
    m.curves = true;
    m.vertex_source = g.vertex_source.data();
    m.segment_first = g.segment_first.data();
    m.segment_line = g.segment_line.data();
    m.color_binding = o.color_binding;
    m.colors = o.colors.data();
    m.color = glm::vec3(o.color) * (1.0f / 255.0f);
    m.opacity = o.opacity;
    m.normal_matrix = glm::transpose(glm::inverse(glm::mat3(model)));
    return m;
  }

  bool opaque() const {
    if (opacity_binding == ColorBinding::Object || curves) return opacity >= 1.0f;
    return false;  // callers with per-face/vertex opacity ask PolygonObject::is_opaque()
  }

  // The object-space vertex ids of a hit primitive (lines: the first two).
  glm::uvec3 vertices(std::uint32_t prim) const {
    if (!curves) return triangles[prim];
    const std::uint32_t a = segment_first[prim];
    return {vertex_source[a], vertex_source[a + 1], vertex_source[a + 1]};
  }
  glm::vec3 weights(float u, float v) const {
    return curves ? glm::vec3(1.0f - u, u, 0.0f) : glm::vec3(1.0f - u - v, u, v);
  }

  // Opacity at a hit, before edge enhancement.
  float base_alpha(std::uint32_t prim, float u, float v) const {
    if (curves || opacity_binding == ColorBinding::Object) return opacity;
    if (opacity_binding == ColorBinding::Primitive) return opacities[prim];
    const glm::uvec3 t = vertices(prim);
    const glm::vec3 w = weights(u, v);
    return std::clamp(w.x * opacities[t.x] + w.y * opacities[t.y] + w.z * opacities[t.z], 0.0f,
                      1.0f);
  }
  // Opacity at a hit seen along world direction `dir` (unit), with the
  // object-space geometric normal `ng` that Embree reports.
  float alpha(std::uint32_t prim, float u, float v, const glm::vec3& ng,
              const glm::vec3& dir) const {
    const float a = base_alpha(prim, u, v);
    if (!(edge_factor > 0.0f) || curves) return a;
    const glm::vec3 n = normal_matrix * ng;
    const float nl = glm::length(n);
    const float c = nl > 0.0f ? std::abs(glm::dot(n, dir)) / nl : 1.0f;
    return enhance_edge(a, c, edge_factor);
  }

  // What a stochastic hit's random number is keyed by. A hit inside a
  // triangle or segment: its primitive id (dimension 0). A hit on a triangle's
  // edge or vertex: that edge's sorted vertex pair (dimension 1) or that
  // vertex (dimension 2), so that the two or more triangles a ray meets there
  // draw the same number and the surface is accepted once with probability α,
  // not once per triangle (the exact path counts it once too).
  std::uint64_t random_key(std::uint32_t prim, float u, float v, std::uint32_t& dimension) const {
    dimension = 0;
    if (curves) return prim;
    constexpr float kEdge = 1e-6f;
    const glm::uvec3 t = triangles[prim];
    const bool z0 = 1.0f - u - v <= kEdge, z1 = u <= kEdge, z2 = v <= kEdge;
    if (int(z0) + int(z1) + int(z2) >= 2) {
      dimension = 2;
      return !z0 ? t.x : !z1 ? t.y : t.z;
    }
    std::uint32_t a, b;
    if (z0) {
      a = t.y, b = t.z;
    } else if (z1) {
      a = t.x, b = t.z;
    } else if (z2) {
      a = t.x, b = t.y;
    } else {
      return prim;
    }
    dimension = 1;
    return (std::uint64_t(std::min(a, b)) << 32) | std::max(a, b);
  }

  glm::vec3 base_color(std::uint32_t prim, float u, float v) const {
    switch (color_binding) {
      case ColorBinding::Object:
        return color;
      case ColorBinding::Primitive:
        return glm::vec3(colors[curves ? segment_line[prim] : prim]) * (1.0f / 255.0f);
      case ColorBinding::Vertex:
        break;
    }
    const glm::uvec3 t = vertices(prim);
    const glm::vec3 w = weights(u, v);
    return (w.x * glm::vec3(colors[t.x]) + w.y * glm::vec3(colors[t.y]) +
            w.z * glm::vec3(colors[t.z])) *
           (1.0f / 255.0f);
  }

  // The unit world-space shading normal at a hit. Triangles: interpolated
  // vertex normals, the face's normal, or (NormalBinding::None) the face
  // normal from its counter-clockwise vertices. Lines: Embree's normal. A
  // degenerate normal faces the viewer (-dir).
  glm::vec3 normal(std::uint32_t prim, float u, float v, const glm::vec3& ng,
                   const glm::vec3& dir) const {
    glm::vec3 n;
    if (curves) {
      n = ng;
    } else if (normal_binding == NormalBinding::Vertex) {
      const glm::uvec3 t = triangles[prim];
      const glm::vec3 w = weights(u, v);
      n = w.x * normals[t.x] + w.y * normals[t.y] + w.z * normals[t.z];
    } else if (normal_binding == NormalBinding::Face) {
      n = normals[prim];
    } else {
      const glm::uvec3 t = triangles[prim];
      n = glm::cross(positions[t.y] - positions[t.x], positions[t.z] - positions[t.x]);
    }
    n = normal_matrix * n;
    const float nl = glm::length(n);
    if (!(nl > 0.0f) || !std::isfinite(nl)) return -dir;
    return n / nl;
  }
};

// Shading of a hit: the material's colour lit by the frame's lights.
struct SurfaceShader {
  Shading shading;
  const Light* lights = nullptr;
  std::size_t light_count = 0;

  bool active() const { return shading.enabled() && light_count > 0; }
  // p: world hit point; dir: unit world ray direction.
  glm::vec3 color(const SurfaceMaterial& m, std::uint32_t prim, float u, float v,
                  const glm::vec3& ng, const glm::vec3& p, const glm::vec3& dir) const {
    const glm::vec3 c = m.base_color(prim, u, v);
    if (!active()) return c;
    return shade(shading, c, m.normal(prim, u, v, ng, dir), p, dir, lights, light_count);
  }
};

}  // namespace tsubu::detail
