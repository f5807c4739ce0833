#include "tsubu/scene/stochastic_rendering_compositor.hpp"

#include <algorithm>
#include <thread>

#include <gtest/gtest.h>

#include "support/test_scenes.hpp"
#include "tsubu/core/random.hpp"
#include "tsubu/render/stochastic_point_renderer.hpp"
#include "tsubu/scene/demo_scene.hpp"

namespace tsubu {
namespace {

bool decided(const RenderStats& s, const std::string& what) {
  return std::any_of(s.decisions.begin(), s.decisions.end(),
                     [&](const std::string& d) { return d.find(what) != std::string::npos; });
}

Scene opaque_scene() {
  PointObject p;
  p.positions = Array<glm::vec3>{{0, 0, 0}, {0.5f, 0.5f, 0}};
  Scene s;
  s.add(make_object(p), std::make_shared<StochasticPointRenderer>());
  s.camera = Camera::look_at_bounds(s.bounds(), {0, 0, 1}, 32, 32);
  return s;
}

TEST(Compositor, OpaqueSceneNeedsOnePass) {
  RenderOptions opt;
  opt.passes = 50;
  const RenderResult r = render(opaque_scene(), opt);
  EXPECT_EQ(r.stats.passes, 1u);
  EXPECT_TRUE(decided(r.stats, "1 pass instead of 50"));
  opt.force_passes = true;
  EXPECT_EQ(render(opaque_scene(), opt).stats.passes, 50u);
}

TEST(Compositor, StochasticSceneRunsAllPasses) {
  RenderOptions opt;
  opt.passes = 5;
  const RenderResult r = render(demo_scene({64, 64, 1}), opt);
  EXPECT_EQ(r.stats.passes, 5u);
  EXPECT_EQ(r.stats.pass_ms.size(), 5u);
  EXPECT_TRUE(decided(r.stats, "'surface': stochastic"));
  EXPECT_TRUE(decided(r.stats, "'particles': stochastic"));
}

// A frame of one pass writes its image in the tile loop (no sums); a viewer
// (preview) keeps the accumulation path: the two give the same bytes, colour
// and depth, in the stochastic and the fused modes, over a coloured background.
TEST(Compositor, OnePassWritesTheAverageItself) {
  for (RenderMode mode : {RenderMode::Stochastic, RenderMode::Hybrid}) {
    Scene s = demo_scene({48, 40, 1});
    s.background = {0.2f, 0.3f, 0.7f, 1.0f};
    RenderOptions opt;
    opt.mode = mode;
    opt.passes = 1;
    const RenderResult direct = render(s, opt);
    int previews = 0;
    opt.preview = [&](const Image&, std::uint32_t) { return ++previews > 0; };
    const RenderResult summed = render(s, opt);
    EXPECT_EQ(previews, 1);
    ASSERT_EQ(direct.image.color.size(), summed.image.color.size());
    EXPECT_EQ(direct.stats.passes, 1u);
    EXPECT_EQ(direct.stats.estimated_psnr_db, summed.stats.estimated_psnr_db);
    EXPECT_TRUE(std::equal(direct.image.color.begin(), direct.image.color.end(),
                           summed.image.color.begin()));
    EXPECT_TRUE(std::equal(direct.image.depth.begin(), direct.image.depth.end(),
                           summed.image.depth.begin()));
    EXPECT_NE(direct.image.color.front(), glm::vec4(0.0f));  // the background is there
  }
}

TEST(Compositor, ProgressCanStopEarly) {
  RenderOptions opt;
  opt.passes = 10;
  opt.progress = [](std::uint32_t done, std::uint32_t) { return done < 3; };
  const RenderResult r = render(demo_scene({32, 32, 1}), opt);
  EXPECT_EQ(r.stats.passes, 3u);
}

TEST(Compositor, ObjectOutOfViewIsSkipped) {
  Scene s = opaque_scene();
  PointObject far;
  far.positions = Array<glm::vec3>{{1000, 0, 0}};
  s.add(make_object(far), std::make_shared<StochasticPointRenderer>(), "far");
  const RenderResult r = render(s);
  EXPECT_TRUE(decided(r.stats, "'far': nothing in view, skipped"));
}

TEST(Compositor, BadOptionsAndScenesAreErrors) {
  RenderOptions opt;
  opt.passes = 0;
  EXPECT_THROW(render(opaque_scene(), opt), Error);
  Scene s = opaque_scene();
  s.camera.width = 0;
  EXPECT_THROW(render(s), Error);
  Scene bad = opaque_scene();
  PointObject broken;
  broken.positions = Array<glm::vec3>{{0, 0, 0}};
  broken.sizes = Array<float>{1.0f, 2.0f};
  bad.add(make_object(broken), std::make_shared<StochasticPointRenderer>(), "broken");
  try {
    render(bad);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "nodes[1](broken): sizes has 2 entries, expected 0 or 1");
  }
}

TEST(Compositor, ChildrenInheritTheParentXform) {
  PointObject p;
  p.positions = Array<glm::vec3>{{0, 0, 0}};
  Scene s;
  Node& parent = s.add(nullptr, nullptr, "group");
  parent.xform = glm::translate(glm::mat4(1.0f), glm::vec3(0.5f, 0, 0));
  Node child;
  child.object = make_object(p);
  child.renderer = std::make_shared<StochasticPointRenderer>();
  parent.children.push_back(child);
  s.camera.projection = Projection::Orthographic;
  s.camera.eye = {0, 0, 5};
  s.camera.ortho_height = 2.0f;
  s.camera.width = s.camera.height = 20;
  const Image img = render(s).image;
  // x = 0.5 is column 15 (pixel centres at -1 + (i + 0.5) * 0.1).
  EXPECT_EQ(img.color[10 * 20 + 15].r, 1.0f);
}

// Determinism: the same scene gives the same bytes for any thread count and
// tile size.
TEST(Determinism, SameBytesForAnyThreadCountAndTileSize) {
  const Scene scene = demo_scene({160, 120, 3});
  RenderOptions base;
  base.passes = 6;
  base.threading.threads = 1;
  base.tile_size = 16;
  const auto reference = test::render_bytes(scene, base);
  for (int threads : {1, 2, 3, 8})
    for (int tile : {16, 7}) {
      RenderOptions o = base;
      o.threading.threads = threads;
      o.tile_size = tile;
      EXPECT_EQ(test::render_bytes(scene, o), reference) << threads << " threads, tile " << tile;
    }
}

TEST(Determinism, SeedChangesTheStochasticPart) {
  RenderOptions o;
  o.passes = 2;
  EXPECT_NE(test::render_bytes(demo_scene({96, 96, 1}), o),
            test::render_bytes(demo_scene({96, 96, 2}), o));
}

// Concurrency: two scenes rendered at once from two threads give the same bytes
// as each rendered alone.
TEST(Concurrency, TwoScenesAtOnceMatchEachAlone) {
  const Scene a = demo_scene({128, 96, 11});
  Scene b = demo_scene({96, 128, 12});
  b.background = {0.3f, 0.0f, 0.0f, 1.0f};
  RenderOptions o;
  o.passes = 4;
  const auto alone_a = test::render_bytes(a, o);
  const auto alone_b = test::render_bytes(b, o);
  std::vector<std::uint8_t> together_a, together_b;
  for (int round = 0; round < 3; ++round) {
    std::thread ta([&] { together_a = test::render_bytes(a, o); });
    std::thread tb([&] { together_b = test::render_bytes(b, o); });
    ta.join();
    tb.join();
    EXPECT_EQ(together_a, alone_a);
    EXPECT_EQ(together_b, alone_b);
  }
}

}  // namespace
}  // namespace tsubu

