// LineRenderer and StochasticLineRenderer: lines as Embree linear curves.
#include "tsubu/render/line_renderer.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "render/surface_test_scenes.hpp"
#include "support/image_compare.hpp"
#include "support/test_scenes.hpp"

namespace tsubu {
namespace {

using test::pixel;

template <class R, class P>
Image draw(const LineObject& l, P params, int n = 32, std::uint32_t passes = 1) {
  Scene s;
  s.camera = test::ortho_down(n);
  s.background = {0, 0, 0, 0};
  s.lights = {test::headlight()};
  s.add(make_object(l), std::make_shared<R>(params));
  RenderOptions o;
  o.passes = passes;
  return render(s, o).image;
}

int covered_rows(const Image& img, int x) {
  int n = 0;
  for (int y = 0; y < img.height; ++y) n += pixel(img, x, y).a > 0.0f;
  return n;
}

TEST(LineRenderer, AStripCoversItsWidthFlatOrRound) {
  LineObject l;
  l.positions = Array<glm::vec3>{{-2, 0.01f, 0}, {0, 0.01f, 0}, {2, 0.01f, 0}};
  l.width = 0.25f;  // 4 pixels of 1/16
  for (LineStyle style : {LineStyle::Flat, LineStyle::Round}) {
    LineRenderer::Params p;
    p.style = style;
    const Image img = draw<LineRenderer>(l, p);
    EXPECT_EQ(covered_rows(img, 5), 4) << int(style);
    EXPECT_EQ(covered_rows(img, 16), 4) << int(style);  // the joint too
  }
}

TEST(LineRenderer, EveryLineTypeDrawsItsSegments) {
  LineObject l;
  // Four vertices on a square's corners.
  l.positions =
      Array<glm::vec3>{{-0.5f, -0.5f, 0}, {0.5f, -0.5f, 0}, {0.5f, 0.5f, 0}, {-0.5f, 0.5f, 0}};
  l.width = 0.1f;
  auto hit = [&](const Image& img, float x, float y) {
    return pixel(img, int((x + 1) * 16), int((1 - y) * 16)).a > 0.0f;
  };
  l.type = LineType::Strip;  // 0-1-2-3: bottom, right, top
  Image img = draw<LineRenderer>(l, LineRenderer::Params{});
  EXPECT_TRUE(hit(img, 0, -0.5f));
  EXPECT_TRUE(hit(img, 0.5f, 0));
  EXPECT_TRUE(hit(img, 0, 0.5f));
  EXPECT_FALSE(hit(img, -0.5f, 0));
  l.type = LineType::Uniline;  // 3-0-2: left, then the diagonal
  l.connections = Array<std::uint32_t>{3, 0, 2};
  img = draw<LineRenderer>(l, LineRenderer::Params{});
  EXPECT_TRUE(hit(img, -0.5f, 0));
  EXPECT_TRUE(hit(img, 0.1f, 0.1f));
  EXPECT_FALSE(hit(img, 0, -0.5f));
  l.type = LineType::Segment;  // 0-1 and 2-3: bottom and top, nothing joining them
  l.connections = Array<std::uint32_t>{0, 1, 2, 3};
  img = draw<LineRenderer>(l, LineRenderer::Params{});
  EXPECT_TRUE(hit(img, 0, -0.5f));
  EXPECT_TRUE(hit(img, 0, 0.5f));
  EXPECT_FALSE(hit(img, 0.5f, 0));
  l.type = LineType::Polyline;  // vertices 0..1 and 1..3
  l.connections = Array<std::uint32_t>{0, 1, 1, 3};
  img = draw<LineRenderer>(l, LineRenderer::Params{});
  EXPECT_TRUE(hit(img, 0.5f, 0));
  EXPECT_TRUE(hit(img, 0, 0.5f));
  EXPECT_FALSE(hit(img, -0.5f, 0));
}

TEST(LineRenderer, VertexColoursInterpolateAlongASegment) {
  LineObject l;
  l.positions = Array<glm::vec3>{{-1, 0.01f, 0}, {1, 0.01f, 0}};
  l.color_binding = ColorBinding::Vertex;
  l.colors = Array<glm::u8vec3>{{255, 0, 0}, {0, 0, 255}};
  l.width = 0.2f;
  const Image img = draw<LineRenderer>(l, LineRenderer::Params{});
  const glm::vec4 c = pixel(img, 8, 15);  // x = -0.46875: u = 0.265625
  EXPECT_NEAR(c.r, 1.0f - 0.265625f, 1e-3f);
  EXPECT_NEAR(c.b, 0.265625f, 1e-3f);
  l.color_binding = ColorBinding::Primitive;
  l.colors = Array<glm::u8vec3>{{0, 255, 0}};
  EXPECT_EQ(pixel(draw<LineRenderer>(l, LineRenderer::Params{}), 8, 15), glm::vec4(0, 1, 0, 1));
}

TEST(LineRenderer, ARoundTubeIsOneLayerNotTwo) {
  // A ray through a tube meets its front and back wall: one segment, one layer.
  LineObject l;
  l.positions = Array<glm::vec3>{{-1, 0.01f, 0}, {1, 0.01f, 0}};
  l.width = 0.3f;
  l.opacity = 0.5f;
  LineRenderer::Params p;
  p.style = LineStyle::Round;
  EXPECT_NEAR(pixel(draw<LineRenderer>(l, p), 16, 15).a, 0.5f, 1e-6f);
}

TEST(StochasticLineRenderer, ConvergesToTheExactLines) {
  LineObject l;
  l.type = LineType::Segment;
  l.positions =
      Array<glm::vec3>{{-1, -0.9f, 0}, {1, 0.9f, 0.5f}, {-1, 0.8f, 0.2f}, {1, -0.7f, -0.3f}};
  l.connections = Array<std::uint32_t>{0, 1, 2, 3};
  l.color_binding = ColorBinding::Primitive;
  l.colors = Array<glm::u8vec3>{{255, 60, 0}, {0, 120, 255}};
  l.width = 0.3f;
  l.opacity = 0.6f;
  for (LineStyle style : {LineStyle::Flat, LineStyle::Round}) {
    LineRenderer::Params ep;
    ep.style = style;
    ep.termination = 0.0f;
    StochasticLineRenderer::Params sp;
    sp.style = style;
    const Image exact = draw<LineRenderer>(l, ep, 24);
    const Image mean = draw<StochasticLineRenderer>(l, sp, 24, 1500);
    double worst = 0;
    for (std::size_t i = 0; i < exact.color.size(); ++i)
      for (int c = 0; c < 4; ++c)
        worst = std::max(worst, double(std::abs(exact.color[i][c] - mean.color[i][c])));
    EXPECT_LT(worst, 0.06) << int(style);  // ~4.7 sigma of a 1500-pass mean
  }
}

TEST(StochasticLineRenderer, SameBytesForAnyThreadCountAndTileSize) {
  LineObject l;
  for (int i = 0; i < 40; ++i) {
    const float t = float(i) / 39.0f * 12.0f;
    l.positions.vector().push_back({0.8f * std::cos(t), 0.8f * std::sin(t), t / 12.0f - 0.5f});
  }
  l.width = 0.15f;
  l.opacity = 0.5f;
  Scene s;
  s.camera = test::ortho_down(32);
  StochasticLineRenderer::Params p;
  p.style = LineStyle::Round;
  s.add(make_object(l), std::make_shared<StochasticLineRenderer>(p));
  RenderOptions o;
  o.passes = 5;
  const auto first = test::render_bytes(s, o);
  for (int threads : {1, 2})
    for (int tile : {6, 32}) {
      o.threading.threads = threads;
      o.tile_size = tile;
      EXPECT_EQ(test::render_bytes(s, o), first);
    }
}

// Lines golden: round shaded tubes of a helix with vertex colours, and flat
// translucent ribbons crossing it, in perspective.
TEST(Golden, Lines) {
  LineObject helix;
  helix.color_binding = ColorBinding::Vertex;
  for (int i = 0; i < 120; ++i) {
    const float t = float(i) / 119.0f;
    const float a = t * 4.0f * 6.2831853f;
    helix.positions.vector().push_back({0.7f * std::cos(a), 0.7f * std::sin(a), 2.0f * t - 1.0f});
    helix.colors.vector().push_back(
        glm::u8vec3(std::uint8_t(255 * t), 90, std::uint8_t(255 * (1 - t))));
  }
  helix.width = 0.12f;
  LineObject ribbons;
  ribbons.type = LineType::Segment;
  ribbons.positions =
      Array<glm::vec3>{{-1.2f, -1, -0.5f}, {1.2f, 1, 0.5f}, {-1.2f, 1, 0.4f}, {1.2f, -1, -0.4f}};
  ribbons.connections = Array<std::uint32_t>{0, 1, 2, 3};
  ribbons.color = {250, 230, 90};
  ribbons.width = 0.25f;
  ribbons.opacity = 0.5f;
  LineRenderer::Params round;
  round.style = LineStyle::Round;
  round.shading.model = ShadingModel::BlinnPhong;
  round.shading.specular = 0.4f;
  Scene s;
  s.add(make_object(helix), std::make_shared<LineRenderer>(round));
  s.add(make_object(ribbons), std::make_shared<LineRenderer>());
  s.camera = Camera::look_at_bounds(s.bounds(), {1.0f, -1.6f, 0.9f}, 96, 96);
  s.camera.up = {0, 0, 1};
  Light light;
  light.direction = glm::normalize(glm::vec3(-0.5f, 1.0f, -1.0f));
  s.lights = {light};
  s.background = {0.05f, 0.05f, 0.1f, 1};
  EXPECT_TRUE(test::matches_golden(render(s).image, "lines"));
}

}  // namespace
}  // namespace tsubu
