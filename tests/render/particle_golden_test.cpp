// Golden image of particle-based volume rendering: a Marschner-Lobb volume
// turned into 16 particle sets by Metropolis sampling, shaded, 16 passes.
#include <gtest/gtest.h>

#include "support/image_compare.hpp"
#include "support/mapper_volumes.hpp"
#include "tsubu/filter/analytic_volumes.hpp"
#include "tsubu/mapper/cell_by_cell_sampling.hpp"
#include "tsubu/render/particle_based_renderer.hpp"
#include "tsubu/scene/stochastic_rendering_compositor.hpp"

namespace tsubu {
namespace {

TEST(Golden, ParticlesMarschnerLobb128) {
  const StructuredVolumeObject v = marschner_lobb(41);
  TransferFunction tf = TransferFunction::preset(ColorMapPreset::Rainbow);
  tf.set_opacities({{0.0f, 0.0f}, {0.4f, 0.0f}, {0.5f, 0.6f}, {0.6f, 0.0f}, {1.0f, 0.0f}});
  const Camera cam = test::view_of(v, 128);
  ParticleSamplingParams mp;
  mp.repetitions = 16;
  mp.shading = true;
  mp.seed = 7;
  mp.step = v.spacing.x;  // the ray-caster step of one voxel
  Scene s;
  s.add(make_object(cell_by_cell_sampling(ParticleSampler::Metropolis, v, tf, cam, mp)),
        std::make_shared<ParticleBasedRenderer>(
            ParticleBasedRenderer::Params{1, 1.0f, Shading{ShadingModel::Lambert}}));
  s.camera = cam;
  s.lights.push_back(Light{LightType::Directional, {}, {-0.3f, -0.5f, -1.0f}});
  RenderOptions o;
  o.passes = 16;
  EXPECT_TRUE(test::matches_golden(render(s, o).image, "particles_ml_128"));
}

}  // namespace
}  // namespace tsubu
