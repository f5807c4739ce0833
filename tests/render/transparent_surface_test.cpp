// Semi-transparent surfaces: the exact path (PolygonRenderer on a
// translucent object) against analytic composites, and the stochastic path
// (StochasticPolygonRenderer) converging to it.
#include <cmath>
#include <iostream>

#include <gtest/gtest.h>

#include "render/surface_material.hpp"
#include "render/surface_test_scenes.hpp"
#include "support/image_compare.hpp"
#include "support/test_scenes.hpp"
#include "tsubu/render/polygon_renderer.hpp"
#include "tsubu/render/stochastic_polygon_renderer.hpp"

namespace tsubu {
namespace {

using test::add_quad;
using test::pixel;

// The stochastic path both ways: layers gathered once per frame, or the
// filter in every pass.
class StochasticPaths : public ::testing::TestWithParam<bool> {};
INSTANTIATE_TEST_SUITE_P(StochasticPolygonRenderer, StochasticPaths, ::testing::Values(true, false),
                         [](const auto& info) {
                           return info.param ? "ReusedLayers" : "FilterEveryPass";
                         });

struct Layer {
  float z;
  glm::u8vec3 color;
  float alpha;
};

// Full-view quads, one per layer, listed in a shuffled order so that neither
// primitive order nor insertion order is depth order.
PolygonObject layers(const std::vector<Layer>& ls) {
  PolygonObject o;
  o.color_binding = ColorBinding::Primitive;
  o.opacity_binding = ColorBinding::Primitive;
  for (const Layer& l : ls) {
    add_quad(o, -2, -2, 2, 2, l.z);
    for (int k = 0; k < 2; ++k) {
      o.colors.vector().push_back(l.color);
      o.opacities.vector().push_back(l.alpha);
    }
  }
  return o;
}

const std::vector<Layer> kThree = {
    {-1.0f, {0, 255, 0}, 0.3f}, {0.5f, {255, 0, 0}, 0.5f}, {-2.0f, {0, 0, 255}, 0.8f}};
const glm::vec4 kBackground{0.1f, 0.2f, 0.3f, 1.0f};

template <class R>
Scene layer_scene(const std::vector<Layer>& ls, std::shared_ptr<R> renderer, int n = 8) {
  Scene s;
  s.camera = test::ortho_down(n);
  s.background = kBackground;
  s.add(make_object(layers(ls)), renderer);
  return s;
}

PolygonRenderer::Params unshaded_exact() {
  PolygonRenderer::Params p;
  p.shading.model = ShadingModel::None;
  p.termination = 0.0f;
  return p;
}

TEST(PolygonRenderer, ExactMatchesTheAnalyticCompositeOfKnownLayers) {
  const Scene s = layer_scene(kThree, std::make_shared<PolygonRenderer>(unshaded_exact()));
  const RenderResult r = render(s, {});
  EXPECT_EQ(r.stats.passes, 1u);
  // Front to back: red (z 0.5), green (-1), blue (-2); then the background.
  glm::vec3 c(0.0f);
  float T = 1.0f;
  for (const Layer& l : {kThree[1], kThree[0], kThree[2]}) {
    c += T * l.alpha * glm::vec3(l.color) / 255.0f;
    T *= 1.0f - l.alpha;
  }
  c += T * glm::vec3(kBackground);
  for (const glm::vec4& got : r.image.color) {
    EXPECT_NEAR(got.r, c.r, 1e-5f);
    EXPECT_NEAR(got.g, c.g, 1e-5f);
    EXPECT_NEAR(got.b, c.b, 1e-5f);
  }
  // The depth written is the nearest layer's (eye at z 10, quad at 0.5).
  EXPECT_NEAR(r.image.depth[0], 9.5f, 1e-5f);
}

TEST(PolygonRenderer, ExactStopsAtTheTerminationThreshold) {
  auto p = unshaded_exact();
  p.termination = 0.45f;  // after red (T = 0.5) and green (T = 0.35): stop
  const Image img = render(layer_scene(kThree, std::make_shared<PolygonRenderer>(p))).image;
  const float T = 0.5f * 0.7f;
  EXPECT_NEAR(pixel(img, 3, 3).b, T * kBackground.b, 1e-5f);  // no blue layer
}

TEST(PolygonRenderer, CoplanarTranslucentLayersAreDeterministic) {
  // Two coincident quads of different colour: composited in primitive order.
  const std::vector<Layer> same_plane = {{0.0f, {255, 0, 0}, 0.5f}, {0.0f, {0, 0, 255}, 0.5f}};
  const Scene s = layer_scene(same_plane, std::make_shared<PolygonRenderer>(unshaded_exact()), 24);
  RenderOptions o;
  o.mode = RenderMode::Stochastic;  // the renderers' own passes, not exact fusion
  const auto first = test::render_bytes(s, o);
  for (int threads : {1, 2})
    for (int tile : {3, 16}) {
      o.threading.threads = threads;
      o.tile_size = tile;
      EXPECT_EQ(test::render_bytes(s, o), first);
    }
  const glm::vec4 c = pixel(render(s).image, 5, 17);
  EXPECT_NEAR(c.r, 0.5f + 0.25f * kBackground.r, 1e-5f);  // red first: primitives 0, 1
  EXPECT_NEAR(c.b, 0.25f + 0.25f * kBackground.b, 1e-5f);
}

TEST(PolygonRenderer, CameraInsideATranslucentCubeSeesOneWall) {
  PolygonObject box = test::cube();
  box.opacity = 0.5f;
  PolygonRenderer::Params p;
  p.shading.model = ShadingModel::None;
  Scene s;
  // Looking straight along +x from the centre: pixel centres cross the
  // faces' diagonals and the cube's edges, where two triangles meet.
  s.camera.eye = {0, 0, 0};
  s.camera.center = {1, 0, 0};
  s.camera.up = {0, 0, 1};
  s.camera.fov_y_degrees = 100.0f;
  s.camera.width = s.camera.height = 17;
  s.background = {0, 0, 0, 0};
  s.add(make_object(box), std::make_shared<PolygonRenderer>(p));
  const Image img = render(s).image;
  for (const glm::vec4& c : img.color) EXPECT_NEAR(c.a, 0.5f, 1e-6f);
}

TEST(StochasticPolygonRenderer, OpaqueObjectNeedsOnePass) {
  PolygonObject o;
  add_quad(o, -1, -1, 1, 1, 0);
  Scene s;
  s.camera = test::ortho_down(8);
  s.add(make_object(o), std::make_shared<StochasticPolygonRenderer>());
  RenderOptions opt;
  opt.mode = RenderMode::Stochastic;  // the renderers' own passes, not exact fusion
  opt.passes = 8;
  EXPECT_EQ(render(s, opt).stats.passes, 1u);
}

TEST_P(StochasticPaths, SameBytesForAnyThreadCountAndTileSize) {
  PolygonObject sphere = test::uv_sphere(12, 24, 0.9f);
  sphere.opacity = 0.4f;
  Scene s;
  s.camera = test::ortho_down(40);
  s.lights = {test::headlight()};
  StochasticPolygonRenderer::Params sp;
  sp.reuse_layers = GetParam();
  s.add(make_object(sphere), std::make_shared<StochasticPolygonRenderer>(sp));
  RenderOptions o;
  o.mode = RenderMode::Stochastic;  // the renderers' own passes, not exact fusion
  o.passes = 6;
  o.threading.threads = 1;
  const auto first = test::render_bytes(s, o);
  for (int threads : {1, 2})
    for (int tile : {7, 16, 40}) {
      o.threading.threads = threads;
      o.tile_size = tile;
      EXPECT_EQ(test::render_bytes(s, o), first) << threads << " threads, tile " << tile;
    }
  s.seed = 99;  // and the seed matters
  EXPECT_NE(test::render_bytes(s, o), first);
}

TEST(StochasticPolygonRenderer, PerFaceAndPerVertexOpacity) {
  PolygonObject o;
  add_quad(o, -1, -1, 1, 1, 0);
  o.opacity_binding = ColorBinding::Primitive;
  o.opacities = Array<float>{0.0f, 1.0f};
  StochasticPolygonRenderer::Params p;
  p.shading.model = ShadingModel::None;
  Scene s;
  s.camera = test::ortho_down(16);
  s.background = {0, 0, 0, 1};
  s.add(make_object(o), std::make_shared<StochasticPolygonRenderer>(p));
  RenderOptions opt;
  opt.mode = RenderMode::Stochastic;  // the renderers' own passes, not exact fusion
  opt.passes = 4;
  const Image img = render(s, opt).image;
  EXPECT_EQ(pixel(img, 12, 12), glm::vec4(0, 0, 0, 1));  // triangle 0, α 0: never drawn
  EXPECT_EQ(pixel(img, 3, 3), glm::vec4(1, 1, 1, 1));    // triangle 1, α 1: always
  // Per vertex: α 0 at the left edge, 1 at the right; the mean follows.
  o.opacity_binding = ColorBinding::Vertex;
  o.opacities = Array<float>{0.0f, 1.0f, 1.0f, 0.0f};
  Scene sv = s;
  sv.nodes.clear();
  sv.add(make_object(o), std::make_shared<StochasticPolygonRenderer>(p));
  opt.passes = 2000;
  const Image mean = render(sv, opt).image;
  const float want = (12.5f / 16.0f);  // x = -1 + 12.5/8 → α = (x + 1) / 2
  EXPECT_NEAR(pixel(mean, 12, 8).r, want, 0.04f);
}

TEST(StochasticPolygonRenderer, DepthOffsetMovesTheWrittenDepth) {
  PolygonObject o;
  add_quad(o, -1, -1, 1, 1, 0);
  StochasticPolygonRenderer::Params p;
  p.depth_offset = 0.25f;
  Scene s;
  s.camera = test::ortho_down(4);
  s.add(make_object(o), std::make_shared<StochasticPolygonRenderer>(p));
  EXPECT_NEAR(render(s).image.depth[5], 10.25f, 1e-5f);
}

TEST(SurfaceMaterial, EdgeEnhancementFollowsThePathLengthLaw) {
  using detail::enhance_edge;
  EXPECT_FLOAT_EQ(enhance_edge(0.5f, 1.0f, 1.0f), 0.5f);   // head-on: unchanged
  EXPECT_FLOAT_EQ(enhance_edge(0.5f, 0.5f, 1.0f), 0.75f);  // 60°: twice the path
  EXPECT_FLOAT_EQ(enhance_edge(0.5f, 0.5f, 0.0f), 0.5f);   // k = 0: off
  EXPECT_FLOAT_EQ(enhance_edge(0.3f, 0.0f, 16.0f), 1.0f);  // edge-on: opaque, no NaN
  EXPECT_FLOAT_EQ(enhance_edge(0.0f, 0.0f, 16.0f), 0.0f);  // nothing stays nothing
}

TEST(StochasticPolygonRenderer, EdgeEnhancementRaisesOpacityAtTheSilhouette) {
  PolygonObject sphere = test::uv_sphere(24, 48, 0.9f);
  sphere.opacity = 0.2f;
  auto alpha_at = [&](float k, int x) {
    PolygonRenderer::Params p;
    p.edge_factor = k;
    Scene s;
    s.camera = test::ortho_down(40);
    s.background = {0, 0, 0, 0};
    s.add(make_object(sphere), std::make_shared<PolygonRenderer>(p));
    return pixel(render(s).image, x, 20).a;
  };
  EXPECT_NEAR(alpha_at(2.0f, 20), alpha_at(0.0f, 20), 0.02f);  // centre: head-on
  EXPECT_GT(alpha_at(2.0f, 2), alpha_at(0.0f, 2) + 0.2f);      // rim: edge-on
}

// The stochastic mean converges to the exact composite with error ∝ 1/√n:
// fit the log-log slope of RMS error against passes.
TEST_P(StochasticPaths, ConvergesToTheExactPathAsOneOverSqrtN) {
  const Image exact =
      render(layer_scene(kThree, std::make_shared<PolygonRenderer>(unshaded_exact()), 16)).image;
  StochasticPolygonRenderer::Params sp;
  sp.shading.model = ShadingModel::None;
  sp.reuse_layers = GetParam();
  const Scene s = layer_scene(kThree, std::make_shared<StochasticPolygonRenderer>(sp), 16);
  std::vector<double> lx, ly;
  for (std::uint32_t n : {16u, 64u, 256u, 1024u, 4096u}) {
    RenderOptions o;
    o.mode = RenderMode::Stochastic;  // the renderers' own passes, not exact fusion
    o.passes = n;
    const Image img = render(s, o).image;
    double se = 0;
    for (std::size_t i = 0; i < img.color.size(); ++i)
      for (int c = 0; c < 3; ++c)
        se += std::pow(double(img.color[i][c]) - double(exact.color[i][c]), 2);
    lx.push_back(std::log(double(n)));
    ly.push_back(0.5 * std::log(se / double(3 * img.color.size())));
  }
  const double mx = (lx[0] + lx[1] + lx[2] + lx[3] + lx[4]) / 5,
               my = (ly[0] + ly[1] + ly[2] + ly[3] + ly[4]) / 5;
  double sxy = 0, sxx = 0;
  for (int i = 0; i < 5; ++i) {
    sxy += (lx[i] - mx) * (ly[i] - my);
    sxx += (lx[i] - mx) * (lx[i] - mx);
  }
  const double slope = sxy / sxx;
  std::cout << "stochastic vs exact: RMS log-log slope " << slope << "\n";
  EXPECT_NEAR(slope, -0.5, 0.1) << "RMS at 16 passes " << std::exp(ly[0]) << ", at 4096 "
                                << std::exp(ly[4]);
}

TEST(StochasticPolygonRenderer, ReusedLayersDrawWhatTheFilterDraws) {
  // Same keys, same acceptance: pass for pass the same fragments.
  StochasticPolygonRenderer::Params reuse, filter;
  reuse.shading.model = filter.shading.model = ShadingModel::None;
  filter.reuse_layers = false;
  RenderOptions o;
  o.mode = RenderMode::Stochastic;  // the renderers' own passes, not exact fusion
  o.passes = 16;
  const Image a =
      render(layer_scene(kThree, std::make_shared<StochasticPolygonRenderer>(reuse), 24), o).image;
  const Image b =
      render(layer_scene(kThree, std::make_shared<StochasticPolygonRenderer>(filter), 24), o).image;
  EXPECT_EQ(a.to_rgba8(), b.to_rgba8());
}

TEST(StochasticPolygonRenderer, PixelsWithTooManyLayersFallBackToTheFilter) {
  // 70 faint layers: more than a pixel's layer list holds.
  std::vector<Layer> many;
  for (int i = 0; i < 70; ++i)
    many.push_back(
        {-0.01f * float(i), glm::u8vec3(255 * (i % 2), 128, 255 * ((i + 1) % 2)), 0.03f});
  const Image exact =
      render(layer_scene(many, std::make_shared<PolygonRenderer>(unshaded_exact()), 4)).image;
  StochasticPolygonRenderer::Params sp;
  sp.shading.model = ShadingModel::None;
  RenderOptions o;
  o.mode = RenderMode::Stochastic;  // the renderers' own passes, not exact fusion
  o.passes = 3000;
  const Image mean =
      render(layer_scene(many, std::make_shared<StochasticPolygonRenderer>(sp), 4), o).image;
  for (std::size_t i = 0; i < exact.color.size(); ++i)
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(mean.color[i][c], exact.color[i][c], 0.04f);
}

// Overlapping half-transparent quads, drawn exactly: every overlap shows the
// front-to-back composite of its layers.
TEST(Golden, PolygonTranslucentQuads) {
  PolygonObject o;
  o.color_binding = ColorBinding::Primitive;
  const glm::u8vec3 colors[3] = {{230, 40, 40}, {40, 200, 60}, {50, 80, 230}};
  const float xs[3] = {-0.8f, -0.35f, -0.6f}, ys[3] = {-0.2f, -0.75f, -0.75f};
  for (int i = 0; i < 3; ++i) {
    add_quad(o, xs[i], ys[i], xs[i] + 1.1f, ys[i] + 1.1f, 0.2f * float(i));
    o.colors.vector().push_back(colors[i]);
    o.colors.vector().push_back(colors[i]);
  }
  o.opacity = 0.5f;
  Scene s;
  s.camera = test::ortho_down(64);
  s.background = {1, 1, 1, 1};
  s.add(make_object(o), std::make_shared<PolygonRenderer>(unshaded_exact()));
  EXPECT_TRUE(test::matches_golden(render(s).image, "polygon_translucent_quads"));
}

}  // namespace
}  // namespace tsubu
