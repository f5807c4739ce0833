// RayCastingRenderer: the exact path on uniform and rectilinear grids.
#include "tsubu/render/ray_casting_renderer.hpp"

#include <gtest/gtest.h>

#include "render/volume_test_util.hpp"

namespace tsubu {
namespace {

using test::constant_tf;
using test::make_volume;
using test::pixel;

std::shared_ptr<RayCastingRenderer> exact(TransferFunction tf, float step = 0.5f) {
  VolumeRenderParams p;
  p.transfer_function = std::move(tf);
  p.step_voxels = step;
  p.termination_alpha = 1.0f;
  return std::make_shared<RayCastingRenderer>(p);
}

// A 5^3 box [0, 4]^3 of constant value seen head-on: every ray crosses 4
// voxels, so alpha = 1 - (1 - α)^4 whatever the step (the partial last step is
// integrated exactly).
TEST(RayCastingRenderer, ConstantBoxHeadOnIsExactForAnyStep) {
  const auto v = make_volume({5, 5, 5}, [](int, int, int) { return 0.5; });
  const float a = 0.2f;
  const float expected = 1.0f - std::pow(1.0f - a, 4.0f);
  for (float step : {0.1f, 0.3f, 0.5f, 1.0f, 1.7f, 3.0f}) {
    const Image img = test::render_once(test::volume_scene(v, exact(constant_tf(a), step),
                                                           test::ortho_down_z({2, 2, 2}, 4.0f, 8)))
                          .image;
    for (int y = 0; y < 8; ++y)
      for (int x = 0; x < 8; ++x) {
        EXPECT_NEAR(pixel(img, x, y).a, expected, 2e-6f) << "step " << step;
        EXPECT_NEAR(pixel(img, x, y).r, expected, 2e-6f);
      }
  }
}

// Oblique perspective rays: each pixel's alpha is 1 - (1 - α)^L with L the
// ray's path length through the box in voxels.
TEST(RayCastingRenderer, ObliquePerspectivePathLength) {
  const auto v = make_volume({9, 7, 5}, [](int, int, int) { return 1.0; });
  const float a = 0.15f;
  Camera cam = Camera::look_at_bounds(v.bounds(), {1.0f, -1.6f, 0.9f}, 24, 24);
  const Image img =
      test::render_once(test::volume_scene(v, exact(constant_tf(a), 0.37f), cam)).image;
  const CameraFrame cf(cam);
  int hit = 0;
  for (int y = 0; y < 24; ++y)
    for (int x = 0; x < 24; ++x) {
      float t0, t1;
      const Ray r = cf.ray(x + 0.5f, y + 0.5f);
      const float len = clip_ray_to_box(r, v.bounds(), t0, t1) ? t1 - t0 : 0.0f;
      const float expected = 1.0f - std::pow(1.0f - a, len);
      EXPECT_NEAR(pixel(img, x, y).a, expected, 1e-5f) << x << "," << y;
      hit += len > 0.0f;
    }
  EXPECT_GT(hit, 100);
}

TEST(RayCastingRenderer, OpacityCorrectionDependsOnStepNotOnSampleCount) {
  // Halving the step doubles the samples; the corrected opacity keeps the
  // transmittance: both give 1 - (1 - α)^L.
  const auto v = make_volume({3, 3, 11}, [](int, int, int) { return 0.0; });
  const auto s = [&](float step) {
    return test::render_once(test::volume_scene(v, exact(constant_tf(0.1f), step),
                                                test::ortho_down_z({1, 1, 5}, 2.0f, 4)))
        .image;
  };
  EXPECT_NEAR(pixel(s(0.25f), 2, 2).a, pixel(s(1.0f), 2, 2).a, 1e-5f);
  EXPECT_NEAR(pixel(s(0.25f), 2, 2).a, 1.0f - std::pow(0.9f, 10.0f), 1e-5f);
}

TEST(RayCastingRenderer, CameraInsideVolumeIntegratesFromTheEye) {
  const auto v = make_volume({11, 11, 11}, [](int, int, int) { return 0.0; });
  Camera cam;
  cam.eye = {5, 5, 7};  // 7 voxels above the bottom face, looking down
  cam.center = {5, 5, 0};
  cam.width = cam.height = 9;
  const float a = 0.1f;
  const Image img =
      test::render_once(test::volume_scene(v, exact(constant_tf(a), 0.5f), cam)).image;
  // The centre ray runs 7 voxels to the face z = 0.
  EXPECT_NEAR(pixel(img, 4, 4).a, 1.0f - std::pow(1.0f - a, 7.0f), 1e-5f);
  // The depth written is the first sample's: half a step from the eye.
  EXPECT_NEAR(img.depth[4 * 9 + 4], 0.25f, 1e-4f);
}

TEST(RayCastingRenderer, DepthIsTheFirstVisibleSample) {
  // Opacity only in the lower half (z < 4): the front face of that matter is
  // the depth, not the box's face.
  const auto v = make_volume({5, 5, 9}, [](int, int, int k) { return k <= 3 ? 1.0 : 0.0; });
  TransferFunction tf({{0.0f, {1, 1, 1}}, {1.0f, {1, 1, 1}}}, {{0.0f, 0.0f}, {1.0f, 0.5f}});
  const Image img =
      test::render_once(
          test::volume_scene(v, exact(tf, 0.25f), test::ortho_down_z({2, 2, 4}, 4.0f, 4, 20.0f)))
          .image;
  // Eye at z = 24; opacity becomes non-zero past z = 4 (the cell [3, 4] ramps up).
  const float z = img.depth[1 * 4 + 1];
  EXPECT_GT(z, 24.0f - 4.0f - 0.01f);
  EXPECT_LT(z, 24.0f - 3.0f);
}

TEST(RayCastingRenderer, EveryDataTypeGivesTheSameImage) {
  const auto fn = [](int i, int j, int k) { return double((i * 7 + j * 3 + k * 5) % 17) * 10.0; };
  TransferFunction tf = TransferFunction::preset(ColorMapPreset::Viridis);
  tf.set_opacities({{0.0f, 0.0f}, {1.0f, 0.6f}});
  tf.set_range(0.0f, 160.0f);
  const Camera cam =
      Camera::look_at_bounds(Bounds{{0, 0, 0}, {7, 6, 5}}, {0.3f, 0.5f, 1.0f}, 32, 32);
  const auto img = [&](StructuredVolumeObject v) {
    return test::render_once(test::volume_scene(v, exact(tf, 0.5f), cam)).image;
  };
  const glm::uvec3 d(8, 7, 6);
  const Image ref = img(make_volume<float>(d, fn));
  for (const Image& other :
       {img(make_volume<std::uint8_t>(d, fn)), img(make_volume<std::int16_t>(d, fn)),
        img(make_volume<std::uint16_t>(d, fn)), img(make_volume<double>(d, fn)),
        img(make_volume<std::int32_t>(d, fn))})
    EXPECT_EQ(other.to_rgba8(), ref.to_rgba8());
  double sum = 0;
  for (const auto& c : ref.color) sum += c.a;
  EXPECT_GT(sum, 50.0);  // the volume is really there
}

TEST(RayCastingRenderer, RangeFromTransferFunctionIsHonoured) {
  // Values 0..10; a TF range of [0, 100] maps them to its bottom tenth, where
  // the ramp's opacity is at most 0.1; the data's own range maps them to 0..1.
  const auto v = make_volume({4, 4, 4}, [](int i, int, int) { return i * 10.0 / 3.0; });
  TransferFunction tf({{0.0f, {1, 1, 1}}, {1.0f, {1, 1, 1}}}, {{0.0f, 0.0f}, {1.0f, 1.0f}});
  const Camera cam = test::ortho_down_z({1.5f, 1.5f, 1.5f}, 3.0f, 6);
  const Image own = test::render_once(test::volume_scene(v, exact(tf), cam)).image;
  tf.set_range(0.0f, 100.0f);
  const Image wide = test::render_once(test::volume_scene(v, exact(tf), cam)).image;
  // Right column (x near 3, value near 10): full opacity range vs a tenth.
  EXPECT_GT(pixel(own, 5, 3).a, 0.9f);
  EXPECT_LT(pixel(wide, 5, 3).a, 1.0f - std::pow(1.0f - 0.1f, 3.0f) + 1e-4f);
  EXPECT_GT(pixel(wide, 5, 3).a, 0.1f);
}

TEST(RayCastingRenderer, RectilinearMatchesUniformOnUniformCoordinates) {
  const auto fn = [](int i, int j, int k) { return double((i * i + 2 * j + k * j) % 11); };
  auto u = make_volume({6, 5, 7}, fn, {1.0f, 2.0f, 0.5f});
  StructuredVolumeObject r = u;
  r.grid = GridType::Rectilinear;
  for (int a = 0; a < 3; ++a) {
    r.coords[a] = Array<float>(u.dims[a]);
    for (unsigned i = 0; i < u.dims[a]; ++i) r.coords[a][i] = float(i) * u.spacing[a];
  }
  TransferFunction tf = TransferFunction::preset(ColorMapPreset::CoolWarm);
  tf.set_opacities({{0.0f, 0.1f}, {1.0f, 0.7f}});
  const Camera cam = Camera::look_at_bounds(u.bounds(), {0.4f, -0.7f, 0.6f}, 32, 32);
  const Image a = test::render_once(test::volume_scene(u, exact(tf, 0.4f), cam)).image;
  const Image b = test::render_once(test::volume_scene(r, exact(tf, 0.4f), cam)).image;
  const auto ab = a.to_rgba8(), bb = b.to_rgba8();
  int max_diff = 0;
  for (std::size_t i = 0; i < ab.size(); ++i)
    max_diff = std::max(max_diff, std::abs(ab[i] - bb[i]));
  EXPECT_LE(max_diff, 1);
}

TEST(RayCastingRenderer, RectilinearGradedGridReproducesALinearField) {
  // v = x on a graded x axis: trilinear interpolation on rectilinear cells is
  // exact for a field linear in the coordinates, so it must match a fine
  // uniform grid of the same field.
  StructuredVolumeObject r;
  r.grid = GridType::Rectilinear;
  r.dims = {6, 3, 3};
  r.coords[0] = Array<float>{0.0f, 0.5f, 1.5f, 3.0f, 5.0f, 8.0f};
  r.coords[1] = Array<float>{0.0f, 1.0f, 2.0f};
  r.coords[2] = Array<float>{0.0f, 4.0f, 8.0f};
  Array<float> vals(r.node_count());
  for (unsigned k = 0; k < 3; ++k)
    for (unsigned j = 0; j < 3; ++j)
      for (unsigned i = 0; i < 6; ++i) vals[r.index(i, j, k)] = r.coords[0][i];
  r.values = vals;
  const auto u =
      make_volume({17, 3, 17}, [](int i, int, int) { return 0.5 * i; }, {0.5f, 1.0f, 0.5f});
  // Colour varies with the value, opacity is constant (0.3 per object unit on
  // the rectilinear grid, whose voxel is min(8/5, 2/2, 8/2) = 1; the uniform
  // grid's voxel is 0.5, so its per-voxel opacity is 1 - 0.7^0.5). Both march
  // 0.25 object units per step.
  TransferFunction tfr = TransferFunction::preset(ColorMapPreset::Rainbow);
  tfr.set_range(0.0f, 8.0f);
  TransferFunction tfu = tfr;
  tfr.set_constant_opacity(0.3f);
  tfu.set_constant_opacity(1.0f - std::sqrt(0.7f));
  VolumeRenderParams pr, pu;
  pr.transfer_function = tfr;
  pu.transfer_function = tfu;
  pr.termination_alpha = pu.termination_alpha = 1.0f;
  pr.step_voxels = 0.25f;
  pu.step_voxels = 0.5f;
  const Camera cam = test::ortho_down_z({4.0f, 1.0f, 4.0f}, 8.0f, 16);
  const Image a =
      test::render_once(test::volume_scene(r, std::make_shared<RayCastingRenderer>(pr), cam)).image;
  const Image b =
      test::render_once(test::volume_scene(u, std::make_shared<RayCastingRenderer>(pu), cam)).image;
  for (int x = 0; x < 16; ++x)
    for (int y = 5; y < 11; ++y)
      for (int c = 0; c < 4; ++c)
        EXPECT_NEAR(pixel(a, x, y)[c], pixel(b, x, y)[c], 2e-3f)
            << x << "," << y << " channel " << c;
}

TEST(RayCastingRenderer, CurvilinearIsUnsupported) {
  StructuredVolumeObject v;
  v.grid = GridType::Curvilinear;
  v.dims = {2, 2, 2};
  v.points = Array<glm::vec3>(8);
  for (unsigned i = 0; i < 8; ++i) v.points[i] = glm::vec3(i & 1, (i >> 1) & 1, (i >> 2) & 1);
  v.values = Array<float>(8, 1.0f);
  const Scene s = test::volume_scene(v, std::make_shared<RayCastingRenderer>(),
                                     Camera::look_at_bounds(v.bounds(), {0, 0, 1}, 8, 8));
  try {
    test::render_once(s);
    FAIL() << "expected Error(Unsupported)";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::Unsupported);
    EXPECT_NE(e.message().find("unstructured"), std::string::npos);
  }
}

TEST(RayCastingRenderer, BadParametersThrow) {
  const auto v = make_volume({2, 2, 2}, [](int, int, int) { return 1.0; });
  const Camera cam = Camera::look_at_bounds(v.bounds(), {0, 0, 1}, 8, 8);
  for (float step : {0.0f, -1.0f, 1e-5f, std::nanf("")}) {
    VolumeRenderParams p;
    p.step_voxels = step;
    EXPECT_THROW(
        test::render_once(test::volume_scene(v, std::make_shared<RayCastingRenderer>(p), cam)),
        Error);
  }
  VolumeRenderParams p;
  p.macro_cell_voxels = 6;
  EXPECT_THROW(
      test::render_once(test::volume_scene(v, std::make_shared<RayCastingRenderer>(p), cam)),
      Error);
  EXPECT_NO_THROW(test::render_once(test::volume_scene(v, exact(constant_tf(0.5f)), cam)));
}

TEST(RayCastingRenderer, ReportsTranslucentDeterministic) {
  const auto v = make_volume({3, 3, 3}, [](int, int, int) { return 1.0; });
  const Scene s = test::volume_scene(v, exact(constant_tf(0.3f)),
                                     Camera::look_at_bounds(v.bounds(), {0, 0, 1}, 8, 8));
  RenderOptions o;
  o.passes = 8;
  const RenderResult r = render(s, o);
  EXPECT_EQ(r.stats.passes, 1u);
}

}  // namespace
}  // namespace tsubu
