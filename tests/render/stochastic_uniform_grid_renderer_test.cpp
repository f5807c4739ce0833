// StochasticUniformGridRenderer: one opaque fragment per pass whose mean over
// passes converges to RayCastingRenderer's exact image.
#include "tsubu/render/stochastic_uniform_grid_renderer.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "render/volume_test_util.hpp"
#include "support/test_scenes.hpp"
#include "tsubu/filter/analytic_volumes.hpp"

namespace tsubu {
namespace {

VolumeRenderParams ml_params() {
  VolumeRenderParams p;
  p.step_voxels = 1.0f;
  p.termination_alpha = 1.0f;  // the expectation has no termination
  p.transfer_function = TransferFunction::preset(ColorMapPreset::Viridis);
  p.transfer_function.set_opacities({{0.0f, 0.0f}, {0.3f, 0.0f}, {0.5f, 0.15f}, {1.0f, 0.3f}});
  return p;
}

Scene ml_scene(std::shared_ptr<const Renderer> r, int px = 48) {
  const auto v = marschner_lobb(20);
  Camera cam = Camera::look_at_bounds(v.bounds(), {1.0f, -1.6f, 0.9f}, px, px);
  cam.up = {0, 0, 1};
  return test::volume_scene(v, std::move(r), cam);
}

double rms_difference(const Image& a, const Image& b) {
  double s = 0.0;
  for (std::size_t i = 0; i < a.color.size(); ++i)
    for (int c = 0; c < 4; ++c) {
      const double d = double(a.color[i][c]) - double(b.color[i][c]);
      s += d * d;
    }
  return std::sqrt(s / double(4 * a.color.size()));
}

TEST(StochasticUniformGridRenderer, OnePassIsOpaqueFragments) {
  const Scene s = ml_scene(std::make_shared<StochasticUniformGridRenderer>(ml_params()));
  const RenderResult r = test::render_once(s, 1);
  int hits = 0;
  for (const auto& c : r.image.color) {
    EXPECT_TRUE(c.a == 0.0f || c.a == 1.0f) << c.a;
    hits += c.a == 1.0f;
  }
  EXPECT_GT(hits, 100);
  EXPECT_EQ(test::render_once(s, 8).stats.passes, 8u);  // stochastic: every pass runs
}

// The mean of n passes has error ∝ 1/√n against the exact image: the slope of
// log(rms error) over log(n) for n = 4 .. 256 must be about -1/2.
TEST(StochasticUniformGridRenderer, MeanConvergesToExactAsInverseSqrtPasses) {
  const Image exact =
      test::render_once(ml_scene(std::make_shared<RayCastingRenderer>(ml_params()))).image;
  const Scene st = ml_scene(std::make_shared<StochasticUniformGridRenderer>(ml_params()));
  std::vector<double> lx, ly;
  Image last;
  for (std::uint32_t n = 4; n <= 256; n *= 2) {
    last = test::render_once(st, n, 2).image;
    const double e = rms_difference(last, exact);
    lx.push_back(std::log(double(n)));
    ly.push_back(std::log(e));
  }
  // Least-squares slope.
  const double m = double(lx.size());
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < lx.size(); ++i) {
    sx += lx[i];
    sy += ly[i];
    sxx += lx[i] * lx[i];
    sxy += lx[i] * ly[i];
  }
  const double slope = (m * sxy - sx * sy) / (m * sxx - sx * sx);
  RecordProperty("slope", std::to_string(slope));
  EXPECT_NEAR(slope, -0.5, 0.15) << "rms at 4 passes " << std::exp(ly.front()) << ", at 256 "
                                 << std::exp(ly.back());
  // No bias: 64 times the passes give an eighth of the error (noise alone),
  // and the image's mean opacity agrees to well under 1%.
  EXPECT_LT(std::exp(ly.back()), 1.3 * std::exp(ly.front()) / 8.0);
  double ea = 0.0, sa = 0.0;
  for (std::size_t i = 0; i < exact.color.size(); ++i) {
    ea += exact.color[i].a;
    sa += last.color[i].a;
  }
  EXPECT_GT(ea, 100.0);
  EXPECT_NEAR(sa / ea, 1.0, 0.01);
}

TEST(StochasticUniformGridRenderer, SeedChangesNoiseNotMean) {
  Scene a = ml_scene(std::make_shared<StochasticUniformGridRenderer>(ml_params()), 24);
  Scene b = a;
  b.seed = a.seed + 1;
  const Image ia = test::render_once(a, 4).image, ib = test::render_once(b, 4).image;
  EXPECT_NE(ia.to_rgba8(), ib.to_rgba8());
  EXPECT_EQ(ia.to_rgba8(), test::render_once(a, 4).image.to_rgba8());
}

// With several passes one march per pixel answers every pass (share_march);
// its fragments must be those of marching each pass alone, shaded or not, for
// any thread count, and a memory-bound fallback changes nothing.
TEST(StochasticUniformGridRenderer, SharedMarchDrawsWhatEveryPassMarchingDraws) {
  for (bool shaded : {false, true}) {
    VolumeRenderParams p = ml_params();
    p.termination_alpha = 0.99f;
    if (shaded) p.shading.model = ShadingModel::BlinnPhong;
    VolumeRenderParams alone = p;
    alone.share_march = false;
    Scene a = ml_scene(std::make_shared<StochasticUniformGridRenderer>(p), 32);
    Scene b = ml_scene(std::make_shared<StochasticUniformGridRenderer>(alone), 32);
    a.lights.push_back(Light{});
    b.lights.push_back(Light{});
    RenderOptions o;
    o.passes = 12;
    const auto ref = test::render_bytes(b, o);
    for (int threads : {1, 2}) {
      o.threading.threads = threads;
      EXPECT_EQ(test::render_bytes(a, o), ref) << "shaded " << shaded << ", threads " << threads;
    }
  }
}

// Pass p's fragment does not depend on how many passes the frame has: the
// first pass of a 9-pass frame (shared march) is the 1-pass image.
TEST(StochasticUniformGridRenderer, FirstPassIsTheSameForAnyPassCount) {
  const Scene s = ml_scene(std::make_shared<StochasticUniformGridRenderer>(ml_params()), 32);
  RenderOptions o;
  o.mode = RenderMode::Stochastic;  // the renderers' own passes, not exact fusion
  o.passes = 9;
  Image first;
  o.preview = [&](const Image& im, std::uint32_t pass) {
    if (pass == 1) first = im;
    return true;
  };
  render(s, o);
  EXPECT_EQ(first.to_rgba8(), test::render_once(s, 1).image.to_rgba8());

  // A drawable whose passes share a march for 4 passes and asked for pass 6
  // marches it (the same fragments as a drawable drawn pass by pass), never
  // reads past its store.
  const auto v = marschner_lobb(20);
  const CameraFrame cam(s.camera);
  FrameContext f;
  f.camera = &cam;
  f.seed = s.seed;
  f.pass_count = 4;
  const StochasticUniformGridRenderer r(ml_params());
  const auto shared = r.prepare(Object(v), f);
  shared->begin_passes(4, f.threading);
  f.pass_count = 1;
  const auto alone = r.prepare(Object(v), f);
  PassBuffer a(32, 32), b(32, 32);
  const TileContext ctx{Tile{0, 0, 32, 32}, 6};
  shared->render_tile(ctx, a);
  alone->render_tile(ctx, b);
  EXPECT_EQ(a.color, b.color);
  EXPECT_EQ(a.depth, b.depth);
}

}  // namespace
}  // namespace tsubu
