#include "tsubu/render/stochastic_point_renderer.hpp"

#include <gtest/gtest.h>

#include "tsubu/scene/stochastic_rendering_compositor.hpp"

namespace tsubu {
namespace {

// An orthographic camera looking down -z at the unit square [-1, 1]^2, 20x20 px.
Camera square_camera() {
  Camera c;
  c.projection = Projection::Orthographic;
  c.eye = {0, 0, 10};
  c.center = {0, 0, 0};
  c.ortho_height = 2.0f;
  c.width = c.height = 20;
  return c;
}

Scene one_point_scene(glm::vec3 where, StochasticPointRenderer::Params params) {
  PointObject p;
  p.positions = Array<glm::vec3>{where};
  p.color = {255, 0, 0};
  Scene s;
  s.camera = square_camera();
  s.background = {0, 0, 0, 1};
  s.add(make_object(p), std::make_shared<StochasticPointRenderer>(params));
  return s;
}

TEST(StochasticPointRenderer, PointLandsOnItsPixel) {
  StochasticPointRenderer::Params params;
  params.point_size_px = 1.0f;
  // World x = 0.05 is pixel column 10 (0.05 = -1 + 10.5 * 0.1).
  const Image img = render(one_point_scene({0.05f, 0.05f, 0.0f}, params)).image;
  for (int y = 0; y < 20; ++y)
    for (int x = 0; x < 20; ++x) {
      const float r = img.color[std::size_t(y) * 20 + x].r;
      if (x == 10 && y == 9) {
        EXPECT_EQ(r, 1.0f);
        EXPECT_NEAR(img.depth[std::size_t(y) * 20 + x], 10.0f, 1e-5f);
      } else {
        EXPECT_EQ(r, 0.0f) << x << "," << y;
      }
    }
}

TEST(StochasticPointRenderer, DiscCoversPixelCentresWithinRadius) {
  StochasticPointRenderer::Params params;
  params.point_size_px = 5.0f;
  const Image img = render(one_point_scene({0.0f, 0.0f, 0.0f}, params)).image;
  int covered = 0;
  for (const auto& c : img.color) covered += c.r > 0.5f;
  // Pixel centres within 2.5 px of a pixel corner: 4 + 8 + 4 + 4 + 4 = 24? Count it.
  int expected = 0;
  for (int y = 0; y < 20; ++y)
    for (int x = 0; x < 20; ++x) {
      const float dx = x + 0.5f - 10.0f, dy = y + 0.5f - 10.0f;
      expected += dx * dx + dy * dy <= 6.25f;
    }
  EXPECT_EQ(covered, expected);
}

TEST(StochasticPointRenderer, NearestPointWins) {
  PointObject p;
  p.positions = Array<glm::vec3>{{0.05f, 0.05f, -1.0f}, {0.05f, 0.05f, 1.0f}};
  p.colors = Array<glm::u8vec3>{{255, 0, 0}, {0, 255, 0}};
  Scene s;
  s.camera = square_camera();
  s.add(make_object(p), std::make_shared<StochasticPointRenderer>());
  const Image img = render(s).image;
  EXPECT_EQ(img.color[9 * 20 + 10], glm::vec4(0, 1, 0, 1));
}

TEST(StochasticPointRenderer, OpacityBecomesCoverageOverPasses) {
  StochasticPointRenderer::Params params;
  params.point_size_px = 1.0f;
  params.opacity = 0.3f;
  RenderOptions opt;
  opt.passes = 4000;
  const RenderResult r = render(one_point_scene({0.05f, 0.05f, 0.0f}, params), opt);
  EXPECT_EQ(r.stats.passes, 4000u);
  // Binomial(4000, 0.3): standard deviation of the mean ~ 0.0072; 5 sigma.
  EXPECT_NEAR(r.image.color[9 * 20 + 10].r, 0.3f, 0.036f);
}

TEST(StochasticPointRenderer, PassKDrawsSetK) {
  PointObject p;
  p.positions = Array<glm::vec3>{{-0.95f, 0.95f, 0}, {0.95f, -0.95f, 0}};
  p.set_offsets = Array<std::uint64_t>{0, 1, 2};
  Scene s;
  s.camera = square_camera();
  s.add(make_object(p), std::make_shared<StochasticPointRenderer>());
  RenderOptions opt;
  opt.passes = 2;
  const Image img = render(s, opt).image;
  // Each corner point is drawn in exactly one of the two passes.
  EXPECT_NEAR(img.color[0].r, 0.5f, 1e-6f);
  EXPECT_NEAR(img.color[19 * 20 + 19].r, 0.5f, 1e-6f);
}

TEST(StochasticPointRenderer, ShadingNeedsLightAndNormals) {
  StochasticPointRenderer::Params params;
  params.shading.model = ShadingModel::Lambert;
  params.shading.ambient = 0.0f;
  params.shading.diffuse = 1.0f;
  PointObject p;
  p.positions = Array<glm::vec3>{{0.05f, 0.05f, 0.0f}};
  p.normals = Array<glm::vec3>{glm::normalize(glm::vec3(1, 0, 1))};
  Scene s;
  s.camera = square_camera();
  s.add(make_object(p), std::make_shared<StochasticPointRenderer>(params));
  EXPECT_EQ(render(s).image.color[9 * 20 + 10].r, 1.0f);  // no light: unshaded
  Light l;
  l.direction = {0, 0, -1};
  s.lights.push_back(l);
  const RenderResult r = render(s);
  EXPECT_NEAR(r.image.color[9 * 20 + 10].r, std::sqrt(0.5f), 1e-3f);  // cos 45°
}

TEST(StochasticPointRenderer, RejectsOtherObjectsAndBadParams) {
  Scene s;
  s.camera = square_camera();
  s.add(make_object(PolygonObject{}), std::make_shared<StochasticPointRenderer>());
  EXPECT_THROW(render(s), Error);
  StochasticPointRenderer::Params bad;
  bad.opacity = 1.5f;
  EXPECT_THROW(render(one_point_scene({0, 0, 0}, bad)), Error);
}

TEST(StochasticPointRenderer, PointsBehindCameraAreCulled) {
  StochasticPointRenderer::Params params;
  Scene s = one_point_scene({0.0f, 0.0f, 20.0f}, params);
  s.camera.projection = Projection::Perspective;
  const RenderResult r = render(s);
  for (const auto& c : r.image.color) ASSERT_EQ(c.r, 0.0f);
}

}  // namespace
}  // namespace tsubu
