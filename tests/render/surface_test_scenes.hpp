// Meshes, lines and cameras shared by the surface renderer tests.
#pragma once

#include <cmath>
#include <vector>

#include "tsubu/scene/stochastic_rendering_compositor.hpp"

namespace tsubu::test {

// Looks down -z at [-1, 1]^2 with an orthographic camera, n x n pixels.
inline Camera ortho_down(int n) {
  Camera c;
  c.projection = Projection::Orthographic;
  c.eye = {0, 0, 10};
  c.center = {0, 0, 0};
  c.ortho_height = 2.0f;
  c.width = c.height = n;
  return c;
}

// Appends the quad [x0, x1] x [y0, y1] at height z (two triangles, facing +z).
inline void add_quad(PolygonObject& o, float x0, float y0, float x1, float y1, float z) {
  const auto b = std::uint32_t(o.positions.size());
  for (auto p :
       {glm::vec3(x0, y0, z), glm::vec3(x1, y0, z), glm::vec3(x1, y1, z), glm::vec3(x0, y1, z)})
    o.positions.vector().push_back(p);
  o.triangles.vector().push_back({b, b + 1, b + 2});
  o.triangles.vector().push_back({b, b + 2, b + 3});
}

// A UV sphere with unit vertex normals and a colour ramp by height.
inline PolygonObject uv_sphere(int rings, int segments, float radius = 1.0f) {
  PolygonObject o;
  o.normal_binding = NormalBinding::Vertex;
  o.color_binding = ColorBinding::Vertex;
  const float pi = 3.14159265358979f;
  for (int r = 0; r <= rings; ++r) {
    const float th = pi * float(r) / float(rings);
    for (int s = 0; s <= segments; ++s) {
      const float ph = 2.0f * pi * float(s) / float(segments);
      const glm::vec3 n(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th));
      o.positions.vector().push_back(radius * n);
      o.normals.vector().push_back(n);
      const float h = 0.5f * (n.z + 1.0f);
      o.colors.vector().push_back(
          glm::u8vec3(std::uint8_t(255 * h), 120, std::uint8_t(255 * (1 - h))));
    }
  }
  const auto row = std::uint32_t(segments + 1);
  for (int r = 0; r < rings; ++r)
    for (int s = 0; s < segments; ++s) {
      const std::uint32_t a = std::uint32_t(r) * row + std::uint32_t(s), b = a + row;
      // Counter-clockwise seen from outside.
      o.triangles.vector().push_back({a, b, a + 1});
      o.triangles.vector().push_back({a + 1, b, b + 1});
    }
  return o;
}

// The closed cube [-1, 1]^3, 12 triangles, counter-clockwise from outside.
inline PolygonObject cube() {
  PolygonObject o;
  for (int i = 0; i < 8; ++i)
    o.positions.vector().push_back(
        {(i & 1) ? 1.f : -1.f, (i & 2) ? 1.f : -1.f, (i & 4) ? 1.f : -1.f});
  const std::uint32_t f[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                                 {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : f) {
    o.triangles.vector().push_back({q[0], q[1], q[2]});
    o.triangles.vector().push_back({q[0], q[2], q[3]});
  }
  return o;
}

inline Light headlight() {
  Light l;
  l.direction = {0, 0, -1};
  return l;
}

inline glm::vec4 pixel(const Image& img, int x, int y) {
  return img.color[std::size_t(y) * img.width + x];
}

}  // namespace tsubu::test
