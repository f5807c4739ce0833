// Scenes and transfer functions shared by the tetrahedra renderer tests.
#pragma once

#include <cmath>
#include <memory>
#include <vector>

#include "tsubu/render/tetrahedra_renderer.hpp"
#include "tsubu/scene/stochastic_rendering_compositor.hpp"

namespace tsubu::test {

// Opacity a(u) = 1 - exp(-k u) given at every table node, so the extinction
// tau(u) = k u / unit_distance is exactly linear in u; white emission.
inline TransferFunction linear_extinction_tf(float k, bool white = true) {
  std::vector<OpacityPoint> op;
  for (int i = 0; i < 256; ++i) {
    const float u = float(i) / 255.0f;
    op.push_back({u, 1.0f - std::exp(-k * u)});
  }
  std::vector<ColorPoint> col = {{0.0f, {1, 1, 1}}, {1.0f, {1, 1, 1}}};
  if (!white) col = {{0.0f, {0, 0, 1}}, {0.5f, {0, 1, 0}}, {1.0f, {1, 0, 0}}};
  TransferFunction tf(col, op, 256);
  tf.set_range(0.0f, 1.0f);
  return tf;
}

inline Scene volume_scene(UnstructuredVolumeObject v, std::shared_ptr<const Renderer> r, int size,
                          glm::vec3 dir = {1.0f, -1.6f, 0.9f}) {
  Scene s;
  s.background = glm::vec4(0.0f);
  auto obj = make_object(std::move(v));
  s.add(obj, std::move(r));
  s.camera = Camera::look_at_bounds(s.bounds(), dir, size, size);
  return s;
}

inline std::shared_ptr<TetrahedraRenderer> exact(const TransferFunction& tf, float unit) {
  TetrahedraRenderer::Params p;
  p.transfer_function = tf;
  p.opacity_unit_distance = unit;
  p.early_termination = 1.0f;
  return std::make_shared<TetrahedraRenderer>(p);
}

}  // namespace tsubu::test
