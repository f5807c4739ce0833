// The SIMD march (lib/render/volume_simd_march.hpp) gives the scalar march's
// bytes: each case renders with the SIMD path forced off and on and compares
// colour and depth exactly. Skipped on a CPU without AVX2 (the scalar path is
// then the only one, and the goldens check it).
#include <cmath>
#include <cstring>
#include <limits>

#include <gtest/gtest.h>

#include "render/volume_simd.hpp"
#include "render/volume_test_util.hpp"
#include "tsubu/filter/analytic_volumes.hpp"

namespace tsubu {
namespace {

using test::make_volume;

// Restores the default (SIMD on where available) when a test ends.
struct SimdDefault {
  ~SimdDefault() { detail::set_volume_simd(true); }
};

TransferFunction peer_tf() {
  return TransferFunction(
      {{0.0f, {0.0f, 0.0f, 0.6f}}, {0.5f, {0.1f, 0.9f, 0.2f}}, {1.0f, {1.0f, 0.1f, 0.0f}}},
      {{0.0f, 0.0f}, {0.4f, 0.0f}, {0.5f, 0.3f}, {0.6f, 0.0f}, {0.8f, 0.0f}, {1.0f, 0.9f}});
}

VolumeRenderParams params(float step, bool shaded, bool skip = true, float term = 0.99f) {
  VolumeRenderParams p;
  p.transfer_function = peer_tf();
  p.step_voxels = step;
  p.empty_space_skipping = skip;
  p.macro_cell_voxels = 4;
  p.termination_alpha = term;
  if (shaded) {
    p.shading.model = ShadingModel::BlinnPhong;
    p.shading.specular = 0.4f;
  }
  return p;
}

// Shaded cases run with both gradients (VolumeGradient).
constexpr VolumeGradient kGradients[] = {VolumeGradient::SampleDifferences,
                                         VolumeGradient::NodeDifferences};
VolumeRenderParams with_gradient(VolumeRenderParams p, VolumeGradient g) {
  p.gradient = g;
  return p;
}

Scene scene_of(const StructuredVolumeObject& v, const VolumeRenderParams& p, const Camera& cam,
               const glm::mat4& xform = glm::mat4(1.0f)) {
  Scene s = test::volume_scene(v, std::make_shared<RayCastingRenderer>(p), cam);
  s.nodes.back().xform = xform;
  Light head;
  head.direction = glm::normalize(cam.center - cam.eye);
  Light point;
  point.type = LightType::Point;
  point.position = cam.eye + glm::vec3(3, 1, 2);
  s.lights = {head, point};
  return s;
}

Camera oblique(const Bounds& box, int px) {
  Camera c = Camera::look_at_bounds(box, {1.0f, -1.6f, 0.9f}, px, px, 30.0f);
  c.up = {0, 0, 1};
  return c;
}

// Renders `s` scalar and SIMD; expects the same bytes and a visible image.
void expect_same_bytes(const Scene& s, int threads = 1, int tile = 16) {
  if (!detail::volume_simd_available()) GTEST_SKIP() << "no AVX2: the scalar march only";
  SimdDefault restore;
  detail::set_volume_simd(false);
  ASSERT_FALSE(detail::volume_simd_enabled());
  const Image a = test::render_once(s, 1, threads, tile).image;
  detail::set_volume_simd(true);
  ASSERT_TRUE(detail::volume_simd_enabled());
  const Image b = test::render_once(s, 1, threads, tile).image;
  ASSERT_EQ(a.color.size(), b.color.size());
  double sum = 0.0;
  std::size_t diff = 0;
  for (std::size_t i = 0; i < a.color.size(); ++i) {
    sum += a.color[i].a;
    if (std::memcmp(&a.color[i], &b.color[i], sizeof(glm::vec4)) != 0 ||
        std::memcmp(&a.depth[i], &b.depth[i], sizeof(float)) != 0)
      ++diff;
  }
  EXPECT_EQ(diff, 0u) << "pixels differing between the scalar and the SIMD march";
  EXPECT_GT(sum, 0.0) << "nothing drawn: the comparison would prove nothing";
}

TEST(VolumeSimd, MarschnerLobbUnshadedAndShaded) {
  const StructuredVolumeObject v = marschner_lobb(33);
  for (bool shaded : {false, true})
    for (float step : {1.0f, 0.37f})
      for (VolumeGradient g : kGradients) {
        if (!shaded && g != kGradients[0]) continue;
        SCOPED_TRACE(testing::Message()
                     << "shaded " << shaded << " step " << step << " gradient " << int(g));
        expect_same_bytes(
            scene_of(v, with_gradient(params(step, shaded), g), oblique(v.bounds(), 48)));
      }
}

TEST(VolumeSimd, EveryShadingModel) {
  const StructuredVolumeObject v = marschner_lobb(24);
  for (ShadingModel m : {ShadingModel::Lambert, ShadingModel::Phong, ShadingModel::BlinnPhong})
    for (bool two_sided : {true, false})
      for (VolumeGradient g : kGradients) {
        SCOPED_TRACE(testing::Message()
                     << "model " << int(m) << " two-sided " << two_sided << " gradient " << int(g));
        VolumeRenderParams p = with_gradient(params(0.6f, true), g);
        p.shading.model = m;
        p.shading.two_sided = two_sided;
        p.shading.shininess = m == ShadingModel::Phong ? 7.5f : 20.0f;
        expect_same_bytes(scene_of(v, p, oblique(v.bounds(), 32)));
      }
}

// The specular power by squaring (integer shininess up to 128) and by
// std::pow (a fraction, or above 128), with the headlight alone (its
// direction computed once per round, no world position) and with the point
// light as well.
TEST(VolumeSimd, ShininessAndADirectionalLightAlone) {
  const StructuredVolumeObject v = marschner_lobb(24);
  for (float shininess : {0.0f, 1.0f, 2.0f, 7.0f, 20.0f, 128.0f, 129.0f, 7.5f})
    for (bool headlight_only : {true, false})
      for (VolumeGradient g : kGradients) {
        SCOPED_TRACE(testing::Message() << "shininess " << shininess << " headlight only "
                                        << headlight_only << " gradient " << int(g));
        VolumeRenderParams p = with_gradient(params(0.6f, true), g);
        p.shading.shininess = shininess;
        p.shading.specular = 0.8f;
        Scene s = scene_of(v, p, oblique(v.bounds(), 32));
        if (headlight_only) s.lights.resize(1);
        expect_same_bytes(s);
      }
}

// With node gradients the hits are queued and shaded 8 at a time, w c added
// to each ray in sample order when the queue flushes: many hits per ray (a
// dense opacity, with and without termination), rays ending at different
// depths, and a point light alone inside the volume's box (its direction
// differs per sample, so each queued sample must keep its own ray and
// position).
TEST(VolumeSimd, QueuedHitsWithAPointLightAlone) {
  const StructuredVolumeObject v = marschner_lobb(24);
  const Bounds box = v.bounds();
  for (float term : {1.0f, 0.9f}) {
    SCOPED_TRACE(testing::Message() << "termination " << term);
    VolumeRenderParams p =
        with_gradient(params(0.45f, true, true, term), VolumeGradient::NodeDifferences);
    p.transfer_function = TransferFunction({{0.0f, {0.2f, 0.3f, 0.9f}}, {1.0f, {0.9f, 0.6f, 0.1f}}},
                                           {{0.0f, 0.04f}, {1.0f, 0.3f}});
    p.shading.shininess = 9.0f;
    Scene s = scene_of(v, p, oblique(box, 40));
    Light point;
    point.type = LightType::Point;
    point.position = box.center() + glm::vec3(0.3f, -0.2f, 0.1f) * box.extent();
    s.lights = {point};
    expect_same_bytes(s);
    expect_same_bytes(s, 2, 8);
  }
}

// The unshaded march takes two consecutive samples of each lane's ray per
// round (march_exact_simd_pairs): the second only where the first was not
// skipped and did not end the ray; a skip at either jumps past that sample's
// macro-cell; either can be the partial last step. Small macro-cells (many
// jumps from the second sample), steps with odd and even sample counts, and
// terminations low enough that the first sample of a round often ends its ray.
TEST(VolumeSimd, TwoSamplesPerRoundUnshaded) {
  const StructuredVolumeObject v = marschner_lobb(26);
  for (int brick : {2, 8})
    for (float step : {0.5f, 0.93f, 1.7f})
      for (float term : {1.0f, 0.6f, 0.25f}) {
        SCOPED_TRACE(testing::Message()
                     << "brick " << brick << " step " << step << " term " << term);
        VolumeRenderParams p = params(step, false, true, term);
        p.macro_cell_voxels = brick;
        p.transfer_function =
            TransferFunction({{0.0f, {0.2f, 0.3f, 0.9f}}, {1.0f, {0.9f, 0.6f, 0.1f}}},
                             {{0.0f, 0.0f}, {0.55f, 0.0f}, {0.6f, 0.7f}, {1.0f, 0.95f}});
        expect_same_bytes(scene_of(v, p, oblique(v.bounds(), 36)));
      }
}

TEST(VolumeSimd, NoSkippingNoTerminationAndThreads) {
  const StructuredVolumeObject v = marschner_lobb(24);
  expect_same_bytes(scene_of(v, params(0.8f, false, false, 1.0f), oblique(v.bounds(), 40)));
  for (VolumeGradient g : kGradients)
    expect_same_bytes(
        scene_of(v, with_gradient(params(0.5f, true, true, 0.9f), g), oblique(v.bounds(), 40)), 2,
        7);
}

TEST(VolumeSimd, IntegerAndDoubleValues) {
  const auto fn = [](int i, int j, int k) {
    return 100.0 + 80.0 * std::sin(0.5 * i) * std::cos(0.4 * j) + 10.0 * std::sin(0.7 * k);
  };
  const glm::uvec3 d(17, 13, 21);
  for (bool shaded : {false, true})
    for (VolumeGradient g : kGradients) {
      if (!shaded && g != kGradients[0]) continue;
      const VolumeRenderParams p = with_gradient(params(0.6f, shaded), g);
      const Camera c = oblique({{0, 0, 0}, {16, 12, 20}}, 32);
      expect_same_bytes(scene_of(make_volume<std::uint8_t>(d, fn), p, c));
      expect_same_bytes(scene_of(make_volume<std::int16_t>(d, fn), p, c));
      expect_same_bytes(scene_of(make_volume<double>(d, fn), p, c));
    }
}

TEST(VolumeSimd, NanAndInfiniteVoxels) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  const auto v = make_volume({12, 12, 12}, [&](int i, int j, int k) {
    if (i == 5 && j == 6) return double(nan);
    if (k == 3 && i == 2) return double(inf);
    if (k == 7 && j == 2) return -double(inf);
    return 0.1 * (i + j + k);
  });
  for (bool shaded : {false, true})
    for (VolumeGradient g : kGradients)
      expect_same_bytes(
          scene_of(v, with_gradient(params(0.5f, shaded), g), oblique(v.bounds(), 32)));
}

TEST(VolumeSimd, TinyVolumesAndSingleNodeAxes) {
  const auto ramp = [](int i, int j, int k) { return 0.3 + 0.2 * i + 0.1 * j + 0.05 * k; };
  for (glm::uvec3 d : {glm::uvec3(2, 2, 2), glm::uvec3(1, 1, 9), glm::uvec3(5, 1, 4)}) {
    SCOPED_TRACE(testing::Message() << d.x << "x" << d.y << "x" << d.z);
    const auto v = make_volume(d, ramp);
    Bounds b = v.bounds();
    b.min -= glm::vec3(0.5f);
    b.max += glm::vec3(0.5f);
    for (bool shaded : {false, true})
      for (VolumeGradient g : kGradients)
        expect_same_bytes(scene_of(v, with_gradient(params(0.3f, shaded), g), oblique(b, 24)));
  }
}

TEST(VolumeSimd, CameraInsideAndATransformedNode) {
  const StructuredVolumeObject v = marschner_lobb(20);
  Camera c = oblique(v.bounds(), 32);
  c.eye = v.bounds().center() + glm::vec3(0.05f, -0.1f, 0.02f);
  const glm::mat4 m = glm::scale(glm::rotate(glm::mat4(1.0f), 0.6f, glm::vec3(0.3f, 1.0f, 0.2f)),
                                 glm::vec3(1.0f, 0.5f, 2.0f));
  const Camera far = oblique({{-2, -2, -2}, {2, 2, 2}}, 32);
  for (VolumeGradient g : kGradients) {
    expect_same_bytes(scene_of(v, with_gradient(params(0.5f, true), g), c));
    expect_same_bytes(scene_of(v, with_gradient(params(0.7f, true), g), far, m));
  }
}

}  // namespace
}  // namespace tsubu
