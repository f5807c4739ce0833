// Shading of structured volumes: gradients by central differences, one-sided at
// the boundary; Lambert, Phong and Blinn-Phong through shade(); only with a
// shading model AND a light.
#include <gtest/gtest.h>

#include "render/volume_sampler.hpp"
#include "render/volume_test_util.hpp"

namespace tsubu {
namespace {

using test::make_volume;
using test::pixel;

TEST(VolumeGradient, LinearFieldIsExactEverywhereIncludingTheBoundary) {
  // v = 2x + 3y - z: central differences are exact inside, and the one-sided
  // differences at the faces, edges and corners are exact too. Zero padding
  // would halve (or flip) the boundary's derivative.
  const auto v = make_volume({5, 4, 6}, [](int i, int j, int k) { return 2.0 * i + 3.0 * j - k; });
  const detail::GridSampler<float> g(v.values.get_if<float>()->data(), glm::ivec3(5, 4, 6));
  for (float z : {0.0f, 0.3f, 2.5f, 4.9f, 5.0f})
    for (float y : {0.0f, 0.5f, 1.7f, 3.0f})
      for (float x : {0.0f, 0.2f, 2.0f, 3.6f, 4.0f}) {
        const glm::vec3 d = g.gradient({x, y, z});
        EXPECT_NEAR(d.x, 2.0f, 1e-4f) << x << "," << y << "," << z;
        EXPECT_NEAR(d.y, 3.0f, 1e-4f);
        EXPECT_NEAR(d.z, -1.0f, 1e-4f);
      }
}

TEST(VolumeGradient, QuadraticFieldUsesCentralDifferencesInside) {
  // v = x^2 at nodes: inside, the central difference over ±1 voxel of the
  // interpolated field at a node is (v(i+1) - v(i-1)) / 2 = 2i; at the face
  // x = 0 the one-sided difference is v(1) - v(0) = 1.
  const auto v = make_volume({6, 2, 2}, [](int i, int, int) { return double(i * i); });
  const detail::GridSampler<float> g(v.values.get_if<float>()->data(), glm::ivec3(6, 2, 2));
  EXPECT_NEAR(g.gradient({2, 0, 0}).x, 4.0f, 1e-5f);
  EXPECT_NEAR(g.gradient({3, 1, 1}).x, 6.0f, 1e-5f);
  EXPECT_NEAR(g.gradient({0, 0, 0}).x, 1.0f, 1e-5f);
  EXPECT_NEAR(g.gradient({5, 0, 0}).x, 9.0f, 1e-5f);  // v(5) - v(4)
}

TEST(VolumeGradient, SingleNodeAxisHasZeroDerivative) {
  const auto v = make_volume({1, 1, 4}, [](int, int, int k) { return double(k); });
  const detail::GridSampler<float> g(v.values.get_if<float>()->data(), glm::ivec3(1, 1, 4));
  const glm::vec3 d = g.gradient({0.3f, -0.2f, 1.5f});
  EXPECT_EQ(d.x, 0.0f);
  EXPECT_EQ(d.y, 0.0f);
  EXPECT_NEAR(d.z, 1.0f, 1e-6f);
}

// The renderer's gradient from the sample's cell (six interpolations that
// share the cell's fractions) agrees with gradient(p) everywhere: to rounding
// in the interior, exactly at and next to the faces, where it is gradient(p).
TEST(VolumeGradient, CellGradientMatchesTheCentralDifferences) {
  const auto v = make_volume({9, 8, 7}, [](int i, int j, int k) {
    return std::sin(0.7 * i) * std::cos(0.4 * j) + 0.1 * k * k;
  });
  const detail::GridSampler<float> g(v.values.get_if<float>()->data(), glm::ivec3(9, 8, 7));
  int interior = 0;
  for (float z = 0.0f; z <= 6.0f; z += 0.37f)
    for (float y = 0.0f; y <= 7.0f; y += 0.41f)
      for (float x = 0.0f; x <= 8.0f; x += 0.43f) {
        const glm::vec3 p(x, y, z);
        const detail::GridCell c = g.locate(p);
        const glm::vec3 a = detail::cell_gradient(g, c, p), b = g.gradient(p);
        const bool in =
            c.i.x >= 1 && c.i.y >= 1 && c.i.z >= 1 && c.i.x <= 6 && c.i.y <= 5 && c.i.z <= 4;
        interior += in;
        for (int k = 0; k < 3; ++k) {
          if (in)
            EXPECT_NEAR(a[k], b[k], 2e-5f * (1.0f + std::abs(b[k]))) << x << "," << y << "," << z;
          else
            EXPECT_EQ(a[k], b[k]) << x << "," << y << "," << z;
        }
      }
  EXPECT_GT(interior, 100);
}

// A ramp along `axis` seen down -z by an orthographic camera, grey colour,
// constant opacity; the light travels along `light_dir`.
Image shaded_ramp(int axis, ShadingModel model, glm::vec3 light_dir, bool with_light = true,
                  glm::uvec3 dims = {5, 5, 5}) {
  const auto v =
      make_volume(dims, [axis](int i, int j, int k) { return double(glm::ivec3(i, j, k)[axis]); });
  VolumeRenderParams p;
  p.transfer_function = TransferFunction({{0.0f, {0.5f, 0.5f, 0.5f}}, {1.0f, {0.5f, 0.5f, 0.5f}}},
                                         {{0.0f, 0.3f}, {1.0f, 0.3f}});
  p.termination_alpha = 1.0f;
  p.shading.model = model;
  p.shading.ambient = 0.3f;
  p.shading.diffuse = 0.7f;
  p.shading.specular = model == ShadingModel::Lambert ? 0.0f : 0.2f;
  const glm::vec3 c = 0.5f * glm::vec3(dims - 1u);
  Scene s = test::volume_scene(v, std::make_shared<RayCastingRenderer>(p),
                               test::ortho_down_z(c, 0.5f * float(dims.x - 1), 4));
  if (with_light) {
    Light l;
    l.direction = light_dir;
    s.lights.push_back(l);
  }
  return test::render_once(s).image;
}

TEST(VolumeShading, LambertFollowsTheGradient) {
  const Image none = shaded_ramp(0, ShadingModel::None, {1, 0, 0});
  const float base = pixel(none, 1, 1).r;  // A * 0.5
  ASSERT_GT(base, 0.1f);
  // Normal -x (values grow along +x); a light travelling +x lights it fully:
  // (ambient + diffuse) * c = c.
  EXPECT_NEAR(pixel(shaded_ramp(0, ShadingModel::Lambert, {1, 0, 0}), 1, 1).r, base, 1e-5f);
  // A light travelling down the view axis grazes it: ambient only.
  EXPECT_NEAR(pixel(shaded_ramp(0, ShadingModel::Lambert, {0, 0, -1}), 1, 1).r, 0.3f * base, 1e-5f);
}

TEST(VolumeShading, OneSidedGradientsLightBoundarySamplesLikeInterior) {
  // A 3-node ramp: every sample lies within one voxel of a face. One-sided
  // differences keep the normal; zero padding would darken or flip it.
  const Image lit = shaded_ramp(0, ShadingModel::Lambert, {1, 0, 0}, true, {3, 3, 3});
  const Image none = shaded_ramp(0, ShadingModel::None, {1, 0, 0}, true, {3, 3, 3});
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 4; ++x) EXPECT_NEAR(pixel(lit, x, y).r, pixel(none, x, y).r, 1e-5f);
}

TEST(VolumeShading, PhongAndBlinnPhongAddTheHighlight) {
  // Ramp along z: the (two-sided) normal faces the camera; the light travels
  // down the view axis, so R = H = N and the specular term is its full 0.2.
  const float lambert = pixel(shaded_ramp(2, ShadingModel::Lambert, {0, 0, -1}), 1, 1).r;
  const float alpha = pixel(shaded_ramp(2, ShadingModel::None, {0, 0, -1}), 1, 1).a;
  EXPECT_NEAR(lambert, 0.5f * alpha, 1e-5f);
  EXPECT_NEAR(pixel(shaded_ramp(2, ShadingModel::Phong, {0, 0, -1}), 1, 1).r, 0.7f * alpha, 1e-5f);
  EXPECT_NEAR(pixel(shaded_ramp(2, ShadingModel::BlinnPhong, {0, 0, -1}), 1, 1).r, 0.7f * alpha,
              1e-5f);
  // Light from the side: Phong's reflection misses the eye, Blinn-Phong's
  // half-vector is 45 degrees off: 0.2 * cos(45°)^20, about 2e-4.
  const float side_phong = pixel(shaded_ramp(2, ShadingModel::Phong, {1, 0, 0}), 1, 1).r;
  EXPECT_NEAR(side_phong, 0.3f * 0.5f * alpha, 1e-5f);
}

TEST(VolumeShading, OnlyWithAModelAndALight) {
  const Image none = shaded_ramp(0, ShadingModel::None, {0, 0, -1});
  const Image no_light = shaded_ramp(0, ShadingModel::Lambert, {0, 0, -1}, false);
  const Image lit = shaded_ramp(0, ShadingModel::Lambert, {0, 0, -1}, true);
  EXPECT_EQ(no_light.color, none.color);
  EXPECT_NE(lit.color, none.color);
  // The compositor is told whether lights are used.
  const auto v = make_volume({3, 3, 3}, [](int i, int, int) { return double(i); });
  VolumeRenderParams p;
  p.shading.model = ShadingModel::Phong;
  Scene s = test::volume_scene(v, std::make_shared<RayCastingRenderer>(p),
                               Camera::look_at_bounds(v.bounds(), {0, 0, 1}, 8, 8));
  const auto decided = [](const RenderStats& st, const char* what) {
    for (const auto& d : st.decisions)
      if (d.find(what) != std::string::npos) return true;
    return false;
  };
  EXPECT_TRUE(decided(test::render_once(s).stats, "unshaded"));
  s.lights.push_back(Light{});
  EXPECT_TRUE(decided(test::render_once(s).stats, ", shaded"));
}

}  // namespace
}  // namespace tsubu