namespace tsubu {
namespace {

// A ball of 20k semi-transparent points: cheap passes, visible noise.
Scene noisy_scene() {
  PointObject p;
  const std::size_t n = 20000;
  p.positions = Array<glm::vec3>(n);
  p.colors = Array<glm::u8vec3>(n);
  for (std::size_t i = 0; i < n; ++i) {
    const glm::vec3 q(to_unit_float(mix64(3 * i)), to_unit_float(mix64(3 * i + 1)),
                      to_unit_float(mix64(3 * i + 2)));
    p.positions[i] = 2.0f * q - 1.0f;
    p.colors[i] = glm::u8vec3(q * 255.0f);
  }
  StochasticPointRenderer::Params params;
  params.opacity = 0.3f;
  Scene s;
  s.add(make_object(p), std::make_shared<StochasticPointRenderer>(params));
  s.camera = Camera::look_at_bounds(s.bounds(), {0.2f, 0.3f, 1.0f}, 48, 48);
  return s;
}

TEST(ProgressiveRefinement, StopsAtTargetPsnr) {
  RenderOptions o;
  o.passes = 4000;
  o.target_psnr_db = 30.0;
  const RenderResult r = render(noisy_scene(), o);
  EXPECT_LT(r.stats.passes, 4000u);
  EXPECT_GE(r.stats.estimated_psnr_db, 30.0);
  EXPECT_TRUE(std::any_of(
      r.stats.decisions.begin(), r.stats.decisions.end(),
      [](const std::string& d) { return d.find("reached the target") != std::string::npos; }));
}

TEST(ProgressiveRefinement, EstimateTracksTrueError) {
  // The variance estimate should predict the true error against a converged
  // reference to within a few dB.
  RenderOptions ref_opt;
  ref_opt.passes = 512;
  const Image reference = render(noisy_scene(), ref_opt).image;
  RenderOptions o;
  o.passes = 32;
  o.reference = &reference;
  const RenderResult r = render(noisy_scene(), o);
  EXPECT_NEAR(r.stats.estimated_psnr_db, r.stats.true_psnr_db, 3.0)
      << "estimated " << r.stats.estimated_psnr_db << " true " << r.stats.true_psnr_db;
}

TEST(ProgressiveRefinement, DeterministicSceneIsExactAfterOnePass) {
  RenderOptions o;
  o.passes = 10;
  o.target_psnr_db = 40.0;
  const RenderResult r = render(opaque_scene(), o);
  EXPECT_EQ(r.stats.passes, 1u);
  EXPECT_TRUE(std::isinf(r.stats.estimated_psnr_db));
  EXPECT_TRUE(std::isnan(r.stats.true_psnr_db));
}

TEST(ProgressiveRefinement, PsnrOfIdenticalImagesIsInfinite) {
  Image a(4, 4);
  EXPECT_TRUE(std::isinf(psnr_db(a, a)));
  Image b = a;
  b.color[0].r = 0.1f;
  EXPECT_NEAR(psnr_db(b, a), -10.0 * std::log10(0.01 / 48.0), 1e-4);
}

}  // namespace
}  // namespace tsubu
