#include "tsubu/scene/demo_scene.hpp"

#include <cmath>

#include "tsubu/filter/analytic_volumes.hpp"
#include "tsubu/filter/external_faces.hpp"
#include "tsubu/filter/structured_to_tetrahedra.hpp"
#include "tsubu/render/stochastic_point_renderer.hpp"
#include "tsubu/render/stochastic_polygon_renderer.hpp"
#include "tsubu/render/stochastic_tetrahedra_renderer.hpp"
#include "tsubu/render/stochastic_uniform_grid_renderer.hpp"
#include "tsubu/render/transfer_function.hpp"

namespace tsubu {

namespace {
constexpr float kPi = 3.14159265358979323846f;

glm::u8vec3 to_u8(const glm::vec3& c) {
  return {to_unorm8(c.r), to_unorm8(c.g), to_unorm8(c.b)};
}

// A unit sphere of points on a Fibonacci lattice, coloured by height.
PointObject sphere_points(std::size_t n) {
  PointObject p;
  p.positions = Array<glm::vec3>(n);
  p.normals = Array<glm::vec3>(n);
  p.colors = Array<glm::u8vec3>(n);
  const TransferFunction tf = TransferFunction::preset(ColorMapPreset::Rainbow);
  const float golden = kPi * (3.0f - std::sqrt(5.0f));
  for (std::size_t i = 0; i < n; ++i) {
    const float y = 1.0f - 2.0f * (float(i) + 0.5f) / float(n);
    const float r = std::sqrt(std::max(0.0f, 1.0f - y * y));
    const float phi = golden * float(i);
    const glm::vec3 v(r * std::cos(phi), y, r * std::sin(phi));
    p.positions[i] = v;
    p.normals[i] = v;
    p.colors[i] = to_u8(glm::vec3(tf.sample_normalized(0.5f * (y + 1.0f))));
  }
  return p;
}

// A closed torus of triangles about the z axis, face normals from the mesh.
PolygonObject torus_mesh(int nu, int nv, float major, float minor) {
  PolygonObject m;
  m.positions = Array<glm::vec3>(std::size_t(nu) * nv);
  m.normals = Array<glm::vec3>(std::size_t(nu) * nv);
  m.triangles = Array<glm::uvec3>(std::size_t(nu) * nv * 2);
  for (int a = 0; a < nu; ++a) {
    const float u = 2.0f * kPi * float(a) / float(nu);
    const glm::vec3 ring(std::cos(u), std::sin(u), 0.0f);
    for (int b = 0; b < nv; ++b) {
      const float v = 2.0f * kPi * float(b) / float(nv);
      const glm::vec3 n = std::cos(v) * ring + glm::vec3(0.0f, 0.0f, std::sin(v));
      const std::size_t i = std::size_t(a) * nv + b;
      m.positions[i] = major * ring + minor * n;
      m.normals[i] = n;
      const auto i00 = std::uint32_t(i);
      const auto i10 = std::uint32_t(((a + 1) % nu) * nv + b);
      const auto i01 = std::uint32_t(a * nv + (b + 1) % nv);
      const auto i11 = std::uint32_t(((a + 1) % nu) * nv + (b + 1) % nv);
      m.triangles[2 * i] = {i00, i10, i11};
      m.triangles[2 * i + 1] = {i00, i11, i01};
    }
  }
  m.normal_binding = NormalBinding::Vertex;
  return m;
}

TransferFunction band(ColorMapPreset colors, std::vector<OpacityPoint> opacities) {
  TransferFunction tf = TransferFunction::preset(colors);
  tf.set_opacities(std::move(opacities));
  return tf;
}
}  // namespace

// The paper's Figure 17 in small: an unstructured volume with its
// semi-transparent external faces, a second volume overlapping it, a
// semi-transparent surface and a particle set, fused in one image without
// sorting.
Scene demo_scene(const DemoOptions& options) {
  Scene scene;
  scene.seed = options.seed;
  scene.background = {0.08f, 0.09f, 0.12f, 1.0f};

  Shading blinn;
  blinn.model = ShadingModel::BlinnPhong;
  blinn.ambient = 0.3f;
  blinn.diffuse = 0.7f;
  blinn.specular = 0.3f;
  blinn.shininess = 30.0f;

  // The unstructured volume: Marschner-Lobb on 20^3 nodes cut into 34k
  // tetrahedra, a cool and a warm shell.
  const auto tets = std::make_shared<const Object>(structured_to_tetrahedra(marschner_lobb(20)));
  StochasticTetrahedraRenderer::Params tet_params;
  tet_params.transfer_function = band(ColorMapPreset::CoolWarm, {{0.0f, 0.0f},
                                                                 {0.15f, 0.0f},
                                                                 {0.25f, 0.2f},
                                                                 {0.35f, 0.0f},
                                                                 {0.7f, 0.0f},
                                                                 {0.85f, 0.5f},
                                                                 {1.0f, 0.0f}});
  scene.add(tets, std::make_shared<StochasticTetrahedraRenderer>(tet_params), "tetrahedra");

  // Its external faces, faint, so the mesh's box is seen around the volume.
  ExternalFacesOptions faces;
  faces.color = {200, 210, 230};
  faces.opacity = 0.08f;
  StochasticPolygonRenderer::Params face_params;
  face_params.edge_factor = 1.0f;
  scene.add(make_object(external_faces(std::get<UnstructuredVolumeObject>(*tets), faces)),
            std::make_shared<StochasticPolygonRenderer>(face_params), "external faces");

  // A second volume on a uniform grid, overlapping a corner of the first.
  StructuredVolumeObject grid = marschner_lobb(48, 4.0f, 0.3f);
  grid.xform = glm::translate(glm::mat4(1.0f), glm::vec3(0.9f, 0.8f, 0.5f)) *
               glm::scale(glm::mat4(1.0f), glm::vec3(0.7f));
  StochasticUniformGridRenderer::Params grid_params;
  grid_params.step_voxels = 1.0f;
  grid_params.transfer_function =
      band(ColorMapPreset::Rainbow, {{0.0f, 0.0f}, {0.55f, 0.0f}, {0.6f, 0.35f}, {0.65f, 0.0f}});
  scene.add(make_object(std::move(grid)),
            std::make_shared<StochasticUniformGridRenderer>(grid_params), "grid volume");

  // A semi-transparent torus around both.
  PolygonObject ring = torus_mesh(96, 24, 1.55f, 0.16f);
  ring.color = {255, 196, 92};
  ring.opacity = 0.5f;
  ring.xform = glm::rotate(glm::mat4(1.0f), 0.5f, glm::vec3(1.0f, 0.2f, 0.0f));
  StochasticPolygonRenderer::Params ring_params;
  ring_params.shading = blinn;
  scene.add(make_object(std::move(ring)), std::make_shared<StochasticPolygonRenderer>(ring_params),
            "surface");

  // A particle set: a sphere of points (a particle volume's stand-in), one
  // random half drawn per pass.
  const float scale = float(std::min(options.width, options.height)) / 512.0f;
  StochasticPointRenderer::Params point_params;
  point_params.point_size_px = std::max(1.0f, 2.0f * scale);
  point_params.shading = blinn;
  point_params.opacity = 0.5f;
  Node& sphere = scene.add(make_object(sphere_points(40000)),
                           std::make_shared<StochasticPointRenderer>(point_params), "particles");
  sphere.xform = glm::translate(glm::mat4(1.0f), glm::vec3(-1.3f, -0.9f, 0.4f)) *
                 glm::scale(glm::mat4(1.0f), glm::vec3(0.45f));

  scene.camera = Camera::look_at_bounds(scene.bounds(), glm::vec3(1.0f, -1.6f, 0.9f), options.width,
                                        options.height, 30.0f);
  scene.camera.up = {0.0f, 0.0f, 1.0f};
  Light key;
  key.type = LightType::Directional;
  key.direction = glm::normalize(glm::vec3(-0.5f, 0.8f, -0.6f));
  scene.lights.push_back(key);
  return scene;
}

}  // namespace tsubu
