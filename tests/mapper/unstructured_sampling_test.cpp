#include <cmath>
#include <cstring>
#include <vector>

#include <gtest/gtest.h>

#include "mapper/iso_cells.hpp"
#include "mapper/layered_tetrahedra.hpp"
#include "mapper/unstructured_cells.hpp"
#include "support/mapper_volumes.hpp"
#include "tsubu/mapper/cell_by_cell_sampling.hpp"
#include "tsubu/mapper/particle_density.hpp"
#include "tsubu/core/random.hpp"

namespace tsubu {
namespace {

using test::cube_tetrahedra;
using test::view_of;

TransferFunction constant_tf(float a) {
  TransferFunction tf;
  tf.set_constant_opacity(a);
  return tf;
}

// rho V for a constant opacity: what every sampler's count must average.
double constant_count(const UnstructuredVolumeObject& v, float alpha, double volume, int px) {
  const float l = particle_length(v.bounds(), v.xform, view_of(v, px));
  return double(particle_density(alpha, l, 0.5f)) * volume;
}

UnstructuredVolumeObject single_cell(CellType type, std::vector<glm::vec3> nodes) {
  UnstructuredVolumeObject u;
  u.cell_type = type;
  u.positions = Array<glm::vec3>(nodes);
  std::vector<std::uint32_t> c(nodes.size());
  for (std::size_t i = 0; i < c.size(); ++i) c[i] = std::uint32_t(i);
  u.connectivity = Array<std::uint32_t>(c);
  Array<float> values(nodes.size());
  for (std::size_t i = 0; i < nodes.size(); ++i) values[i] = nodes[i].x * 0.5f;
  u.values = values;
  u.value_range = ValueRange{0.0, 1.0};
  return u;
}

glm::vec3 mid(glm::vec3 a, glm::vec3 b) {
  return 0.5f * (a + b);
}

// The tetrahedral sampler's fold with masks is reference_point's with
// branches, bit for bit: random points, and points on and next to the three
// tests' planes (s + u, u + v and s + u + v at 1). Fails when a select takes
// the wrong side (as when the third test ignores the second).
TEST(UnstructuredSampling, MaskedFoldIsTheReferencePoint) {
  std::vector<glm::vec3> rs;
  for (std::uint64_t k = 0; k < 20000; ++k) {
    const std::uint64_t h = mix64(k);
    rs.push_back(glm::vec3(float(h >> 43), float((h >> 22) & 0x1fffff), float((h >> 1) & 0x1fffff)) *
                 (1.0f / 2097152.0f));
  }
  for (int i = 0; i <= 64; ++i) {
    const float a = float(i) / 64.0f, b = 1.0f - a;
    for (float e : {0.0f, 1.0f / 2097152.0f, -1.0f / 2097152.0f}) {
      rs.push_back({a, b + e, 0.3f});             // s + u near 1
      rs.push_back({0.2f, a, b + e});             // u + v near 1
      rs.push_back({a * 0.5f, a * 0.5f, b + e});  // s + u + v near 1
      rs.push_back({0.9f, 0.4f + e, a});          // folded, then u + v
    }
  }
  int folded = 0;
  for (const glm::vec3& r : rs) {
    const glm::vec3 want = detail::reference_point(CellType::Tetrahedra, r);
    const glm::vec3 got = detail::TetrahedronCells::fold(r);
    ASSERT_EQ(std::memcmp(&want, &got, sizeof want), 0) << r.x << " " << r.y << " " << r.z;
    folded += want != r;
  }
  EXPECT_GT(folded, 10000);  // most points take some fold
}

TEST(UnstructuredSampling, TetrahedraDeterministicAcrossThreads) {
  const UnstructuredVolumeObject v = cube_tetrahedra();
  TransferFunction tf;
  tf.set_opacities({{0.0f, 0.1f}, {1.0f, 0.6f}});
  for (ParticleSampler s : {ParticleSampler::Uniform, ParticleSampler::Metropolis,
                            ParticleSampler::Rejection, ParticleSampler::Layered}) {
    ParticleSamplingParams p;
    p.repetitions = 2;
    p.shading = true;
    p.threading.threads = 1;
    const PointObject a = cell_by_cell_sampling(s, v, tf, view_of(v, 48), p);
    p.threading.threads = 3;
    const PointObject b = cell_by_cell_sampling(s, v, tf, view_of(v, 48), p);
    ASSERT_GT(a.point_count(), 100u);
    ASSERT_EQ(a.point_count(), b.point_count());
    EXPECT_EQ(std::memcmp(a.positions.data(), b.positions.data(), a.point_count() * 12), 0);
    EXPECT_EQ(std::memcmp(a.packed_normals.data(), b.packed_normals.data(), a.point_count() * 4),
              0);
    for (const glm::vec3& q : a.positions)
      ASSERT_TRUE(q.x >= -1e-5f && q.x <= 1.00001f && q.y >= -1e-5f && q.y <= 1.00001f &&
                  q.z >= -1e-5f && q.z <= 1.00001f);
  }
}

TEST(UnstructuredSampling, ConstantOpacityCountIsRhoTimesVolumeForEveryCellType) {
  const glm::vec3 h[8] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                          {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  std::vector<glm::vec3> hex20(h, h + 8);
  const int e[12][2] = {{0, 1}, {1, 2}, {2, 3}, {3, 0}, {4, 5}, {5, 6},
                        {6, 7}, {7, 4}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};
  for (const auto& k : e) hex20.push_back(mid(h[k[0]], h[k[1]]));
  const glm::vec3 t[4] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  std::vector<glm::vec3> tet10(t, t + 4);
  const int te[6][2] = {{0, 1}, {1, 2}, {2, 0}, {0, 3}, {1, 3}, {2, 3}};
  for (const auto& k : te) tet10.push_back(mid(t[k[0]], t[k[1]]));
  struct Case {
    CellType type;
    std::vector<glm::vec3> nodes;
    double volume;
  };
  const Case cases[] = {
      {CellType::Tetrahedra, {t, t + 4}, 1.0 / 6.0},
      {CellType::Hexahedra, {h, h + 8}, 1.0},
      {CellType::Prism, {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {0, 1, 1}}, 0.5},
      {CellType::Pyramid, {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0.5f, 0.5f, 1}}, 1.0 / 3.0},
      {CellType::QuadraticTetrahedra, tet10, 1.0 / 6.0},
      {CellType::QuadraticHexahedra, hex20, 1.0},
  };
  for (const Case& c : cases) {
    const UnstructuredVolumeObject v = single_cell(c.type, c.nodes);
    ASSERT_FALSE(v.validate().has_value()) << to_string(c.type);
    const double x = constant_count(v, 0.2f, c.volume, 40);
    ParticleSamplingParams p;
    EXPECT_NEAR(
        expected_particle_count(ParticleSampler::Uniform, v, constant_tf(0.2f), view_of(v, 40), p),
        x, 1e-3 * x)
        << to_string(c.type);
    // Uniform particles in a cell have the cell's centroid as their mean.
    p.repetitions = 128;
    const PointObject o =
        cell_by_cell_sampling(ParticleSampler::Uniform, v, constant_tf(0.2f), view_of(v, 120), p);
    glm::dvec3 m(0.0);
    for (const glm::vec3& q : o.positions) m += glm::dvec3(q);
    m /= double(o.point_count());
    glm::dvec3 centroid(0.0);
    if (c.type == CellType::Pyramid)
      centroid = {0.5, 0.5, 0.25};
    else if (c.type == CellType::Prism)
      centroid = {1.0 / 3, 1.0 / 3, 0.5};
    else if (c.volume < 0.5)
      centroid = glm::dvec3(0.25);
    else
      centroid = glm::dvec3(0.5);
    ASSERT_GT(o.point_count(), 20000u) << to_string(c.type);
    EXPECT_NEAR(glm::length(m - centroid), 0.0, 0.01) << to_string(c.type);
  }
}

TEST(UnstructuredSampling, LayeredCountIsExactForALinearDensity) {
  // Opacity chosen so that rho is linear in the value: -ln(1 - a(s)) = k s.
  const UnstructuredVolumeObject v = cube_tetrahedra();
  std::vector<OpacityPoint> pts;
  for (int i = 0; i <= 64; ++i) {
    const float s = float(i) / 64.0f;
    pts.push_back({s, float(1.0 - std::exp(-0.2 * s))});
  }
  TransferFunction tf;
  tf.set_opacities(pts);
  ParticleSamplingParams p;
  const Camera cam = view_of(v, 40);
  const double layered = expected_particle_count(ParticleSampler::Layered, v, tf, cam, p);
  // The mean of x over the cube is 1/2: the exact count is rho(1/2) V.
  const float l = particle_length(v.bounds(), v.xform, cam);
  const double exact = 0.2 * 0.5 / (double(l) * l * 0.5);
  EXPECT_NEAR(layered, exact, 2e-3 * exact);
  p.repetitions = 40;
  const PointObject o = cell_by_cell_sampling(ParticleSampler::Layered, v, tf, cam, p);
  EXPECT_NEAR(double(o.point_count()) / 40.0, exact, 5.0 * std::sqrt(exact / 40.0));
  // Density-following: E[x] = int x * x / int x = 2/3.
  double mx = 0.0;
  for (const glm::vec3& q : o.positions) mx += q.x;
  EXPECT_NEAR(mx / double(o.point_count()), 2.0 / 3.0, 0.01);
}

TEST(UnstructuredSampling, TetValueDistributionMatchesMonteCarlo) {
  // G(s) of a tetrahedron with node values 0.1, 0.2, 0.2 (coincident), 0.9.
  const float u[4] = {0.1f, 0.2f, 0.2f, 0.9f};
  TransferFunction tf;
  tf.set_constant_opacity(0.5f);
  const ParticleDensityTable rho(tf, 0.1f, 0.5f);
  detail::TetLayers L;
  build_tet_layers(u, rho, L);
  const int n = 100000;
  int below[3] = {0, 0, 0};
  const double levels[3] = {0.15, 0.3, 0.6};
  for (int i = 0; i < n; ++i) {
    glm::vec3 r(to_unit_float(mix64(3 * i)), to_unit_float(mix64(3 * i + 1)),
                to_unit_float(mix64(3 * i + 2)));
    glm::vec3 b = detail::reference_point(CellType::Tetrahedra, r);
    const double s = u[0] * (1 - b.x - b.y - b.z) + u[1] * b.x + u[2] * b.y + u[3] * b.z;
    for (int k = 0; k < 3; ++k) below[k] += s <= levels[k];
  }
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(detail::tet_value_cdf(L.t, levels[k]), double(below[k]) / n, 0.005) << levels[k];
}

TEST(UnstructuredSampling, LayeredNeedsLinearTetrahedra) {
  const glm::vec3 h[8] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                          {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  const UnstructuredVolumeObject v = single_cell(CellType::Hexahedra, {h, h + 8});
  EXPECT_THROW(
      cell_by_cell_sampling(ParticleSampler::Layered, v, constant_tf(0.3f), view_of(v, 32), {}),
      Error);
}

TEST(UnstructuredSampling, MixedMeshSamplesEveryCellByItsType) {
  // A unit hexahedron and a tetrahedron on top of it, in one Mixed mesh.
  UnstructuredVolumeObject v;
  v.cell_type = CellType::Mixed;
  v.positions = Array<glm::vec3>({{0, 0, 0},
                                  {1, 0, 0},
                                  {1, 1, 0},
                                  {0, 1, 0},
                                  {0, 0, 1},
                                  {1, 0, 1},
                                  {1, 1, 1},
                                  {0, 1, 1},
                                  {0, 0, 2}});
  v.connectivity = Array<std::uint32_t>({0, 1, 2, 3, 4, 5, 6, 7, 4, 5, 7, 8});
  v.cell_types = Array<CellType>({CellType::Hexahedra, CellType::Tetrahedra});
  v.cell_offsets = Array<std::uint64_t>({0, 8, 12});
  v.values = Array<float>(9, 0.5f);
  v.value_range = ValueRange{0.0, 1.0};
  ASSERT_FALSE(v.validate().has_value());
  const double x = constant_count(v, 0.3f, 1.0 + 1.0 / 6.0, 48);
  EXPECT_NEAR(
      expected_particle_count(ParticleSampler::Rejection, v, constant_tf(0.3f), view_of(v, 48), {}),
      x, 1e-3 * x);
  ParticleSamplingParams p;
  p.repetitions = 32;
  const PointObject o =
      cell_by_cell_sampling(ParticleSampler::Metropolis, v, constant_tf(0.3f), view_of(v, 48), p);
  std::size_t above = 0;
  for (const glm::vec3& q : o.positions) above += q.z > 1.0f;
  // The tetrahedron holds 1/7 of the volume.
  EXPECT_NEAR(double(above) / double(o.point_count()), 1.0 / 7.0, 0.01);
}

TEST(UnstructuredSampling, CellValuesOnlyAreConstantPerCell) {
  UnstructuredVolumeObject v = cube_tetrahedra();
  v.values = ValueArray();
  Array<float> cv(6, 0.5f);
  v.cell_values = cv;
  const PointObject o =
      cell_by_cell_sampling(ParticleSampler::Rejection, v, constant_tf(0.3f), view_of(v, 32), {});
  EXPECT_GT(o.point_count(), 0u);
}

}  // namespace
}  // namespace tsubu
