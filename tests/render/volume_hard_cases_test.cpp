// Named hard cases for the structured-volume renderers: rays on the box's faces
// and edges and in grid planes, tiny volumes, saturated and empty transfer
// functions, NaN voxels, the camera inside or on the box.
#include <cmath>

#include <gtest/gtest.h>

#include "render/volume_test_util.hpp"

namespace tsubu {
namespace {

using test::constant_tf;
using test::make_volume;
using test::pixel;

VolumeRenderParams params(TransferFunction tf, float step = 0.5f, bool skip = true) {
  VolumeRenderParams p;
  p.transfer_function = std::move(tf);
  p.step_voxels = step;
  p.termination_alpha = 1.0f;
  p.empty_space_skipping = skip;
  p.macro_cell_voxels = 4;
  return p;
}
std::shared_ptr<const Renderer> exact(VolumeRenderParams p) {
  return std::make_shared<RayCastingRenderer>(std::move(p));
}
std::shared_ptr<const Renderer> stochastic(VolumeRenderParams p) {
  return std::make_shared<StochasticUniformGridRenderer>(std::move(p));
}

void expect_finite(const Image& img) {
  for (const auto& c : img.color)
    for (int i = 0; i < 4; ++i) {
      ASSERT_TRUE(std::isfinite(c[i]));
      ASSERT_GE(c[i], 0.0f);
      ASSERT_LE(c[i], 1.0f);
    }
  for (float z : img.depth) ASSERT_FALSE(std::isnan(z));
}

// Pixel centres of a 5-px orthographic view of height 5 centred on x = 0 lie
// at x = -2, -1, 0, 1, 2 exactly: column 2 runs along the face x = 0 and
// pixel (2, 2) along the edge x = y = 0. The box is closed: a ray on its face
// integrates the face's values.
TEST(VolumeHardCases, RayGrazingAFaceAndAnEdge) {
  const auto v = make_volume({5, 5, 5}, [](int, int, int) { return 1.0; });
  const Image img = test::render_once(test::volume_scene(v, exact(params(constant_tf(0.2f))),
                                                         test::ortho_down_z({0, 0, 2}, 5.0f, 5)))
                        .image;
  expect_finite(img);
  const float inside = 1.0f - std::pow(0.8f, 4.0f);
  EXPECT_NEAR(pixel(img, 3, 1).a, inside, 1e-5f);
  EXPECT_NEAR(pixel(img, 2, 1).a, inside, 1e-5f);  // on the face x = 0
  EXPECT_NEAR(pixel(img, 2, 2).a, inside, 1e-5f);  // on the edge x = y = 0
  EXPECT_EQ(pixel(img, 1, 1).a, 0.0f);             // outside
  // A perspective ray that only touches a corner has zero length: nothing.
  Camera c;
  c.eye = {-1, -1, -1};
  c.center = {0, 0, 0};  // the centre pixel's ray would pass the corner
  c.width = c.height = 7;
  expect_finite(
      test::render_once(test::volume_scene(v, exact(params(constant_tf(0.2f))), c)).image);
}

// Rays lying in the grid planes x = 2 and y = 4 (a macro-cell face for 4³
// bricks): continuous with rays just beside them, and unchanged by skipping.
TEST(VolumeHardCases, RayLyingInAGridPlane) {
  const auto v = make_volume({9, 9, 9}, [](int i, int j, int k) {
    return std::sin(0.7 * i) * std::cos(0.5 * j) + 0.1 * k;
  });
  TransferFunction tf = TransferFunction::preset(ColorMapPreset::CoolWarm);
  tf.set_opacities({{0.0f, 0.0f}, {0.45f, 0.0f}, {0.7f, 0.4f}, {1.0f, 0.1f}});
  // The centre pixel of a view centred on (2, 4) runs along x = 2 and y = 4.
  const Camera on = test::ortho_down_z({2, 4, 4}, 5.0f, 5);
  const Camera beside = test::ortho_down_z({2.0005f, 4.0005f, 4}, 5.0f, 5);
  const Image a = test::render_once(test::volume_scene(v, exact(params(tf)), on)).image;
  const Image b = test::render_once(test::volume_scene(v, exact(params(tf)), beside)).image;
  const Image c =
      test::render_once(test::volume_scene(v, exact(params(tf, 0.5f, false)), on)).image;
  expect_finite(a);
  EXPECT_GT(pixel(a, 2, 2).a, 0.02f);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(pixel(a, 2, 2)[i], pixel(b, 2, 2)[i], 2e-3f);
  EXPECT_EQ(a.color, c.color);
  const Image sa = test::render_once(test::volume_scene(v, stochastic(params(tf)), on), 8).image;
  const Image sc =
      test::render_once(test::volume_scene(v, stochastic(params(tf, 0.5f, false)), on), 8).image;
  EXPECT_EQ(sa.color, sc.color);
}

TEST(VolumeHardCases, TwoByTwoByTwoVolume) {
  // The smallest volume with cells: one cell. Head-on through its unit depth
  // alpha = α; the colour follows the trilinear value at the pixel.
  const auto v = make_volume({2, 2, 2}, [](int i, int, int) { return double(i); });
  TransferFunction tf({{0.0f, {0, 0, 1}}, {1.0f, {1, 0, 0}}}, {{0.0f, 0.5f}, {1.0f, 0.5f}});
  const Image img =
      test::render_once(test::volume_scene(v, exact(params(tf, 0.25f)),
                                           test::ortho_down_z({0.5f, 0.5f, 0.5f}, 1.0f, 4)))
          .image;
  expect_finite(img);
  for (int x = 0; x < 4; ++x) {
    const float u = (float(x) + 0.5f) / 4.0f;  // the value along this column
    EXPECT_NEAR(pixel(img, x, 1).a, 0.5f, 1e-5f);
    EXPECT_NEAR(pixel(img, x, 1).r, 0.5f * u, 2e-3f);
    EXPECT_NEAR(pixel(img, x, 1).b, 0.5f * (1.0f - u), 2e-3f);
  }
}

TEST(VolumeHardCases, OneByOneByNVolume) {
  // A single column of nodes is drawn one voxel thick (x, y in [-0.5, 0.5]).
  const auto v = make_volume({1, 1, 6}, [](int, int, int k) { return double(k); });
  for (auto r : {exact(params(constant_tf(0.3f))), stochastic(params(constant_tf(0.3f)))}) {
    const Image img =
        test::render_once(test::volume_scene(v, r, test::ortho_down_z({0, 0, 2.5f}, 2.0f, 4)), 4)
            .image;
    expect_finite(img);
    // Pixel centres at ±0.25 are inside the column, at ±0.75 outside.
    EXPECT_GT(pixel(img, 1, 1).a, 0.0f);
    EXPECT_EQ(pixel(img, 0, 0).a, 0.0f);
  }
  const Image side =
      test::render_once(test::volume_scene(v, exact(params(constant_tf(0.3f))),
                                           test::ortho_down_z({0, 0, 2.5f}, 2.0f, 4)))
          .image;
  EXPECT_NEAR(pixel(side, 1, 1).a, 1.0f - std::pow(0.7f, 5.0f), 1e-5f);
  // Seen from the side, across its one-voxel thickness: alpha = α.
  Camera c;
  c.projection = Projection::Orthographic;
  c.eye = {10, 0, 2.5f};
  c.center = {0, 0, 2.5f};
  c.up = {0, 0, 1};
  c.ortho_height = 8.0f;
  c.width = c.height = 8;
  const Image across =
      test::render_once(test::volume_scene(v, exact(params(constant_tf(0.3f))), c)).image;
  EXPECT_NEAR(pixel(across, 3, 3).a, 0.3f, 1e-5f);
}

TEST(VolumeHardCases, OpacityOneEverywhere) {
  // Every sample is opaque: the first sample decides, and the stochastic
  // renderer accepts it in every pass, so both give the same bytes.
  const auto v = make_volume({6, 5, 4}, [](int i, int j, int k) { return double(i + j * k); });
  TransferFunction tf = TransferFunction::preset(ColorMapPreset::Viridis);
  tf.set_constant_opacity(1.0f);
  const Camera cam = Camera::look_at_bounds(v.bounds(), {0.5f, 0.8f, 1.0f}, 16, 16);
  const Image e = test::render_once(test::volume_scene(v, exact(params(tf)), cam)).image;
  const Image s = test::render_once(test::volume_scene(v, stochastic(params(tf)), cam), 4).image;
  expect_finite(e);
  EXPECT_EQ(e.to_rgba8(), s.to_rgba8());
  int opaque = 0;
  for (const auto& c : e.color) {
    EXPECT_TRUE(c.a == 0.0f || c.a == 1.0f);
    opaque += c.a == 1.0f;
  }
  EXPECT_GT(opaque, 30);
}

TEST(VolumeHardCases, OpacityZeroEverywhere) {
  const auto v = make_volume({4, 4, 4}, [](int i, int, int) { return double(i); });
  const Scene s = test::volume_scene(v, exact(params(constant_tf(0.0f))),
                                     Camera::look_at_bounds(v.bounds(), {0, 0, 1}, 8, 8));
  const RenderResult r = test::render_once(s);
  for (const auto& c : r.image.color) EXPECT_EQ(c, glm::vec4(0.0f));
  bool skipped = false;
  for (const auto& d : r.stats.decisions) skipped |= d.find("nothing in view") != std::string::npos;
  EXPECT_TRUE(skipped);
}

// Policy: a sample that reads a NaN node is transparent; ±inf clamp to the
// range's ends; the image never holds a NaN, and rays away from the bad node
// are unchanged.
TEST(VolumeHardCases, NanVoxel) {
  auto v = make_volume({7, 7, 7}, [](int i, int j, int k) { return double(i + j + k); });
  const auto clean = v.clone();
  v.values.get_if<float>()->data()[v.index(3, 3, 3)] = std::nanf("");
  v.values.get_if<float>()->data()[v.index(5, 1, 2)] = INFINITY;
  v.value_range = ValueRange{0.0, 18.0};
  auto clean_ranged = clean;
  clean_ranged.value_range = v.value_range;
  TransferFunction tf = TransferFunction::preset(ColorMapPreset::Rainbow);
  tf.set_opacities({{0.0f, 0.1f}, {1.0f, 0.4f}});
  const Camera cam = test::ortho_down_z({3, 3, 3}, 6.0f, 12);
  for (auto mode : {0, 1}) {
    const auto r = mode ? stochastic(params(tf)) : exact(params(tf));
    const Image bad = test::render_once(test::volume_scene(v, r, cam), 4).image;
    const Image good = test::render_once(test::volume_scene(clean_ranged, r, cam), 4).image;
    expect_finite(bad);
    // Pixel (1, 1) (x, y about 0.75, 5.25) reads neither bad node.
    EXPECT_EQ(pixel(bad, 1, 1), pixel(good, 1, 1));
    if (mode == 0) {
      // Through the NaN node: its samples are dropped, so the ray is thinner.
      EXPECT_LT(pixel(bad, 6, 6).a, pixel(good, 6, 6).a);
      EXPECT_GT(pixel(bad, 6, 6).a, 0.0f);
    }
  }
}

TEST(VolumeHardCases, CameraExactlyOnAFace) {
  // Eye on the top face z = 6 looking in: the same as the whole depth (6
  // voxels from a camera outside). Looking out from the face: nothing.
  const auto v = make_volume({5, 5, 7}, [](int, int, int) { return 1.0; });
  Camera in;
  in.eye = {2, 2, 6};
  in.center = {2, 2, 0};
  in.width = in.height = 5;
  in.fov_y_degrees = 10.0f;
  const Image a =
      test::render_once(test::volume_scene(v, exact(params(constant_tf(0.1f))), in)).image;
  expect_finite(a);
  EXPECT_NEAR(pixel(a, 2, 2).a, 1.0f - std::pow(0.9f, 6.0f), 1e-5f);
  Camera out = in;
  out.center = {2, 2, 12};
  const Image b =
      test::render_once(test::volume_scene(v, exact(params(constant_tf(0.1f))), out)).image;
  expect_finite(b);
  EXPECT_EQ(pixel(b, 2, 2).a, 0.0f);
  // And inside, stochastic: first accepted sample in front of the eye.
  Camera mid = in;
  mid.eye = {2, 2, 3};
  const Image s =
      test::render_once(test::volume_scene(v, stochastic(params(constant_tf(0.1f))), mid), 16)
          .image;
  expect_finite(s);
  EXPECT_GT(pixel(s, 2, 2).a, 0.0f);
}

}  // namespace
}  // namespace tsubu
