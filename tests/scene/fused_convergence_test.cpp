// The three compositing modes converge to one image (docs/fused.md): the
// stochastic mean to the exact image as 1/sqrt(n), the hybrid mean to the
// stochastic one with particles; the exact mode of one object is that
// object's own exact renderer; exact and hybrid are the same bytes for any
// thread count and tile size.
#include <cmath>
#include <map>
#include <vector>

#include <gtest/gtest.h>

#include "scene/fused_test_scene.hpp"
#include "support/test_scenes.hpp"
#include "tsubu/scene/stochastic_rendering_compositor.hpp"

namespace tsubu {
namespace {

using test::fused_scene;
using test::FusedSceneOptions;

double max_abs(const Image& a, const Image& b) {
  double m = 0.0;
  for (std::size_t i = 0; i < a.color.size(); ++i)
    for (int c = 0; c < 4; ++c)
      m = std::max(m, std::abs(double(a.color[i][c]) - double(b.color[i][c])));
  return m;
}
double est_mse(const RenderStats& s) {
  return std::pow(10.0, -s.estimated_psnr_db / 10.0);
}

RenderOptions with_mode(RenderMode m, std::uint32_t passes = 1) {
  RenderOptions o;
  o.mode = m;
  o.passes = passes;
  return o;
}

TEST(FusedConvergence, StochasticMeanConvergesToExactAsInverseSqrtN) {
  const Scene s = fused_scene();
  const Image exact = render(s, with_mode(RenderMode::Exact)).image;
  std::map<std::uint32_t, double> rms;
  RenderOptions o = with_mode(RenderMode::Stochastic, 256);
  o.preview = [&](const Image& img, std::uint32_t n) {
    if (n == 4 || n == 16 || n == 64 || n == 256) rms[n] = std::sqrt(mse_rgb(img, exact));
    return true;
  };
  const RenderResult r = render(s, o);
  ASSERT_EQ(rms.size(), 4u);
  // Least-squares slope of log rms against log n.
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (auto [n, e] : rms) {
    const double x = std::log(double(n)), y = std::log(e);
    sx += x, sy += y, sxx += x * x, sxy += x * y;
  }
  const double slope = (4 * sxy - sx * sy) / (4 * sxx - sx * sx);
  EXPECT_GT(slope, -0.6) << rms[4] << " " << rms[256];
  EXPECT_LT(slope, -0.4) << rms[4] << " " << rms[256];
  // No bias: the error left after 256 passes is the noise the variance predicts.
  EXPECT_LT(rms[256] * rms[256], 1.5 * est_mse(r.stats));
  EXPECT_GT(rms[4], 0.0);
}

TEST(FusedConvergence, HybridAndStochasticConvergeToTheSameImage) {
  FusedSceneOptions o;
  o.particles = true;
  Scene s = fused_scene(o);
  s.seed = 1;
  const RenderResult ref = render(s, with_mode(RenderMode::Hybrid, 512));
  s.seed = 2;
  const RenderResult st = render(s, with_mode(RenderMode::Stochastic, 256));
  s.seed = 3;
  const RenderResult hy = render(s, with_mode(RenderMode::Hybrid, 32));
  const double ref_mse = est_mse(ref.stats);
  // Unbiased: the squared difference of two independent means is their
  // noise (the sum of their variances), not more.
  EXPECT_LT(mse_rgb(st.image, ref.image), 1.5 * (est_mse(st.stats) + ref_mse));
  EXPECT_LT(mse_rgb(hy.image, ref.image), 1.5 * (est_mse(hy.stats) + ref_mse));
  // The noise of hybrid comes from the particles alone: 32 hybrid passes are
  // less noisy than 256 stochastic ones here.
  EXPECT_LT(est_mse(hy.stats), est_mse(st.stats));
}

TEST(FusedConvergence, HybridWithoutParticlesIsExact) {
  const Scene s = fused_scene();
  const Image exact = render(s, with_mode(RenderMode::Exact)).image;
  const RenderResult h = render(s, with_mode(RenderMode::Hybrid, 8));
  EXPECT_EQ(h.stats.passes, 1u);
  EXPECT_EQ(h.image.to_rgba8(), exact.to_rgba8());
}

TEST(FusedConvergence, ExactRenderersAndStochasticOnesAgreeExactly) {
  // The exact renderers' objects composited exactly differ from the
  // stochastic ones' only by the tetrahedra's pre-integrated colour.
  FusedSceneOptions o;
  const Image a = render(fused_scene(o), with_mode(RenderMode::Exact)).image;
  o.stochastic = false;
  const Image b = render(fused_scene(o), with_mode(RenderMode::Exact)).image;
  EXPECT_GT(psnr_db(a, b), 40.0);
}

// One object alone in exact mode is its own exact renderer's image.
TEST(FusedConvergence, ExactModeOfOneObjectIsItsExactRenderer) {
  FusedSceneOptions o;
  o.stochastic = false;
  const Scene full = fused_scene(o);
  for (std::size_t k = 0; k < full.nodes.size(); ++k) {
    Scene s = full;
    s.nodes = {full.nodes[k]};
    RenderOptions classic = with_mode(RenderMode::Stochastic);
    const Image own = render(s, classic).image;
    RenderOptions exact = with_mode(RenderMode::Exact);
    exact.termination_alpha = 0.99f;  // the grid's and mesh's own default
    const Image fused = render(s, exact).image;
    EXPECT_LT(max_abs(own, fused), 1e-4) << full.nodes[k].name;
  }
}

TEST(FusedConvergence, SameBytesForAnyThreadsAndTiles) {
  FusedSceneOptions o;
  o.particles = true;
  const Scene s = fused_scene(o);
  for (RenderMode m : {RenderMode::Exact, RenderMode::Hybrid}) {
    const Scene& scene = m == RenderMode::Exact ? fused_scene() : s;
    std::vector<std::uint8_t> first;
    for (int threads : {1, 2, 3})
      for (int tile : {8, 16}) {
        RenderOptions r = with_mode(m, 4);
        r.threading.threads = threads;
        r.tile_size = tile;
        const auto bytes = test::render_bytes(scene, r);
        if (first.empty())
          first = bytes;
        else
          EXPECT_EQ(bytes, first) << to_string(m) << " threads " << threads << " tile " << tile;
      }
  }
}

}  // namespace
}  // namespace tsubu

