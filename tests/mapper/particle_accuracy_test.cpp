// Does particle-based rendering converge, and to the right thing?
#include <cmath>

#include <gtest/gtest.h>

#include "support/mapper_volumes.hpp"
#include "tsubu/filter/analytic_volumes.hpp"
#include "tsubu/mapper/cell_by_cell_sampling.hpp"
#include "tsubu/mapper/surface_particle_sampling.hpp"
#include "tsubu/render/particle_based_renderer.hpp"
#include "tsubu/scene/stochastic_rendering_compositor.hpp"

namespace tsubu {
namespace {

Image render_particles(PointObject p, const Camera& cam, std::uint32_t passes) {
  Scene s;
  s.add(make_object(std::move(p)), std::make_shared<ParticleBasedRenderer>());
  s.camera = cam;
  RenderOptions o;
  o.passes = passes;
  return render(s, o).image;
}

double rmse(const Image& a, const Image& b) { return std::sqrt(mse_rgb(a, b)); }

// A slab of constant opacity alpha, thickness T, seen face-on: a ray-caster
// with step dt composites 1 - (1 - alpha)^(T / dt). The particles must too.
TEST(ParticleAccuracy, ConstantSlabMatchesTheVolumeIntegral) {
  StructuredVolumeObject v;
  v.dims = {9, 9, 3};
  v.origin = {-1, -1, -0.2f};
  v.spacing = {0.25f, 0.25f, 0.2f};  // 2 x 2 x 0.4
  v.values = Array<float>(v.node_count(), 0.5f);
  v.value_range = ValueRange{0.0, 1.0};
  Camera cam;
  cam.eye = {0, 0, 8};
  cam.width = cam.height = 64;
  for (float alpha : {0.05f, 0.2f}) {
    TransferFunction tf;
    tf.set_constant_opacity(alpha);
    tf.set_colors({{0.0f, {1, 1, 1}}, {1.0f, {1, 1, 1}}});
    ParticleSamplingParams p;
    p.step = 0.1f;
    p.repetitions = 32;
    const Image img =
        render_particles(cell_by_cell_sampling(ParticleSampler::Uniform, v, tf, cam, p), cam, 32);
    const CameraFrame f(cam);
    const glm::vec3 c0 = f.project({-0.8f, 0.8f, 0}), c1 = f.project({0.8f, -0.8f, 0});
    double sum = 0.0;
    int n = 0;
    for (int y = int(c0.y); y < int(c1.y); ++y)
      for (int x = int(c0.x); x < int(c1.x); ++x, ++n) sum += img.color[y * 64 + x].r;
    const double exact = 1.0 - std::pow(1.0 - alpha, 0.4 / 0.1);
    EXPECT_NEAR(sum / n, exact, 0.03) << alpha;
  }
}

// Fusion: a semi-transparent surface in front of a semi-transparent volume,
// both as particles in one scene, composite as 1 - (1 - a_s)(1 - a_v)
// without any sorting.
TEST(ParticleAccuracy, SurfaceAndVolumeParticlesFuse) {
  StructuredVolumeObject v;
  v.dims = {9, 9, 3};
  v.origin = {-1, -1, -0.2f};
  v.spacing = {0.25f, 0.25f, 0.2f};
  v.values = Array<float>(v.node_count(), 0.5f);
  v.value_range = ValueRange{0.0, 1.0};
  PolygonObject sq;
  sq.positions = Array<glm::vec3>({{-1, -1, 0.5f}, {1, -1, 0.5f}, {1, 1, 0.5f}, {-1, 1, 0.5f}});
  sq.triangles = Array<glm::uvec3>({{0, 1, 2}, {0, 2, 3}});
  sq.opacity = 0.4f;
  Camera cam;
  cam.eye = {0, 0, 8};
  cam.width = cam.height = 64;
  TransferFunction tf;
  tf.set_constant_opacity(0.1f);
  tf.set_colors({{0.0f, {1, 1, 1}}, {1.0f, {1, 1, 1}}});
  const std::uint32_t passes = 48;
  ParticleSamplingParams vp;
  vp.step = 0.1f;
  vp.repetitions = passes;
  SurfaceParticleParams sp;
  sp.repetitions = passes;
  sp.object = 1;
  Scene s;
  s.add(make_object(cell_by_cell_sampling(ParticleSampler::Rejection, v, tf, cam, vp)),
        std::make_shared<ParticleBasedRenderer>());
  s.add(make_object(SurfaceParticleSampling(sp).exec(sq, cam)),
        std::make_shared<ParticleBasedRenderer>());
  s.camera = cam;
  RenderOptions o;
  o.passes = passes;
  const Image img = render(s, o).image;
  const CameraFrame f(cam);
  const glm::vec3 c0 = f.project({-0.7f, 0.7f, 0}), c1 = f.project({0.7f, -0.7f, 0});
  double sum = 0.0;
  int n = 0;
  for (int y = int(c0.y); y < int(c1.y); ++y)
    for (int x = int(c0.x); x < int(c1.x); ++x, ++n) sum += img.color[y * 64 + x].r;
  const double a_v = 1.0 - std::pow(0.9, 4.0);
  EXPECT_NEAR(sum / n, 1.0 - (1.0 - 0.4) * (1.0 - a_v), 0.03);
}

TEST(ParticleAccuracy, ErrorFallsWithRepetitions) {
  const StructuredVolumeObject v = marschner_lobb(24);
  TransferFunction tf = TransferFunction::preset(ColorMapPreset::Viridis);
  tf.set_opacities({{0.0f, 0.0f}, {0.45f, 0.0f}, {0.6f, 0.4f}, {0.8f, 0.0f}, {1.0f, 0.0f}});
  const Camera cam = test::view_of(v, 64);
  ParticleSamplingParams p;
  p.step = v.spacing.x;
  auto image = [&](std::uint32_t sets, std::uint64_t seed) {
    p.repetitions = sets;
    p.seed = seed;
    return render_particles(cell_by_cell_sampling(ParticleSampler::Rejection, v, tf, cam, p), cam,
                            sets);
  };
  const Image ref = image(256, 1000);
  const double e1 = rmse(image(1, 1), ref), e4 = rmse(image(4, 2), ref),
               e16 = rmse(image(16, 3), ref);
  EXPECT_GT(e1, 0.0);
  // Monte Carlo error falls as 1/sqrt(n): a factor 2 per 4x passes (and the
  // reference's own noise); allow down to 1.5.
  EXPECT_LT(e4, e1 / 1.5);
  EXPECT_LT(e16, e4 / 1.5);
}

}  // namespace
}  // namespace tsubu
