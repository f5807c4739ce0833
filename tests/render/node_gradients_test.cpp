// VolumeGradient::NodeDifferences: central differences at the nodes (one-sided
// at the faces), cached per data, interpolated trilinearly at the sample.
#include <cmath>

#include <gtest/gtest.h>

#include "render/macro_cells.hpp"
#include "render/node_gradients.hpp"
#include "render/volume_test_util.hpp"
#include "tsubu/filter/analytic_volumes.hpp"

namespace tsubu {
namespace {

using test::make_volume;

detail::GridCell cell_at(const StructuredVolumeObject& v, glm::vec3 p) {
  const detail::GridSampler<float> g(v.values.get_if<float>()->data(), glm::ivec3(v.dims));
  return g.locate(p);
}

TEST(NodeGradients, LinearFieldIsExactEverywhereIncludingTheBoundary) {
  // v = 2x + 3y - z: every node's difference, one-sided ones included, is
  // (2, 3, -1), and so is every interpolation of them. Zero padding would
  // halve the faces' derivatives.
  const auto v = make_volume({5, 4, 6}, [](int i, int j, int k) { return 2.0 * i + 3.0 * j - k; });
  const detail::NodeGradients ng = detail::build_node_gradients(v, {});
  for (float z : {0.0f, 0.3f, 2.5f, 4.9f, 5.0f})
    for (float y : {0.0f, 0.5f, 1.7f, 3.0f})
      for (float x : {0.0f, 0.2f, 2.0f, 3.6f, 4.0f}) {
        const glm::vec3 d = detail::interpolate_gradient(ng, cell_at(v, {x, y, z}));
        EXPECT_EQ(d, glm::vec3(2.0f, 3.0f, -1.0f)) << x << "," << y << "," << z;
      }
}

TEST(NodeGradients, CentralInsideOneSidedAtTheFacesInterpolatedBetween) {
  // v = x^2: node i has (v(i+1) - v(i-1)) / 2 = 2i inside, v(1) - v(0) = 1
  // and v(5) - v(4) = 9 at the faces; half-way between nodes 2 and 3, 5.
  const auto v = make_volume({6, 2, 2}, [](int i, int, int) { return double(i * i); });
  const detail::NodeGradients ng = detail::build_node_gradients(v, {});
  EXPECT_EQ(ng.g[2].x, 4.0f);
  EXPECT_EQ(ng.g[0].x, 1.0f);
  EXPECT_EQ(ng.g[5].x, 9.0f);
  EXPECT_EQ(ng.g[3 + ng.stride_y + ng.stride_z].x, 6.0f);
  EXPECT_NEAR(detail::interpolate_gradient(ng, cell_at(v, {2.5f, 0.3f, 0.9f})).x, 5.0f, 1e-6f);
  EXPECT_NEAR(detail::interpolate_gradient(ng, cell_at(v, {5.0f, 1.0f, 1.0f})).x, 9.0f, 1e-6f);
}

TEST(NodeGradients, SingleNodeAxesHaveZeroDerivative) {
  // A 1x1x4 column: x is stored twice (the corner pair of the SIMD loads),
  // x and y derivatives are 0.
  const auto v = make_volume({1, 1, 4}, [](int, int, int k) { return double(k * k); });
  const detail::NodeGradients ng = detail::build_node_gradients(v, {});
  EXPECT_EQ(ng.dims, glm::ivec3(2, 1, 4));
  EXPECT_EQ(ng.g.size(), 8u);
  const glm::vec3 d = detail::interpolate_gradient(ng, cell_at(v, {0.3f, -0.2f, 1.5f}));
  EXPECT_EQ(d.x, 0.0f);
  EXPECT_EQ(d.y, 0.0f);
  EXPECT_NEAR(d.z, 3.0f, 1e-6f);  // half-way between 2 and 4
}

TEST(NodeGradients, BuiltOncePerData) {
  auto v = marschner_lobb(9);
  detail::MacroCellCache cache;
  const auto a = cache.node_gradients(v, {});
  StructuredVolumeObject shallow = v;  // shares the values: same data
  EXPECT_EQ(cache.node_gradients(shallow, {}), a);
  EXPECT_EQ(cache.gradient_builds(), 1u);
  v.values = v.values.clone();  // new storage: rebuilt
  EXPECT_NE(cache.node_gradients(v, {}), a);
  EXPECT_EQ(cache.gradient_builds(), 2u);
}

// The two gradients shade the same volume almost alike (both approximate the
// field's gradient to second order), but not byte for byte: the option is
// honoured. Shading changes the colour only, never the opacity.
TEST(NodeGradients, ShadeLikeTheSampleDifferences) {
  const StructuredVolumeObject v = marschner_lobb(41);
  Camera cam = Camera::look_at_bounds(v.bounds(), {1.0f, -1.6f, 0.9f}, 48, 48, 30.0f);
  cam.up = {0, 0, 1};
  const auto image = [&](VolumeGradient g) {
    VolumeRenderParams p;
    p.step_voxels = 0.5f;
    p.transfer_function =
        TransferFunction({{0.0f, {0.0f, 0.0f, 0.6f}}, {1.0f, {1.0f, 0.9f, 0.2f}}},
                         {{0.0f, 0.0f}, {0.45f, 0.0f}, {0.5f, 0.4f}, {0.55f, 0.0f}, {1.0f, 0.6f}});
    p.shading.model = ShadingModel::BlinnPhong;
    p.shading.specular = 0.3f;
    p.gradient = g;
    Scene s = test::volume_scene(v, std::make_shared<RayCastingRenderer>(p), cam);
    Light l;
    l.direction = glm::normalize(cam.center - cam.eye);
    s.lights.push_back(l);
    return test::render_once(s).image;
  };
  const Image a = image(VolumeGradient::SampleDifferences);
  const Image b = image(VolumeGradient::NodeDifferences);
  double drawn = 0.0, max_alpha_diff = 0.0;
  for (std::size_t i = 0; i < a.color.size(); ++i) {
    drawn += a.color[i].a;
    max_alpha_diff = std::max(max_alpha_diff, double(std::abs(a.color[i].a - b.color[i].a)));
  }
  ASSERT_GT(drawn, 10.0);
  EXPECT_EQ(max_alpha_diff, 0.0);
  const double rmse = std::sqrt(mse_rgb(a, b));
  EXPECT_GT(rmse, 0.0);
  EXPECT_LT(rmse, 0.03);
  // Auto takes the node gradients for a volume this small.
  EXPECT_EQ(image(VolumeGradient::Auto).color, b.color);
}

}  // namespace
}  // namespace tsubu
