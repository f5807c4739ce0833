#include "tsubu/scene/demo_scene.hpp"

#include <cmath>

#include "tsubu/render/stochastic_point_renderer.hpp"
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

// A torus of points around the sphere, one colour.
PointObject torus_points(int nu, int nv, float major, float minor) {
  PointObject p;
  const std::size_t n = std::size_t(nu) * nv;
  p.positions = Array<glm::vec3>(n);
  p.normals = Array<glm::vec3>(n);
  p.color = {255, 190, 90};
  for (int a = 0; a < nu; ++a) {
    const float u = 2.0f * kPi * (float(a) + 0.5f) / float(nu);
    for (int b = 0; b < nv; ++b) {
      // Offset every other ring by half a step so the lattice has no moiré.
      const float v = 2.0f * kPi * (float(b) + 0.5f * float(a & 1)) / float(nv);
      const glm::vec3 ring(std::cos(u), 0.0f, std::sin(u));
      const glm::vec3 nrm = std::cos(v) * ring + glm::vec3(0.0f, std::sin(v), 0.0f);
      p.positions[std::size_t(a) * nv + b] = major * ring + minor * nrm;
      p.normals[std::size_t(a) * nv + b] = nrm;
    }
  }
  return p;
}
}  // namespace

Scene demo_scene(const DemoOptions& options) {
  Scene scene;
  scene.seed = options.seed;
  scene.background = {0.08f, 0.09f, 0.12f, 1.0f};
  const float scale = float(std::min(options.width, options.height)) / 512.0f;

  Shading lambert;
  lambert.model = ShadingModel::BlinnPhong;
  lambert.ambient = 0.25f;
  lambert.diffuse = 0.75f;
  lambert.specular = 0.25f;
  lambert.shininess = 30.0f;

  StochasticPointRenderer::Params sphere_params;
  sphere_params.point_size_px = std::max(1.0f, 2.5f * scale);
  sphere_params.shading = lambert;
  scene.add(make_object(sphere_points(160000)),
            std::make_shared<StochasticPointRenderer>(sphere_params), "sphere");

  StochasticPointRenderer::Params torus_params = sphere_params;
  torus_params.opacity = 0.5f;  // each pass draws a random half of the torus's points
  Node& torus = scene.add(make_object(torus_points(900, 90, 1.55f, 0.22f)),
                          std::make_shared<StochasticPointRenderer>(torus_params), "torus");
  torus.xform = glm::rotate(glm::mat4(1.0f), 0.45f, glm::vec3(1.0f, 0.0f, 0.3f));

  scene.camera = Camera::look_at_bounds(scene.bounds(), glm::vec3(0.3f, 0.45f, 1.0f), options.width,
                                        options.height, 30.0f);
  Light key;
  key.type = LightType::Directional;
  key.direction = glm::normalize(glm::vec3(-0.5f, -0.6f, -1.0f));
  scene.lights.push_back(key);
  return scene;
}

}  // namespace tsubu
