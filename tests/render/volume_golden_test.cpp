// Golden images of the structured-volume renderers and their determinism
// across thread counts and tile sizes. Regenerate only on purpose:
//   TSUBU_WRITE_GOLDEN=1 build/tests/tsubu_tests --gtest_filter='GoldenVolume.*'
#include <gtest/gtest.h>

#include "render/volume_test_util.hpp"
#include "support/image_compare.hpp"
#include "support/test_scenes.hpp"
#include "tsubu/filter/analytic_volumes.hpp"

namespace tsubu {
namespace {

// The transfer function of the VTK peer (bench/peers/vtk_common.py).
TransferFunction peer_tf() {
  return TransferFunction(
      {{0.0f, {0.0f, 0.0f, 0.6f}}, {0.5f, {0.1f, 0.9f, 0.2f}}, {1.0f, {1.0f, 0.1f, 0.0f}}},
      {{0.0f, 0.0f}, {0.4f, 0.0f}, {0.5f, 0.08f}, {0.6f, 0.0f}, {0.8f, 0.0f}, {1.0f, 0.5f}});
}

Scene ml_scene(bool stochastic, bool shaded, int px) {
  VolumeRenderParams p;
  p.transfer_function = peer_tf();
  p.step_voxels = 0.5f;
  if (shaded) {
    p.shading.model = ShadingModel::BlinnPhong;
    p.shading.specular = 0.2f;
  }
  std::shared_ptr<const Renderer> r;
  if (stochastic)
    r = std::make_shared<StochasticUniformGridRenderer>(p);
  else
    r = std::make_shared<RayCastingRenderer>(p);
  const auto v = marschner_lobb(41);
  Camera cam = Camera::look_at_bounds(v.bounds(), {1.0f, -1.6f, 0.9f}, px, px);
  cam.up = {0, 0, 1};
  Scene s = test::volume_scene(v, r, cam);
  s.background = {0.1f, 0.1f, 0.15f, 1.0f};
  Light l;
  l.direction = glm::normalize(glm::vec3(-1.0f, 1.2f, -1.0f));
  s.lights.push_back(l);
  return s;
}

TEST(GoldenVolume, MarschnerLobbExact) {
  EXPECT_TRUE(test::matches_golden(test::render_once(ml_scene(false, false, 96)).image,
                                   "volume_ml_exact_96"));
}
TEST(GoldenVolume, MarschnerLobbShaded) {
  EXPECT_TRUE(test::matches_golden(test::render_once(ml_scene(false, true, 96)).image,
                                   "volume_ml_shaded_96"));
}
TEST(GoldenVolume, MarschnerLobbStochastic) {
  EXPECT_TRUE(test::matches_golden(test::render_once(ml_scene(true, false, 64), 64, 2).image,
                                   "volume_ml_stochastic_64"));
}

TEST(VolumeDeterminism, SameBytesForAnyThreadCountAndTileSize) {
  for (bool stochastic : {false, true}) {
    const Scene s = ml_scene(stochastic, true, 40);
    const auto ref = test::render_once(s, 6, 1, 16).image.to_rgba8();
    for (int threads : {1, 2, 3})
      for (int tile : {7, 16, 64}) {
        RenderOptions o;
        o.mode = RenderMode::Stochastic;  // the renderers' own passes, not exact fusion
        o.passes = 6;
        o.threading.threads = threads;
        o.tile_size = tile;
        EXPECT_EQ(test::render_bytes(s, o), ref) << threads << " threads, tile " << tile;
      }
  }
}

}  // namespace
}  // namespace tsubu
