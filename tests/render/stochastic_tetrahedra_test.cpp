// StochasticTetrahedraRenderer's shared walk (one walk per pixel for all
// passes): its fragments follow the transmittance, passes are independent,
// the memory bound falls back to walks per pass.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

#include "render/pre_integration.hpp"
#include "render/tet_packet.hpp"
#include "render/tet_pass_fragments.hpp"
#include "support/test_scenes.hpp"
#include "tet_test_meshes.hpp"
#include "tet_test_scenes.hpp"
#include "tsubu/filter/analytic_volumes.hpp"
#include "tsubu/filter/structured_to_tetrahedra.hpp"
#include "tsubu/render/stochastic_tetrahedra_renderer.hpp"

namespace tsubu {
namespace {

// Along one ray through the unit cube of tetrahedra with value a . p + b and
// extinction tau = k u / unit: the optical depth from the eye to t is
// S(t) = k / unit ((a . o + b)(t - t_in) + a . d (t^2 - t_in^2) / 2), so
// U = (1 - exp(-S(t))) / (1 - exp(-S(t_out))) of a fragment is uniform on
// [0, 1) and a fragment exists with probability 1 - exp(-S(t_out)).
TEST(StochasticTetrahedra, SharedWalkDepthsFollowTheTransmittance) {
  const float k = 2.0f, unit = 0.5f, b = 0.1f;
  const glm::vec3 a(0.3f, 0.2f, 0.4f);
  const auto volume = test::cube_of_tets(5, TetrahedraSplit::Five, a, b);
  StochasticTetrahedraRenderer::Params params;
  params.transfer_function = test::linear_extinction_tf(k);
  params.opacity_unit_distance = unit;
  Camera camera = Camera::look_at_bounds(Bounds{glm::vec3(0.0f), glm::vec3(1.0f)},
                                         glm::vec3(1.0f, -1.6f, 0.9f), 8, 8);
  const CameraFrame cam(camera);
  FrameContext fc;
  fc.camera = &cam;
  detail::TetVolumeCache cache;
  const detail::TetVolumeFrame f =
      detail::make_tet_volume_frame(Object(volume), fc, params, cache, "test");
  Ray world;
  glm::vec3 o, d;
  f.pixel_ray(4, 4, world, o, d);
  float t_in, t_out;
  ASSERT_TRUE(clip_ray_to_box(world, Bounds{glm::vec3(0.0f), glm::vec3(1.0f)}, t_in, t_out));
  const double u_o = glm::dot(glm::dvec3(a), glm::dvec3(world.origin)) + b,
               a_d = glm::dot(glm::dvec3(a), glm::dvec3(world.direction));
  auto optical_depth = [&](double t) {
    return k / unit * (u_o * (t - t_in) + 0.5 * a_d * (t * t - double(t_in) * t_in));
  };
  const double total = optical_depth(t_out), p_hit = -std::expm1(-total);
  ASSERT_GT(total, 0.5);
  ASSERT_LT(total, 3.0);  // some rays let the light through

  constexpr std::uint32_t kPasses = 64, kStreams = 400;
  std::vector<std::uint32_t> order(kPasses);
  std::vector<double> us;
  std::vector<double> first(kStreams, -1.0), second(kStreams, -1.0);  // passes 0 and 1
  for (std::uint32_t stream = 0; stream < kStreams; ++stream) {
    const RandomStream rng(7, 0, stream, 0);
    std::vector<int> seen(kPasses, 0);
    detail::sample_pass_fragments(f, rng, kPasses, o, d, order.data(),
                                  [&](std::uint32_t p, float t, float, std::uint32_t) {
                                    ASSERT_LT(p, kPasses);
                                    ++seen[p];
                                    const double u = -std::expm1(-optical_depth(t)) / p_hit;
                                    us.push_back(u);
                                    if (p == 0) first[stream] = u;
                                    if (p == 1) second[stream] = u;
                                  });
    for (int s : seen) ASSERT_LE(s, 1) << "a pass got two fragments";
  }
  const double n_all = double(kPasses) * kStreams;
  // The fraction of passes with a fragment: binomial, 5 sigma.
  const double hit = double(us.size()) / n_all;
  EXPECT_NEAR(hit, p_hit, 5.0 * std::sqrt(p_hit * (1.0 - p_hit) / n_all));
  // Kolmogorov-Smirnov against the uniform law (0.1% level: 1.95 / sqrt(n)).
  std::sort(us.begin(), us.end());
  double ks = 0.0;
  for (std::size_t i = 0; i < us.size(); ++i)
    ks = std::max({ks, std::abs(double(i + 1) / double(us.size()) - us[i]),
                   std::abs(us[i] - double(i) / double(us.size()))});
  EXPECT_LT(ks, 1.95 / std::sqrt(double(us.size()))) << "KS statistic";
  EXPECT_GT(ks, 0.0);
  // Passes are independent: pass 0's and pass 1's U are uncorrelated over streams.
  double sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0, n = 0;
  for (std::uint32_t s = 0; s < kStreams; ++s)
    if (first[s] >= 0.0 && second[s] >= 0.0) {
      sx += first[s], sy += second[s], sxx += first[s] * first[s];
      syy += second[s] * second[s], sxy += first[s] * second[s], n += 1;
    }
  ASSERT_GT(n, 50.0);
  const double r = (sxy / n - sx / n * sy / n) /
                   std::sqrt((sxx / n - sx / n * sx / n) * (syy / n - sy / n * sy / n));
  EXPECT_LT(std::abs(r), 4.0 / std::sqrt(n)) << "correlation of passes 0 and 1";
}

// The closed-form inverse of the optical depth: the depth from the segment's
// start to the returned fraction is the one asked for (the ML transfer
// function, with zero-opacity plateaus, and values beyond [0, 1]).
TEST(PreIntegration, FractionAtDepthInvertsTheOpticalDepth) {
  const TransferFunction tf(
      {{0.0f, {0.0f, 0.0f, 0.6f}}, {1.0f, {1.0f, 0.1f, 0.0f}}},
      {{0.0f, 0.0f}, {0.4f, 0.0f}, {0.5f, 0.08f}, {0.6f, 0.0f}, {0.8f, 0.0f}, {1.0f, 0.5f}});
  const detail::PreIntegration table(tf, 0.01f, 0.02f);
  int checked = 0;
  double worst = 0.0;
  for (std::uint32_t i = 0; i < 4000; ++i) {
    const RandomStream rng(11, 0, i, 0);
    const float u0 = 1.4f * rng.uniform(0, 0) - 0.2f, u1 = 1.4f * rng.uniform(0, 1) - 0.2f;
    const float len = 0.001f + 0.05f * rng.uniform(0, 2);
    const float total = table.mean_extinction(u0, u1) * len;
    if (!(total > 1e-3f) || std::abs(u1 - u0) < 0.01f) continue;
    const float depth = total * rng.uniform(0, 3);
    const float x = table.fraction_at_depth(u0, u1, len, depth);
    ASSERT_GE(x, 0.0f);
    ASSERT_LE(x, 1.0f);
    const float reached = x > 0.0f ? table.mean_extinction(u0, u0 + x * (u1 - u0)) * x * len : 0.0f;
    worst = std::max(worst, double(std::abs(reached - depth)) / double(total));
    ++checked;
  }
  EXPECT_GT(checked, 1000);
  EXPECT_LT(worst, 2e-3) << "largest error relative to the segment's optical depth";
}

// The sweep's zero-run test and its ends derived late give the table's own
// mean extinction, bit for bit, along chains of joined segments whose values
// fall on plateaus, at and next to the table's interval boundaries (where the
// run bounds were found by bisection), beyond [0, 1], infinite and NaN.
// The colour table's bilinear blend in one SSE register against glm's
// scalar vec4 arithmetic, bit for bit, for random rows and weights
// (including the ends 0 and 1 and rows with zeros, negative and large values).
TEST(PreIntegration, ColourBlendMatchesTheScalarForm) {
  int compared = 0;
  for (std::uint32_t k = 0; k < 20000; ++k) {
    const RandomStream rng(5, 0, k, 0);
    glm::vec4 a[2], b[2];
    for (int r = 0; r < 2; ++r)
      for (int c = 0; c < 4; ++c) {
        const float scale = k % 3 == 0 ? 1.0f : k % 3 == 1 ? 1e6f : 1e-6f;
        a[r][c] = scale * (2.0f * rng.uniform(std::uint64_t(r * 4 + c), 0) - 1.0f);
        b[r][c] = k % 7 == 0 ? 0.0f : scale * rng.uniform(std::uint64_t(r * 4 + c), 1);
      }
    const float x = k % 11 == 0 ? 0.0f : k % 11 == 1 ? 1.0f : rng.uniform(9, 0);
    const float y = k % 13 == 0 ? 1.0f : rng.uniform(9, 1);
    const glm::vec4 got = detail::PreIntegration::blend(a, b, x, y);
    const glm::vec4 want = detail::PreIntegration::blend_scalar(a, b, x, y);
    for (int c = 0; c < 4; ++c)
      ASSERT_EQ(std::bit_cast<std::uint32_t>(got[c]), std::bit_cast<std::uint32_t>(want[c]))
          << "case " << k << " channel " << c;
    ++compared;
  }
  EXPECT_EQ(compared, 20000);
}

TEST(PreIntegration, SweepGivesTheTablesMeanExtinction) {
  const TransferFunction tf(
      {{0.0f, {0.0f, 0.0f, 0.6f}}, {1.0f, {1.0f, 0.1f, 0.0f}}},
      {{0.0f, 0.0f}, {0.4f, 0.0f}, {0.5f, 0.08f}, {0.6f, 0.0f}, {0.8f, 0.0f}, {1.0f, 0.5f}});
  const detail::PreIntegration table(tf, 0.01f, 0.02f);
  const int n = int(tf.opacity_table().size());
  std::vector<float> values = {0.0f, -0.0f, 1.0f, -0.3f, 1.7f, INFINITY, -INFINITY, NAN};
  for (int k = 0; k < n; ++k) {
    const float node = float(k) / float(n - 1);
    values.push_back(node);
    values.push_back(std::nextafter(node, -1.0f));
    values.push_back(std::nextafter(node, 2.0f));
  }
  int empty = 0, nonempty = 0;
  for (std::uint32_t ray = 0; ray < 400; ++ray) {
    const RandomStream rng(12, 0, ray, 0);
    detail::PreIntegration::Sweep sweep(table);
    float u = values[std::size_t(rng.uniform(0, 0) * float(values.size())) % values.size()];
    for (std::uint32_t s = 0; s < 60; ++s) {
      const float r = rng.uniform(1, s), q = rng.uniform(2, s);
      float next;
      if (r < 0.5f)  // a small step (most of a walk's)
        next = u + 0.02f * (q - 0.5f);
      else if (r < 0.9f)
        next = values[std::size_t(q * float(values.size())) % values.size()];
      else
        next = 1.4f * q - 0.2f;
      if (!std::isfinite(next) && std::isfinite(u) && r < 0.5f) next = 0.5f;
      // Now and then a segment that does not join the last (a new start).
      const float u0 = rng.uniform(3, s) < 0.05f ? 1.4f * rng.uniform(4, s) - 0.2f : u;
      const float want = table.mean_extinction(u0, next);
      const float got = sweep.mean_extinction(u0, next);
      ASSERT_EQ(std::bit_cast<std::uint32_t>(got), std::bit_cast<std::uint32_t>(want))
          << "u0 " << u0 << " u1 " << next;
      (want > 0.0f ? nonempty : empty) += 1;
      u = next;
    }
  }
  EXPECT_GT(empty, 1000);
  EXPECT_GT(nonempty, 1000);
}

double rms_against(const Image& img, const Image& ref) {
  double se = 0.0;
  for (std::size_t i = 0; i < img.color.size(); ++i) {
    const glm::vec4 e = img.color[i] - ref.color[i];
    se += double(glm::dot(e, e));
  }
  return std::sqrt(se / double(img.color.size()));
}

// A memory bound that holds 3 of 8 passes: passes 0-2 come from the shared
// walk, 3-7 walk alone. The image differs from both pure modes, is
// deterministic across threads and tiles, and is as close to the exact image
// as either.
TEST(StochasticTetrahedra, SharedWalkMemoryBoundFallsBackToWalksPerPass) {
  const TransferFunction tf = test::linear_extinction_tf(0.6f, false);
  const auto mesh = test::cube_of_tets(5, TetrahedraSplit::Five, {0.5f, 0.3f, 0.2f}, 0.0f);
  constexpr int kSize = 24;
  const Image ref = render(test::volume_scene(mesh, test::exact(tf, 0.3f), kSize)).image;
  auto scene = [&](bool share, std::size_t bytes) {
    StochasticTetrahedraRenderer::Params p;
    p.transfer_function = tf;
    p.opacity_unit_distance = 0.3f;
    p.share_walk = share;
    p.shared_walk_bytes = bytes;
    return test::volume_scene(mesh, std::make_shared<StochasticTetrahedraRenderer>(p), kSize);
  };
  RenderOptions o;
  o.mode = RenderMode::Stochastic;  // the renderers' own passes, not exact fusion
  o.passes = 8;
  const std::size_t per_pass = std::size_t(kSize) * kSize * detail::pass_fragment_bytes(false);
  const Scene mixed = scene(true, 3 * per_pass + 1);
  const auto bytes_mixed = test::render_bytes(mixed, o);
  EXPECT_NE(bytes_mixed, test::render_bytes(scene(true, 8 * per_pass), o));
  EXPECT_NE(bytes_mixed, test::render_bytes(scene(false, 0), o));
  RenderOptions o2 = o;
  o2.threading.threads = 2, o2.tile_size = 5;
  EXPECT_EQ(bytes_mixed, test::render_bytes(mixed, o2));
  // The shared parameters alone keep the defaults of the shared walk.
  TetrahedraParams shared_only;
  shared_only.transfer_function = tf;
  EXPECT_TRUE(StochasticTetrahedraRenderer(shared_only).params().share_walk);
  const double e_mixed = rms_against(render(mixed, o).image, ref),
               e_alone = rms_against(render(scene(false, 0), o).image, ref);
  EXPECT_LT(e_mixed, 1.5 * e_alone);
  EXPECT_GT(e_mixed, 0.0);
}

#if defined(__x86_64__)
// Each pass walked alone: the eight-lane walk's whole segments with
// extinction decided in its batch (the random number first, rejected by a
// bound of the optical depth before the mean extinction), against the
// four-lane SSE2 walk, which gives each segment to the one-lane path: the
// same bytes, on a field with zero-extinction runs, opaque enough that most
// rays stop.
TEST(StochasticTetrahedra, BatchAcceptanceGivesTheOneLanePathsImage) {
  if (!detail::tet_lanes_avx2()) GTEST_SKIP() << "the CPU has no AVX2";
  StochasticTetrahedraRenderer::Params p;
  p.transfer_function = TransferFunction(
      {{0.0f, {0.2f, 0.1f, 0.9f}}, {0.6f, {0.9f, 0.8f, 0.1f}}, {1.0f, {1.0f, 0.0f, 0.2f}}},
      {{0.0f, 0.0f}, {0.3f, 0.0f}, {0.45f, 0.3f}, {0.55f, 0.0f}, {0.75f, 0.0f}, {1.0f, 0.6f}});
  p.opacity_unit_distance = 0.05f;
  p.share_walk = false;
  Scene s = test::volume_scene(structured_to_tetrahedra(marschner_lobb(20)),
                               std::make_shared<StochasticTetrahedraRenderer>(p), 96);
  s.seed = 9;
  RenderOptions o;
  o.mode = RenderMode::Stochastic;  // the renderer's own passes, not exact fusion
  o.passes = 3;
  const Image lanes = render(s, o).image;
  detail::set_tet_lanes_avx2(false);
  const Image one_lane = render(s, o).image;
  detail::set_tet_lanes_avx2(true);
  // The colours' bytes, and the depths'.
  ASSERT_EQ(lanes.color.size(), one_lane.color.size());
  EXPECT_EQ(std::memcmp(lanes.color.data(), one_lane.color.data(),
                        lanes.color.size() * sizeof(glm::vec4)),
            0);
  ASSERT_EQ(lanes.depth.size(), one_lane.depth.size());
  EXPECT_EQ(
      std::memcmp(lanes.depth.data(), one_lane.depth.data(), lanes.depth.size() * sizeof(float)),
      0);
  EXPECT_GT(std::count_if(one_lane.color.begin(), one_lane.color.end(),
                          [](const glm::vec4& c) { return c.a > 0.0f; }),
            3000);
}
#endif

}  // namespace
}  // namespace tsubu
