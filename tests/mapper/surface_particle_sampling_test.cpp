#include "tsubu/mapper/surface_particle_sampling.hpp"

#include <cmath>
#include <cstring>

#include <gtest/gtest.h>

#include "tsubu/mapper/particle_density.hpp"
#include "tsubu/render/particle_based_renderer.hpp"
#include "tsubu/scene/stochastic_rendering_compositor.hpp"

namespace tsubu {
namespace {

// A square [-1, 1]^2 at z = 0, two triangles, white.
PolygonObject square(float opacity) {
  PolygonObject p;
  p.positions = Array<glm::vec3>({{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}});
  p.triangles = Array<glm::uvec3>({{0, 1, 2}, {0, 2, 3}});
  p.opacity = opacity;
  return p;
}

Camera facing(int size) {
  Camera c;
  c.eye = {0, 0, 6};
  c.width = c.height = size;
  return c;
}

TEST(SurfaceParticleSampling, DensityFollowsTheFormulaAndCapsAtOne) {
  EXPECT_NEAR(surface_particle_density(0.5f, 0.1f), std::log(2.0) / 0.01, 1e-2);
  EXPECT_FLOAT_EQ(surface_particle_density(1.0f, 0.1f), 5.0f / 0.01f);
  EXPECT_TRUE(std::isfinite(surface_particle_density(0.99999999f, 0.1f)));
  EXPECT_EQ(surface_particle_density(0.0f, 0.1f), 0.0f);
  EXPECT_EQ(surface_particle_density(std::nanf(""), 0.1f), 0.0f);
  EXPECT_THROW(surface_particle_density(0.5f, 0.0f), Error);
}

TEST(SurfaceParticleSampling, CountMatchesAreaTimesDensity) {
  SurfaceParticleParams p;
  p.repetitions = 16;
  const SurfaceParticleSampling m(p);
  const Camera cam = facing(64);
  const float l = particle_length(square(0.4f).bounds(), glm::mat4(1.0f), cam);
  const double x = double(surface_particle_density(0.4f, l)) * 4.0;
  EXPECT_NEAR(m.expected_count(square(0.4f), cam), x, 1e-4 * x);
  const PointObject o = m.exec(square(0.4f), cam);
  ASSERT_FALSE(o.validate().has_value());
  for (std::uint32_t k = 0; k < 16; ++k) {
    const double n = double(o.set_offsets[k + 1] - o.set_offsets[k]);
    EXPECT_TRUE(n == std::floor(x) || n == std::floor(x) + 1.0);
  }
  for (const glm::vec3& q : o.positions)
    ASSERT_TRUE(std::abs(q.x) <= 1.0f && std::abs(q.y) <= 1.0f && q.z == 0.0f);
  EXPECT_EQ(SurfaceParticleSampling(p).exec(square(0.0f), cam).point_count(), 0u);
}

TEST(SurfaceParticleSampling, SameParticlesForAnyThreadCount) {
  SurfaceParticleParams p;
  p.repetitions = 3;
  p.shading = true;
  p.threading.threads = 1;
  const PointObject a = SurfaceParticleSampling(p).exec(square(0.7f), facing(96));
  p.threading.threads = 3;
  const PointObject b = SurfaceParticleSampling(p).exec(square(0.7f), facing(96));
  ASSERT_EQ(a.point_count(), b.point_count());
  EXPECT_EQ(std::memcmp(a.positions.data(), b.positions.data(), 12 * a.point_count()), 0);
  EXPECT_EQ(std::memcmp(a.packed_normals.data(), b.packed_normals.data(), 4 * a.point_count()), 0);
}

// The point of surface particles: rendered face-on and averaged over passes,
// a surface of opacity alpha covers alpha of its pixels.
TEST(SurfaceParticleSampling, RenderedCoverageIsTheOpacity) {
  for (float alpha : {0.2f, 0.5f, 0.9f}) {
    const int size = 64, passes = 32;
    SurfaceParticleParams p;
    p.repetitions = passes;
    const Camera cam = facing(size);
    Scene s;
    s.add(make_object(SurfaceParticleSampling(p).exec(square(alpha), cam)),
          std::make_shared<ParticleBasedRenderer>());
    s.camera = cam;
    RenderOptions o;
    o.passes = passes;
    const Image img = render(s, o).image;
    // Pixels well inside the square's image.
    const glm::vec3 c0 = CameraFrame(cam).project({-0.8f, 0.8f, 0}),
                    c1 = CameraFrame(cam).project({0.8f, -0.8f, 0});
    double sum = 0.0;
    int n = 0;
    for (int y = int(c0.y); y < int(c1.y); ++y)
      for (int x = int(c0.x); x < int(c1.x); ++x, ++n) sum += img.color[y * size + x].r;
    EXPECT_NEAR(sum / n, alpha, 0.03) << alpha;
  }
}

}  // namespace
}  // namespace tsubu
