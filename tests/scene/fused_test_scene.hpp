// The small fused scene of the compositing tests: a uniform grid and two
// tetrahedral meshes that overlap (grid samples are layers, cells are media:
// both kinds of overlap occur), a semi-transparent quad through them, and
// optionally a particle set, all built in code (≤ 48², a few hundred cells).
#pragma once

#include <memory>

#include "render/tet_test_meshes.hpp"
#include "tsubu/core/random.hpp"
#include "tsubu/render/polygon_renderer.hpp"
#include "tsubu/render/ray_casting_renderer.hpp"
#include "tsubu/render/stochastic_point_renderer.hpp"
#include "tsubu/render/stochastic_polygon_renderer.hpp"
#include "tsubu/render/stochastic_tetrahedra_renderer.hpp"
#include "tsubu/render/stochastic_uniform_grid_renderer.hpp"
#include "tsubu/render/tetrahedra_renderer.hpp"
#include "tsubu/scene/scene.hpp"

namespace tsubu::test {

struct FusedSceneOptions {
  int size = 40;
  bool stochastic = true;  // stochastic renderers (else the exact ones)
  bool particles = false;
  bool light = false;
  bool grid_shading = false;  // the grid's renderer asks for shading
};

// 8^3 nodes on [-0.5, 0.5]^3, value x + y.
inline StructuredVolumeObject fused_grid() {
  StructuredVolumeObject g;
  g.dims = glm::uvec3(8);
  g.origin = glm::vec3(-0.5f);
  g.spacing = glm::vec3(1.0f / 7.0f);
  Array<float> v(g.node_count());
  for (unsigned k = 0; k < 8; ++k)
    for (unsigned j = 0; j < 8; ++j)
      for (unsigned i = 0; i < 8; ++i) {
        const glm::vec3 p = g.origin + g.spacing * glm::vec3(i, j, k);
        v[g.index(i, j, k)] = p.x + p.y;
      }
  g.values = v;
  return g;
}

// A quad at z = zq facing +z, across the volumes.
inline PolygonObject fused_quad(float zq, float opacity) {
  PolygonObject q;
  q.positions =
      Array<glm::vec3>{{-0.7f, -0.7f, zq}, {0.7f, -0.7f, zq}, {0.7f, 0.7f, zq}, {-0.7f, 0.7f, zq}};
  q.triangles = Array<glm::uvec3>{{0, 1, 2}, {0, 2, 3}};
  q.color = {255, 210, 60};
  q.opacity = opacity;
  return q;
}

inline PointObject fused_particles(std::uint32_t count) {
  PointObject p;
  Array<glm::vec3> pos(count);
  const RandomStream rng(7, 0, 0, 0);
  for (std::uint32_t i = 0; i < count; ++i)
    pos[i] = glm::vec3(rng.uniform(i, 0), rng.uniform(i, 1), rng.uniform(i, 2)) * 0.6f -
             glm::vec3(0.45f, 0.15f, 0.3f);
  p.positions = pos;
  p.color = {40, 230, 90};
  return p;
}

inline Scene fused_scene(const FusedSceneOptions& o = {}) {
  Scene s;
  VolumeRenderParams vp;
  vp.transfer_function = TransferFunction::preset(ColorMapPreset::CoolWarm);
  vp.transfer_function.set_opacities({{0.0f, 0.02f}, {1.0f, 0.12f}});
  vp.shading = o.grid_shading ? Shading{ShadingModel::Lambert} : Shading{ShadingModel::None};
  TetrahedraParams tp;
  tp.transfer_function = TransferFunction::preset(ColorMapPreset::Rainbow);
  tp.transfer_function.set_opacities({{0.0f, 0.15f}, {1.0f, 0.5f}});
  tp.opacity_unit_distance = 0.25f;
  const auto tets = make_object(cube_of_tets(4, TetrahedraSplit::Five, {1, 0, 0}, 0.0f,
                                             glm::vec3(-0.2f, -0.35f, -0.3f), 0.8f));
  TetrahedraParams tp2;
  tp2.transfer_function = TransferFunction::preset(ColorMapPreset::Viridis);
  tp2.transfer_function.set_opacities({{0.0f, 0.4f}, {1.0f, 0.1f}});
  tp2.opacity_unit_distance = 0.25f;
  const auto tets2 = make_object(cube_of_tets(3, TetrahedraSplit::Five, {0, 1, 1}, 0.0f,
                                              glm::vec3(-0.45f, -0.1f, -0.25f), 0.6f));
  if (o.stochastic) {
    s.add(make_object(fused_grid()), std::make_shared<StochasticUniformGridRenderer>(vp), "grid");
    s.add(tets, std::make_shared<StochasticTetrahedraRenderer>(tp), "tets");
    s.add(tets2, std::make_shared<StochasticTetrahedraRenderer>(tp2), "tets2");
    StochasticPolygonRenderer::Params pp;
    pp.shading = Shading{ShadingModel::None};
    s.add(make_object(fused_quad(0.05f, 0.35f)), std::make_shared<StochasticPolygonRenderer>(pp),
          "quad");
  } else {
    s.add(make_object(fused_grid()), std::make_shared<RayCastingRenderer>(vp), "grid");
    s.add(tets, std::make_shared<TetrahedraRenderer>(TetrahedraRenderer::Params{tp}), "tets");
    s.add(tets2, std::make_shared<TetrahedraRenderer>(TetrahedraRenderer::Params{tp2}), "tets2");
    PolygonRenderer::Params pp;
    pp.shading = Shading{ShadingModel::None};
    s.add(make_object(fused_quad(0.05f, 0.35f)), std::make_shared<PolygonRenderer>(pp), "quad");
  }
  if (o.particles) {
    StochasticPointRenderer::Params sp;
    sp.opacity = 0.3f;
    sp.point_size_px = 2.0f;
    sp.shading = Shading{ShadingModel::None};
    s.add(make_object(fused_particles(300)), std::make_shared<StochasticPointRenderer>(sp),
          "particles");
  }
  if (o.light) s.lights.push_back(Light{});
  s.background = {0.1f, 0.1f, 0.15f, 1.0f};
  s.camera = Camera::look_at_bounds(s.bounds(), {0.35f, 0.45f, 1.0f}, o.size, o.size);
  return s;
}

}  // namespace tsubu::test
