// Shading of both tetrahedra renderers with per-cell gradients: the gradients
// are the linear field's, they are built only when shading is asked and a
// light exists, and Lambert scales the exact image by the analytic factor.
#include <gtest/gtest.h>

#include <cmath>

#include "render/tet_volume_frame.hpp"
#include "support/test_scenes.hpp"
#include "tet_test_meshes.hpp"
#include "tet_test_scenes.hpp"
#include "tsubu/render/stochastic_tetrahedra_renderer.hpp"

namespace tsubu {
namespace {

const glm::vec3 kSlope(0.3f, 0.2f, 0.4f);

UnstructuredVolumeObject slope_mesh() {
  return test::cube_of_tets(5, TetrahedraSplit::Five, kSlope, 0.1f);
}

Light key_light() {
  Light l;
  l.type = LightType::Directional;
  l.direction = glm::normalize(glm::vec3(0.4f, -0.3f, -1.0f));
  return l;
}

TEST(TetrahedraShading, CellGradientsAreTheLinearFieldsGradient) {
  const auto mesh = detail::prepare_tet_mesh(test::cube_of_tets(4, TetrahedraSplit::Six, kSlope));
  const std::vector<glm::vec3> g = detail::cell_gradients(*mesh, Threading{});
  ASSERT_EQ(g.size(), mesh->cell_count());
  float worst = 0.0f;
  for (const glm::vec3& v : g) worst = std::max(worst, glm::length(v - kSlope));
  EXPECT_LT(worst, 1e-4f);
  auto cells = test::cube_of_tets(3);
  cells.values = ValueArray();
  Array<float> cv(cells.cell_count());
  for (std::size_t c = 0; c < cv.size(); ++c) cv[c] = float(c % 5);
  cells.cell_values = cv;
  const auto cm = detail::prepare_tet_mesh(cells);
  for (const glm::vec3& v : detail::cell_gradients(*cm, Threading{}))
    ASSERT_EQ(v, glm::vec3(0.0f)) << "cell data has no gradient";
}

// No gradient is built, and the image does not change, unless a model is
// set AND the frame has a light; then the image changes.
TEST(TetrahedraShading, OnlyWhenAskedAndLit) {
  const Light light = key_light();
  const Object volume(slope_mesh());
  const Camera camera = Camera::look_at_bounds(Bounds{glm::vec3(0.0f), glm::vec3(1.0f)},
                                               glm::vec3(1.0f, -1.6f, 0.9f), 24, 24);
  const CameraFrame cam(camera);
  for (const bool lit : {false, true})
    for (const bool asked : {false, true}) {
      TetrahedraParams p;
      p.transfer_function = test::linear_extinction_tf(1.0f, false);
      if (asked) p.shading.model = ShadingModel::Lambert;
      FrameContext fc;
      fc.camera = &cam;
      if (lit) fc.lights = std::span<const Light>(&light, 1);
      detail::TetVolumeCache cache;
      const detail::TetVolumeFrame f = detail::make_tet_volume_frame(volume, fc, p, cache, "t");
      EXPECT_EQ(f.shaded, lit && asked);
      EXPECT_EQ(f.gradients != nullptr, lit && asked);
      EXPECT_EQ(cache.gradient_builds(), lit && asked ? 1u : 0u);
      (void)detail::make_tet_volume_frame(volume, fc, p, cache, "t");
      EXPECT_EQ(cache.gradient_builds(), lit && asked ? 1u : 0u) << "gradients are cached";
    }

  for (const bool stochastic : {false, true}) {
    auto image = [&](bool lit, ShadingModel model) {
      std::shared_ptr<const Renderer> r;
      Shading sh;
      sh.model = model;
      sh.specular = 0.5f;  // Lambert ignores it
      if (stochastic) {
        StochasticTetrahedraRenderer::Params p;
        p.transfer_function = test::linear_extinction_tf(1.0f, false);
        p.shading = sh;
        r = std::make_shared<StochasticTetrahedraRenderer>(p);
      } else {
        TetrahedraRenderer::Params p;
        p.transfer_function = test::linear_extinction_tf(1.0f, false);
        p.shading = sh;
        r = std::make_shared<TetrahedraRenderer>(p);
      }
      Scene s = test::volume_scene(slope_mesh(), r, 24);
      if (lit) s.lights.push_back(key_light());
      RenderOptions o;
      o.mode = RenderMode::Stochastic;  // the renderers' own passes, not exact fusion
      o.passes = 4;
      return test::render_bytes(s, o);
    };
    const auto plain = image(false, ShadingModel::None);
    EXPECT_EQ(plain, image(true, ShadingModel::None)) << "a light alone changes nothing";
    EXPECT_EQ(plain, image(false, ShadingModel::Lambert)) << "shading without a light";
    const auto lambert = image(true, ShadingModel::Lambert);
    EXPECT_NE(plain, lambert) << "stochastic " << stochastic;
    EXPECT_NE(lambert, image(true, ShadingModel::BlinnPhong));
  }
}

// A linear field has one normal, -a / |a|: Lambert multiplies every
// segment's colour, hence the composited colour, by ambient + diffuse
// max(0, n . l), with n turned towards the viewer (two-sided).
TEST(TetrahedraShading, LambertScalesTheExactImageByTheAnalyticFactor) {
  auto render_with = [&](ShadingModel model) {
    TetrahedraRenderer::Params p;
    p.transfer_function = test::linear_extinction_tf(1.0f);
    p.shading.model = model;
    Scene s = test::volume_scene(slope_mesh(), std::make_shared<TetrahedraRenderer>(p), 24);
    s.lights.push_back(key_light());
    return std::make_pair(render(s).image, CameraFrame(s.camera));
  };
  const auto [plain, cam] = render_with(ShadingModel::None);
  const Image lit = render_with(ShadingModel::Lambert).first;
  const Shading sh;  // default ambient and diffuse, as the renderer's
  const glm::vec3 l = -key_light().direction;
  int checked = 0;
  float worst = 0.0f;
  for (int y = 0; y < 24; ++y)
    for (int x = 0; x < 24; ++x) {
      const glm::vec4 a = plain.color[std::size_t(y) * 24 + std::size_t(x)],
                      b = lit.color[std::size_t(y) * 24 + std::size_t(x)];
      if (!(a.a > 0.05f)) continue;
      const glm::vec3 v = cam.ray(float(x) + 0.5f, float(y) + 0.5f).direction;
      glm::vec3 n = -glm::normalize(kSlope);
      if (glm::dot(n, v) > 0.0f) n = -n;
      const float factor = sh.ambient + sh.diffuse * std::max(0.0f, glm::dot(n, l));
      // The image is composited over a black, transparent background: rgb is
      // premultiplied, alpha unchanged.
      worst = std::max({worst, std::abs(b.r - factor * a.r), std::abs(b.a - a.a)});
      ++checked;
    }
  EXPECT_GT(checked, 100);
  EXPECT_LT(worst, 2e-3f);
}

}  // namespace
}  // namespace tsubu
