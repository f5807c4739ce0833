// Exact and hybrid compositing and the compositor's mode decisions
// (docs/fused.md).
#include <algorithm>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "scene/fused_test_scene.hpp"
#include "support/test_scenes.hpp"
#include "tsubu/scene/scene_file.hpp"
#include "tsubu/scene/stochastic_rendering_compositor.hpp"

namespace tsubu {
namespace {

using test::fused_scene;
using test::FusedSceneOptions;

bool decided(const RenderStats& s, const std::string& what) {
  return std::any_of(s.decisions.begin(), s.decisions.end(),
                     [&](const std::string& d) { return d.find(what) != std::string::npos; });
}

std::string all_decisions(const RenderStats& s) {
  std::string out;
  for (const auto& d : s.decisions) out += d + "\n";
  return out;
}

RenderOptions with_mode(RenderMode m, std::uint32_t passes = 16) {
  RenderOptions o;
  o.mode = m;
  o.passes = passes;
  return o;
}

TEST(FusedDecision, AutoOpaqueSceneIsOnePassStochastic) {
  Scene s = fused_scene();
  s.nodes.clear();  // an opaque surface and opaque points only
  s.add(make_object(test::fused_quad(0.0f, 1.0f)), std::make_shared<PolygonRenderer>(), "opaque");
  s.add(make_object(test::fused_particles(50)), std::make_shared<StochasticPointRenderer>(), "pts");
  const RenderResult r = render(s, with_mode(RenderMode::Auto, 20));
  EXPECT_EQ(r.stats.mode, RenderMode::Stochastic);
  EXPECT_EQ(r.stats.passes, 1u) << all_decisions(r.stats);
  EXPECT_TRUE(decided(r.stats, "mode stochastic (auto): every drawable is deterministic"));
  EXPECT_TRUE(decided(r.stats, "1 pass instead of 20"));
}

TEST(FusedDecision, AutoWithoutParticlesIsExact) {
  for (bool stochastic : {true, false}) {
    FusedSceneOptions o;
    o.stochastic = stochastic;
    const RenderResult r = render(fused_scene(o), with_mode(RenderMode::Auto, 16));
    EXPECT_EQ(r.stats.mode, RenderMode::Exact) << all_decisions(r.stats);
    EXPECT_EQ(r.stats.passes, 1u);
    EXPECT_TRUE(decided(r.stats, "mode exact (auto): no particles"));
    EXPECT_TRUE(std::isinf(r.stats.estimated_psnr_db));
  }
}

TEST(FusedDecision, AutoWithParticlesIsHybrid) {
  FusedSceneOptions o;
  o.particles = true;
  const RenderResult r = render(fused_scene(o), with_mode(RenderMode::Auto, 6));
  EXPECT_EQ(r.stats.mode, RenderMode::Hybrid) << all_decisions(r.stats);
  EXPECT_EQ(r.stats.passes, 6u);
  EXPECT_TRUE(decided(r.stats, "mode hybrid (auto): StochasticPointRenderer 'particles'"));
  EXPECT_TRUE(decided(r.stats, "'particles': stochastic, unshaded, not ray-traversable"));
  EXPECT_TRUE(decided(r.stats, "'tets': stochastic, unshaded, ray-traversable"));
}

TEST(FusedDecision, ForcedStochasticRunsEveryPass) {
  const RenderResult r = render(fused_scene(), with_mode(RenderMode::Stochastic, 5));
  EXPECT_EQ(r.stats.mode, RenderMode::Stochastic);
  EXPECT_EQ(r.stats.passes, 5u);
  EXPECT_TRUE(decided(r.stats, "mode stochastic (asked for)"));
  // Noisy: not the exact image.
  const RenderResult e = render(fused_scene(), with_mode(RenderMode::Exact));
  EXPECT_GT(mse_rgb(r.image, e.image), 0.0);
}

TEST(FusedDecision, ForcedExactWithParticlesIsAnError) {
  FusedSceneOptions o;
  o.particles = true;
  try {
    render(fused_scene(o), with_mode(RenderMode::Exact));
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::Unsupported);
    EXPECT_NE(std::string(e.what()).find("'particles' is not ray-traversable"), std::string::npos)
        << e.what();
  }
}

TEST(FusedDecision, ShadingOnlyWithALightAndWhenAsked) {
  FusedSceneOptions o;
  o.grid_shading = true;
  RenderResult r = render(fused_scene(o), with_mode(RenderMode::Exact));
  EXPECT_TRUE(decided(r.stats, "'grid': unshaded (no light in the scene)"))
      << all_decisions(r.stats);
  o.light = true;
  r = render(fused_scene(o), with_mode(RenderMode::Exact));
  EXPECT_TRUE(decided(r.stats, "'grid': shaded (the renderer asks and the scene has a light)"))
      << all_decisions(r.stats);
  const Image shaded = r.image;
  o.grid_shading = false;
  r = render(fused_scene(o), with_mode(RenderMode::Exact));
  EXPECT_TRUE(decided(r.stats, "'grid': unshaded (the renderer does not ask for shading)"));
  EXPECT_GT(mse_rgb(shaded, r.image), 0.0);  // the light changed the grid's colours
}

TEST(FusedDecision, ObjectOutOfViewIsNotPrepared) {
  Scene s = fused_scene();
  StructuredVolumeObject far = test::fused_grid();
  far.origin = glm::vec3(500.0f, 0.0f, 0.0f);
  VolumeRenderParams vp;
  vp.transfer_function.set_opacities({{0.0f, 1.0f}, {1.0f, 1.0f}});
  s.add(make_object(far), std::make_shared<StochasticUniformGridRenderer>(vp), "far");
  const Image with_far = render(s, with_mode(RenderMode::Auto)).image;
  const RenderResult r = render(s, with_mode(RenderMode::Auto));
  EXPECT_TRUE(decided(r.stats, "'far': nothing in view, skipped (its bounds lie outside the view)"))
      << all_decisions(r.stats);
  RenderOptions keep = with_mode(RenderMode::Auto);
  keep.skip_out_of_view = false;
  const RenderResult k = render(s, keep);
  EXPECT_FALSE(decided(k.stats, "'far': nothing in view"));
  EXPECT_EQ(k.image.to_rgba8(), with_far.to_rgba8());  // skipping it never changes the image
}

TEST(FusedDecision, EmptySpaceSkippingIsReported) {
  const RenderResult r = render(fused_scene(), with_mode(RenderMode::Exact));
  EXPECT_TRUE(decided(r.stats, "'grid': empty space skipped")) << all_decisions(r.stats);
  EXPECT_FALSE(decided(r.stats, "'tets': empty space skipped"));
}

TEST(FusedDecision, UnknownModeNameIsAnError) {
  EXPECT_EQ(parse_render_mode("hybrid"), RenderMode::Hybrid);
  EXPECT_EQ(to_string(RenderMode::Exact), "exact");
  EXPECT_THROW(parse_render_mode("fast"), Error);
}

}  // namespace
}  // namespace tsubu

namespace tsubu {
namespace {

TEST(FusedDecision, SceneFileNamesTheMode) {
  const std::string scene = R"({"mode": "hybrid", "nodes": [{"object": "p",
      "renderer": {"type": "StochasticPointRenderer"}}],
      "objects": {"p": {"points": [[0, 0, 0], [1, 1, 1]]}}})";
  EXPECT_EQ(parse_scene(scene, ".", "inline.json").options.mode, RenderMode::Hybrid);
  EXPECT_EQ(parse_scene(R"({"nodes": []})", ".", "inline.json").options.mode, RenderMode::Auto);
  try {
    parse_scene(R"({"mode": "fast", "nodes": []})", ".", "inline.json");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("mode"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace tsubu