namespace tsubu {
namespace {

// C = C_front + T_front * C_fragment: an opaque point in front of every
// object is its own colour; behind all of them it shows through by the
// exact transmittance. Opaque points in one set are deterministic, so hybrid
// runs one pass.
TEST(FusedConvergence, HybridParticleInFrontAndBehind) {
  Scene s = fused_scene();
  s.background = glm::vec4(0.0f);  // the image is then C and 1 - T themselves
  const Image exact = render(s, with_mode(RenderMode::Exact)).image;
  const glm::vec3 toward = glm::normalize(s.camera.eye - s.camera.center);
  const CameraFrame cam(s.camera);
  for (float along : {1.2f, -1.2f}) {
    Scene h = s;
    PointObject p;
    const glm::vec3 pos = s.camera.center + along * toward;
    p.positions = Array<glm::vec3>{pos};
    p.color = {0, 255, 0};
    StochasticPointRenderer::Params sp;
    sp.point_size_px = 3.0f;
    sp.shading = Shading{ShadingModel::None};
    h.add(make_object(p), std::make_shared<StochasticPointRenderer>(sp), "point");
    const RenderResult r = render(h, with_mode(RenderMode::Auto, 8));
    ASSERT_EQ(r.stats.mode, RenderMode::Hybrid);
    EXPECT_EQ(r.stats.passes, 1u);
    const glm::vec3 px = cam.project(pos);
    const std::size_t i =
        std::size_t(int(px.y)) * std::size_t(s.camera.width) + std::size_t(int(px.x));
    const glm::vec4 e = exact.color[i], got = r.image.color[i];
    const glm::vec4 want =
        along > 0.0f ? glm::vec4(0, 1, 0, 1) : e + (1.0f - e.a) * glm::vec4(0, 1, 0, 1);
    ASSERT_GT(e.a, 0.2f);  // there is matter on that pixel's ray
    for (int c = 0; c < 4; ++c) EXPECT_NEAR(got[c], want[c], 1e-5f) << along << " channel " << c;
  }
}

}  // namespace
}  // namespace tsubu
