// Small volumes, cameras and transfer functions shared by the structured-volume
// tests.
#pragma once

#include <cmath>
#include <functional>

#include "render/macro_cells.hpp"
#include "render/volume_ray_integrator.hpp"
#include "tsubu/render/ray_casting_renderer.hpp"
#include "tsubu/render/stochastic_uniform_grid_renderer.hpp"
#include "tsubu/scene/stochastic_rendering_compositor.hpp"

namespace tsubu::test {

// A uniform grid of `dims` nodes, origin 0, spacing 1, values fn(i, j, k).
template <class T = float>
StructuredVolumeObject make_volume(glm::uvec3 dims, const std::function<double(int, int, int)>& fn,
                                   glm::vec3 spacing = glm::vec3(1.0f)) {
  StructuredVolumeObject v;
  v.dims = dims;
  v.spacing = spacing;
  Array<T> a(v.node_count());
  for (unsigned k = 0; k < dims.z; ++k)
    for (unsigned j = 0; j < dims.y; ++j)
      for (unsigned i = 0; i < dims.x; ++i)
        a[v.index(i, j, k)] = static_cast<T>(fn(int(i), int(j), int(k)));
  v.values = a;
  return v;
}

// White at every value with a constant opacity per voxel.
inline TransferFunction constant_tf(float opacity) {
  TransferFunction tf({{0.0f, {1, 1, 1}}, {1.0f, {1, 1, 1}}}, {{0.0f, opacity}, {1.0f, opacity}});
  return tf;
}

// An orthographic camera looking down -z at the box, `px` pixels square,
// framing [cx - h/2, cx + h/2] x [cy - h/2, cy + h/2].
inline Camera ortho_down_z(glm::vec3 center, float height, int px, float distance = 50.0f) {
  Camera c;
  c.projection = Projection::Orthographic;
  c.center = center;
  c.eye = center + glm::vec3(0, 0, distance);
  c.up = {0, 1, 0};
  c.ortho_height = height;
  c.width = c.height = px;
  return c;
}

// A uniform float volume `v` ready to be marched by RayMarch (no shading):
// classifier `cls`, the macro-cells and radii `cells`, step ds.
inline detail::VolumeView<float, detail::UniformMap> uniform_view(
    const StructuredVolumeObject& v, const detail::VolumeClassifier& cls,
    const detail::MacroCellCache::Result& cells, float ds) {
  const glm::ivec3 dims(v.dims);
  detail::VolumeView<float, detail::UniformMap> view;
  view.grid = detail::GridSampler<float>(v.values.get_if<float>()->data(), dims);
  view.map.origin = v.origin;
  view.map.inv_spacing = 1.0f / v.spacing;
  view.map.dims = dims;
  view.cls = &cls;
  view.cells = cells.cells.get();
  view.empty = cells.empty->data();
  view.ds = ds;
  return view;
}

inline Scene volume_scene(const StructuredVolumeObject& v, std::shared_ptr<const Renderer> r,
                          const Camera& cam) {
  Scene s;
  s.add(make_object(v), std::move(r));
  s.camera = cam;
  s.background = {0, 0, 0, 0};
  s.seed = 7;
  return s;
}

inline RenderResult render_once(const Scene& s, std::uint32_t passes = 1, int threads = 1,
                                int tile = 16) {
  RenderOptions o;
  o.mode = RenderMode::Stochastic;  // the renderers' own passes, not exact fusion
  o.passes = passes;
  o.threading.threads = threads;
  o.tile_size = tile;
  return render(s, o);
}

inline const glm::vec4& pixel(const Image& img, int x, int y) {
  return img.color[std::size_t(y) * img.width + x];
}

}  // namespace tsubu::test
