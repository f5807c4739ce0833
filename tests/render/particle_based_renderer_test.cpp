#include "tsubu/render/particle_based_renderer.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "support/mapper_volumes.hpp"
#include "support/test_scenes.hpp"
#include "tsubu/core/random.hpp"
#include "tsubu/filter/analytic_volumes.hpp"
#include "tsubu/mapper/cell_by_cell_sampling.hpp"
#include "tsubu/object/packed_normal.hpp"

namespace tsubu {
namespace {

Camera front_camera(int size) {
  Camera c;
  c.eye = {0, 0, 10};
  c.center = {0, 0, 0};
  c.width = c.height = size;
  return c;
}

Scene one_object(PointObject p, ParticleBasedRenderer::Params params = {}, int size = 32) {
  Scene s;
  s.add(make_object(std::move(p)), std::make_shared<ParticleBasedRenderer>(params));
  s.camera = front_camera(size);
  return s;
}

float pixel_length_at_origin(int size) {
  return CameraFrame(front_camera(size)).pixel_length_at(10.0f);
}

int lit_pixels(const Image& img) {
  int n = 0;
  for (const glm::vec4& c : img.color) n += (c.r + c.g + c.b) > 0.0f;
  return n;
}

TEST(ParticleBasedRenderer, PassKDrawsSetK) {
  PointObject p;
  p.positions = Array<glm::vec3>({{-1, 0, 0}, {1, 0, 0}});
  p.colors = Array<glm::u8vec3>({{255, 0, 0}, {0, 0, 255}});
  p.set_offsets = Array<std::uint64_t>({0, 1, 2});
  p.size = 1e-4f;
  const Scene s = one_object(p);
  RenderOptions o;
  o.passes = 1;
  const Image one = render(s, o).image;
  float red = 0, blue = 0;
  for (const glm::vec4& c : one.color) red += c.r, blue += c.b;
  EXPECT_FLOAT_EQ(red, 1.0f);  // set 0 only: one pixel
  EXPECT_FLOAT_EQ(blue, 0.0f);
  o.passes = 2;
  const Image two = render(s, o).image;
  red = blue = 0;
  for (const glm::vec4& c : two.color) red += c.r, blue += c.b;
  EXPECT_FLOAT_EQ(red, 0.5f);
  EXPECT_FLOAT_EQ(blue, 0.5f);
}

TEST(ParticleBasedRenderer, OneBigSetIsSharedOutAmongPasses) {
  PointObject p;
  const int n = 24;
  p.positions = Array<glm::vec3>(n * n);
  const float l = pixel_length_at_origin(n);
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x)  // one particle at the centre of every pixel
      p.positions[y * n + x] = {(float(x) + 0.5f - n / 2.0f) * l, (n / 2.0f - float(y) - 0.5f) * l,
                                0};
  p.size = 1e-4f;
  const Scene s = one_object(p, {}, n);
  RenderOptions o;
  o.passes = 4;
  const Image img = render(s, o).image;
  // Each particle is drawn in exactly one of the four passes.
  for (const glm::vec4& c : img.color) ASSERT_FLOAT_EQ(c.r, 0.25f);
  RenderOptions one;
  one.passes = 1;
  for (const glm::vec4& c : render(s, one).image.color) ASSERT_FLOAT_EQ(c.r, 1.0f);
}

TEST(ParticleBasedRenderer, SizeFollowsPerspectiveAndIsAtLeastOnePixel) {
  PointObject p;
  p.positions = Array<glm::vec3>({{0, 0, 0}});
  p.size = 10.0f * pixel_length_at_origin(64);  // ten pixels wide at the origin
  RenderOptions o;
  o.passes = 1;
  const int at_origin = lit_pixels(render(one_object(p, {}, 64), o).image);
  EXPECT_NEAR(at_origin, 3.14159 * 25.0, 10.0);
  p.positions[0] = {0, 0, 5};  // half as far from the eye: twice the diameter
  const int nearer = lit_pixels(render(one_object(p, {}, 64), o).image);
  EXPECT_NEAR(double(nearer) / at_origin, 4.0, 0.4);
  p.size = 1e-6f;
  EXPECT_EQ(lit_pixels(render(one_object(p, {}, 64), o).image), 1);
}

TEST(ParticleBasedRenderer, SubpixelLevelAveragesSubpixels) {
  PointObject p;
  p.positions =
      Array<glm::vec3>({{0.1f * pixel_length_at_origin(8), 0.1f * pixel_length_at_origin(8), 0}});
  p.size = 1e-5f;
  p.color = {255, 255, 255};
  ParticleBasedRenderer::Params params;
  params.subpixel_level = 2;
  RenderOptions o;
  o.passes = 1;
  Scene s = one_object(p, params, 8);
  s.background = {0, 0, 0, 0};
  const Image img = render(s, o).image;
  float sum = 0.0f, alpha = 0.0f;
  for (const glm::vec4& c : img.color) sum += c.r, alpha += c.a;
  EXPECT_FLOAT_EQ(sum, 0.25f);  // one of four sub-pixels
  EXPECT_FLOAT_EQ(alpha, 0.25f);
}

TEST(ParticleBasedRenderer, LambertShadingNeedsNormalsALightAndTheModel) {
  PointObject p;
  p.positions = Array<glm::vec3>({{-1, 0, 0}, {1, 0, 0}});
  p.packed_normals = Array<std::uint32_t>({pack_normal({0, 0, 1}), pack_normal({1, 0, 0})});
  p.size = 1e-4f;
  p.color = {200, 200, 200};
  ParticleBasedRenderer::Params params;
  params.shading.model = ShadingModel::Lambert;
  Scene s = one_object(p, params);
  s.lights.push_back(Light{});  // travels along -z: lights the first normal fully
  RenderOptions o;
  o.passes = 1;
  std::vector<float> lit;
  for (const glm::vec4& c : render(s, o).image.color)
    if (c.r > 0.0f) lit.push_back(c.r);
  ASSERT_EQ(lit.size(), 2u);
  const float facing = std::max(lit[0], lit[1]), grazing = std::min(lit[0], lit[1]);
  EXPECT_NEAR(facing, 200.0f / 255.0f, 0.01f);          // ambient 0.3 + diffuse 0.7
  EXPECT_NEAR(grazing, 0.3f * 200.0f / 255.0f, 0.01f);  // ambient only
  s.lights.clear();
  for (const glm::vec4& c : render(s, o).image.color)
    if (c.r > 0.0f) {
      EXPECT_NEAR(c.r, 200.0f / 255.0f, 1e-6f);
    }
}

TEST(ParticleBasedRenderer, SameBytesForAnyThreadCountAndTileSize) {
  const StructuredVolumeObject v = marschner_lobb(24);
  TransferFunction tf;
  tf.set_opacities({{0.0f, 0.0f}, {0.5f, 0.0f}, {0.8f, 0.5f}, {1.0f, 0.2f}});
  ParticleSamplingParams mp;
  mp.repetitions = 4;
  mp.shading = true;
  const Camera cam = test::view_of(v, 96);
  PointObject p = cell_by_cell_sampling(ParticleSampler::Metropolis, v, tf, cam, mp);
  ParticleBasedRenderer::Params params;
  params.shading.model = ShadingModel::Lambert;
  Scene s;
  s.add(make_object(std::move(p)), std::make_shared<ParticleBasedRenderer>(params));
  s.camera = cam;
  s.lights.push_back(Light{});
  RenderOptions o;
  o.passes = 4;
  o.threading.threads = 1;
  const auto ref = test::render_bytes(s, o);
  for (int t : {2, 3})
    for (int tile : {7, 16, 32}) {
      o.threading.threads = t;
      o.tile_size = tile;
      EXPECT_EQ(test::render_bytes(s, o), ref) << t << " threads, tile " << tile;
    }
}

// The renderer keeps its bins' storage (and a big set's pass order) between
// frames: drawing another object, pass count or subpixel level in between must
// not change an image.
TEST(ParticleBasedRenderer, ScratchKeptBetweenFramesChangesNoImage) {
  const StructuredVolumeObject v = marschner_lobb(20);
  TransferFunction tf;
  tf.set_opacities({{0.0f, 0.0f}, {0.5f, 0.0f}, {0.8f, 0.5f}, {1.0f, 0.2f}});
  const Camera cam = test::view_of(v, 64);
  ParticleSamplingParams mp;
  auto a = make_object(cell_by_cell_sampling(ParticleSampler::Uniform, v, tf, cam, mp));
  mp.seed = 5;
  mp.repetitions = 3;
  auto b = make_object(cell_by_cell_sampling(ParticleSampler::Metropolis, v, tf, cam, mp));
  auto draw = [&](std::shared_ptr<const Object> obj, std::shared_ptr<ParticleBasedRenderer> r,
                  std::uint32_t passes) {
    Scene s;
    s.add(obj, r);
    s.camera = cam;
    RenderOptions o;
    o.passes = passes;
    o.threading.threads = 2;
    return test::render_bytes(s, o);
  };
  auto fresh = [] { return std::make_shared<ParticleBasedRenderer>(); };
  const auto a4 = draw(a, fresh(), 4), a2 = draw(a, fresh(), 2), a1 = draw(a, fresh(), 1);
  const auto b3 = draw(b, fresh(), 3);
  ASSERT_NE(a4, a2);
  const auto shared = fresh();
  for (int round = 0; round < 2; ++round) {
    EXPECT_EQ(draw(a, shared, 4), a4) << round;
    EXPECT_EQ(draw(a, shared, 2), a2) << round;  // one big set: another pass order
    EXPECT_EQ(draw(b, shared, 3), b3) << round;
    EXPECT_EQ(draw(a, shared, 1), a1) << round;
  }
}

// The renderer draws an unshaded particle's colour c / 255 without the
// 8-bit round trip a shaded colour takes: exact only because to_unorm8 gives
// every 8-bit value back.
TEST(ParticleBasedRenderer, EightBitColoursSurviveTheRoundTrip) {
  for (int c = 0; c < 256; ++c)
    EXPECT_EQ(int(to_unorm8(float(std::uint8_t(c)) * (1.0f / 255.0f))), c);
}

TEST(ParticleBasedRenderer, RejectsOtherObjectsAndBadParameters) {
  FrameContext f;
  const CameraFrame cam(front_camera(8));
  f.camera = &cam;
  EXPECT_THROW(ParticleBasedRenderer().prepare(Object(PolygonObject{}), f), Error);
  ParticleBasedRenderer::Params p;
  p.subpixel_level = 0;
  EXPECT_THROW(ParticleBasedRenderer(p).prepare(Object(PointObject{}), f), Error);
}

// A pass is splatted in begin_pass; its tiles then only read. A tile of a
// pass that was not begun is an error, except for an empty pass.
TEST(ParticleBasedRenderer, TilesOfAPassNeedItsBeginPass) {
  PointObject p;
  p.positions = Array<glm::vec3>({{0, 0, 0}, {0.5f, 0, 0}});
  p.set_offsets = Array<std::uint64_t>({0, 1, 1, 2});  // set 1 is empty
  p.size = 1e-4f;
  const Object o(p);
  const CameraFrame cam(front_camera(8));
  FrameContext f;
  f.camera = &cam;
  f.tile_size = 8;
  const std::unique_ptr<Drawable> d = ParticleBasedRenderer().prepare(o, f);
  PassBuffer buffer(8, 8);
  const Tile tile = TileGrid{8, 8, 8}.tile(0);
  EXPECT_THROW(d->render_tile(TileContext{tile, 0}, buffer), Error);
  d->begin_pass(0, f.threading);
  d->render_tile(TileContext{tile, 0}, buffer);
  int drawn = 0;
  for (float z : buffer.depth) drawn += std::isfinite(z) ? 1 : 0;
  EXPECT_EQ(drawn, 1);
  PassBuffer empty(8, 8);
  d->render_tile(TileContext{tile, 1}, empty);  // the empty set draws nothing
  for (float z : empty.depth) EXPECT_FALSE(std::isfinite(z));
  EXPECT_THROW(d->render_tile(TileContext{tile, 2}, buffer), Error);
}

TEST(PackedNormal, RoundTripsWithinATinyAngle) {
  for (int i = 0; i < 5000; ++i) {
    const float a = to_unit_float(mix64(2 * i)) * 2.0f - 1.0f;
    const float b = to_unit_float(mix64(2 * i + 1)) * 6.2831853f;
    const float r = std::sqrt(1.0f - a * a);
    const glm::vec3 n(r * std::cos(b), r * std::sin(b), a);
    const std::uint32_t code = pack_normal(n);
    ASSERT_NE(code, kNoPackedNormal);
    EXPECT_GT(glm::dot(unpack_normal(code), n), 0.99999f);
  }
  EXPECT_EQ(pack_normal(glm::vec3(0.0f)), kNoPackedNormal);
  EXPECT_EQ(pack_normal(glm::vec3(std::nanf(""))), kNoPackedNormal);
  EXPECT_EQ(unpack_normal(kNoPackedNormal), glm::vec3(0.0f));
}

// The inline quantiser against the libm form it replaces, over every
// half-way point of the 16-bit grid (and its float neighbours), the ends,
// signed zeros, values beyond the clamp and hashed values.
TEST(PackedNormal, QuantiserMatchesLibm) {
  constexpr float kSteps = 65534.0f;
  auto libm = [](float v) {
    v = std::fmin(std::fmax(v, -1.0f), 1.0f);
    return std::uint32_t(std::lround((v * 0.5f + 0.5f) * kSteps)) + 1u;
  };
  std::size_t checked = 0;
  auto check = [&](float v) {
    ASSERT_EQ(detail::quantize_octahedral<16>(v), libm(v)) << v;
    ++checked;
  };
  for (int k = 0; k <= 65534; ++k) {
    // v whose w lands at or next to k + 0.5 (the rounding boundary).
    const float v = ((float(k) + 0.5f) / kSteps - 0.5f) * 2.0f;
    check(v);
    check(std::nextafter(v, 2.0f));
    check(std::nextafter(v, -2.0f));
  }
  for (float v : {-1.0f, 1.0f, 0.0f, -0.0f, -1.5f, 1.5f, 1e30f, -1e30f, 1e-30f, -1e-30f})
    check(v);
  for (int i = 0; i < 100000; ++i) check(to_unit_float(mix64(i)) * 2.2f - 1.1f);
  EXPECT_GT(checked, 296000u);
}

}  // namespace
}  // namespace tsubu
