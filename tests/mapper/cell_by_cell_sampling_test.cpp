#include "tsubu/mapper/cell_by_cell_sampling.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <initializer_list>
#include <map>
#include <tuple>

#include <gtest/gtest.h>

#include "support/mapper_volumes.hpp"
#include "tsubu/filter/analytic_volumes.hpp"
#include "tsubu/mapper/particle_density.hpp"
#include "tsubu/object/packed_normal.hpp"
#include "tsubu/object/packed_point.hpp"

namespace tsubu {
namespace {

using test::one_cell_volume;
using test::view_of;

constexpr ParticleSampler kSamplers[] = {ParticleSampler::Uniform, ParticleSampler::Metropolis,
                                         ParticleSampler::Rejection};

template <class T>
bool same_bytes(const Array<T>& a, const Array<T>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}
bool same_points(const PointObject& a, const PointObject& b) {
  return same_bytes(a.positions, b.positions) && same_bytes(a.colors, b.colors) &&
         same_bytes(a.packed_normals, b.packed_normals) &&
         same_bytes(a.packed_color_normals, b.packed_color_normals) &&
         same_bytes(a.set_offsets, b.set_offsets);
}

TransferFunction ramp_tf() {
  TransferFunction tf = TransferFunction::preset(ColorMapPreset::Viridis);
  tf.set_opacities({{0.0f, 0.0f}, {0.4f, 0.0f}, {0.7f, 0.6f}, {1.0f, 0.1f}});
  return tf;
}

// For each sampler and number of sets: a's particles (more than at_least)
// are b's, byte for byte.
void expect_same_particles(const StructuredVolumeObject& a, const StructuredVolumeObject& b,
                           const TransferFunction& tf, const Camera& cam, ParticleSamplingParams p,
                           std::initializer_list<std::uint32_t> sets, std::size_t at_least) {
  for (std::uint32_t n : sets)
    for (ParticleSampler s : kSamplers) {
      p.repetitions = n;
      const PointObject pa = cell_by_cell_sampling(s, a, tf, cam, p);
      EXPECT_GT(pa.point_count(), at_least);
      EXPECT_TRUE(same_points(pa, cell_by_cell_sampling(s, b, tf, cam, p)))
          << int(s) << " sets " << n;
    }
}

TEST(CellByCellSampling, IdenticalBytesForOneTwoAndThreeThreads) {
  const StructuredVolumeObject v = marschner_lobb(20);
  const TransferFunction tf = ramp_tf();
  // Three sets shaded (the cell-by-cell fill), and one set unshaded, plain
  // and compact (the uniform grid's fill by blocks of particles, whose
  // blocks are cut at the threads' chunk boundaries).
  struct Case {
    int repetitions;
    bool shading, compact;
  };
  for (const Case c : {Case{3, true, false}, Case{1, false, false}, Case{1, false, true}})
    for (ParticleSampler s : kSamplers) {
      ParticleSamplingParams p;
      p.repetitions = c.repetitions;
      p.shading = c.shading;
      p.compact = c.compact;
      p.seed = 9;
      p.threading.threads = 1;
      const PointObject one = cell_by_cell_sampling(s, v, tf, view_of(v, 64), p);
      ASSERT_GT(one.point_count(), 1000u);
      ASSERT_FALSE(one.validate().has_value());
      for (int t : {2, 3}) {
        p.threading.threads = t;
        EXPECT_TRUE(same_points(one, cell_by_cell_sampling(s, v, tf, view_of(v, 64), p)))
            << int(s) << " sets " << c.repetitions << " threads " << t;
      }
      p.seed = 10;  // and a different seed gives different particles
      EXPECT_FALSE(same_points(one, cell_by_cell_sampling(s, v, tf, view_of(v, 64), p)));
    }
}

TEST(CellByCellSampling, CountMatchesTheExpectedMean) {
  const StructuredVolumeObject v = marschner_lobb(24);
  const TransferFunction tf = ramp_tf();
  ParticleSamplingParams p;
  p.repetitions = 8;
  const Camera cam = view_of(v, 96);
  const double mean = expected_particle_count(v, tf, cam, p);
  ASSERT_GT(mean, 2000.0);
  for (ParticleSampler s : kSamplers) {
    const PointObject o = cell_by_cell_sampling(s, v, tf, cam, p);
    ASSERT_EQ(o.set_count(), 8u);
    // Each cell's count is floor(x) or floor(x) + 1: the total's variance is
    // below N/4 per set; allow 5 sigma of the 8-set sum.
    const double tol = 5.0 * std::sqrt(0.25 * mean * 8.0);
    EXPECT_NEAR(double(o.point_count()), 8.0 * mean, tol) << int(s);
    for (std::uint32_t k = 0; k < 8; ++k)
      EXPECT_NEAR(double(o.set_offsets[k + 1] - o.set_offsets[k]), mean, 5.0 * std::sqrt(mean));
  }
}

TEST(CellByCellSampling, ConstantOpacityCellGivesTheExpectedCount) {
  const StructuredVolumeObject v = one_cell_volume(0.5f, 0.5f, glm::vec3(0.3f));
  TransferFunction tf;
  tf.set_constant_opacity(0.3f);
  ParticleSamplingParams p;
  p.repetitions = 4000;
  const Camera cam = view_of(v, 200);
  const float l = particle_length(v.bounds(), v.xform, cam);
  const double x = double(particle_density(0.3f, l, p.step)) * 0.3 * 0.3 * 0.3;
  ASSERT_GT(x, 1.0);
  const PointObject o = cell_by_cell_sampling(ParticleSampler::Uniform, v, tf, cam, p);
  const double f = std::floor(x);
  for (std::uint32_t k = 0; k < p.repetitions; ++k) {
    const double n = double(o.set_offsets[k + 1] - o.set_offsets[k]);
    ASSERT_TRUE(n == f || n == f + 1.0) << n << " for x = " << x;
  }
  const double sigma = std::sqrt((x - f) * (1.0 - (x - f)) / p.repetitions);
  EXPECT_NEAR(double(o.point_count()) / p.repetitions, x, 5.0 * sigma + 1e-9);
  EXPECT_NEAR(o.size, l, 1e-6f);
  for (const glm::vec3& q : o.positions) {
    EXPECT_GE(q.x, 0.0f);
    EXPECT_LE(q.x, 0.3f);
  }
}

TEST(CellByCellSampling, OpacityOneGivesTheCapNotInfinity) {
  const StructuredVolumeObject v = one_cell_volume(0.5f, 0.5f, glm::vec3(0.2f));
  TransferFunction tf;
  tf.set_constant_opacity(1.0f);
  ParticleSamplingParams p;
  const Camera cam = view_of(v, 64);
  const float l = particle_length(v.bounds(), v.xform, cam);
  const double cap_count = 0.008 / (double(l) * l * l);
  const PointObject o = cell_by_cell_sampling(ParticleSampler::Rejection, v, tf, cam, p);
  EXPECT_NEAR(double(o.point_count()), cap_count, 1.0);
  for (const glm::vec3& q : o.positions) ASSERT_TRUE(std::isfinite(q.x + q.y + q.z));
}

TEST(CellByCellSampling, TransparentTransferFunctionGivesNoParticles) {
  const StructuredVolumeObject v = marschner_lobb(16);
  TransferFunction tf;
  tf.set_constant_opacity(0.0f);
  ParticleSamplingParams p;
  p.repetitions = 3;
  for (ParticleSampler s : kSamplers) {
    const PointObject o = cell_by_cell_sampling(s, v, tf, view_of(v, 64), p);
    EXPECT_EQ(o.point_count(), 0u);
    EXPECT_EQ(o.set_count(), 3u);
    EXPECT_FALSE(o.validate().has_value());
  }
}

TEST(CellByCellSampling, RejectionFollowsTheDensityUniformDoesNot) {
  // Values 0 at x = 0 and 1 at x = 1 with opacity rising with the value: the
  // density grows along x, so density-following particles lean to x = 1.
  const StructuredVolumeObject v = one_cell_volume(0.0f, 1.0f, glm::vec3(1.0f));
  TransferFunction tf;
  tf.set_opacities({{0.0f, 0.0f}, {1.0f, 0.5f}});
  ParticleSamplingParams p;
  p.repetitions = 50;
  auto mean_x = [&](ParticleSampler s) {
    const PointObject o = cell_by_cell_sampling(s, v, tf, view_of(v, 64), p);
    double m = 0.0;
    for (const glm::vec3& q : o.positions) m += q.x;
    return m / double(o.point_count());
  };
  EXPECT_NEAR(mean_x(ParticleSampler::Uniform), 0.5, 0.01);
  // rho = -ln(1 - x/2) / c: E[x] = int x rho / int rho = 0.6853.
  EXPECT_NEAR(mean_x(ParticleSampler::Rejection), 0.6853, 0.01);
  EXPECT_GT(mean_x(ParticleSampler::Metropolis), 0.53);
}

TEST(CellByCellSampling, NormalsOnlyWhenShadingIsAsked) {
  const StructuredVolumeObject v = marschner_lobb(12);
  ParticleSamplingParams p;
  const PointObject plain =
      cell_by_cell_sampling(ParticleSampler::Uniform, v, ramp_tf(), view_of(v, 64), p);
  EXPECT_TRUE(plain.packed_normals.empty());
  EXPECT_TRUE(plain.normals.empty());
  p.shading = true;
  const PointObject shaded =
      cell_by_cell_sampling(ParticleSampler::Uniform, v, ramp_tf(), view_of(v, 64), p);
  EXPECT_EQ(shaded.packed_normals.size(), shaded.point_count());
}

TEST(CellByCellSampling, RectilinearAndCurvilinearMatchTheUniformGrid) {
  const StructuredVolumeObject u = marschner_lobb(14);
  StructuredVolumeObject r = u, c = u;
  r.grid = GridType::Rectilinear;
  c.grid = GridType::Curvilinear;
  c.points = Array<glm::vec3>(u.node_count());
  for (int a = 0; a < 3; ++a) {
    r.coords[a] = Array<float>(u.dims[a]);
    for (unsigned i = 0; i < u.dims[a]; ++i) r.coords[a][i] = u.origin[a] + u.spacing[a] * float(i);
  }
  for (unsigned k = 0; k < u.dims.z; ++k)
    for (unsigned j = 0; j < u.dims.y; ++j)
      for (unsigned i = 0; i < u.dims.x; ++i)
        c.points[u.index(i, j, k)] = u.origin + u.spacing * glm::vec3(float(i), float(j), float(k));
  const TransferFunction tf = ramp_tf();
  ParticleSamplingParams p;
  const Camera cam = view_of(u, 64);
  const double e = expected_particle_count(u, tf, cam, p);
  EXPECT_NEAR(expected_particle_count(r, tf, cam, p), e, 1e-4 * e);
  EXPECT_NEAR(expected_particle_count(c, tf, cam, p), e, 1e-3 * e);
  const PointObject pu = cell_by_cell_sampling(ParticleSampler::Uniform, u, tf, cam, p);
  const PointObject pr = cell_by_cell_sampling(ParticleSampler::Uniform, r, tf, cam, p);
  EXPECT_EQ(pu.point_count(), pr.point_count());
  const PointObject pc = cell_by_cell_sampling(ParticleSampler::Metropolis, c, tf, cam, p);
  EXPECT_NEAR(double(pc.point_count()), e, 5.0 * std::sqrt(e));
}

// The generator skips cells whose eight corners all have zero density without
// loading them (per-row live spans). Isolated live voxels at row ends, volume
// corners and next to empty rows must still get their cells' particles: the
// expected count equals a brute-force sum over every cell, and a u8 volume (the
// tabulated, skipping path) gives the same particles as its float copy.
TEST(CellByCellSampling, EmptyCellSkippingKeepsEveryLiveCell) {
  StructuredVolumeObject v;
  v.dims = {12, 9, 7};
  v.spacing = {1.0f, 0.5f, 2.0f};
  Array<std::uint8_t> raw(v.node_count(), 0);
  const glm::uvec3 live[] = {{0, 0, 0}, {11, 8, 6}, {11, 3, 2}, {5, 0, 6}, {0, 8, 3}, {6, 4, 3}};
  for (const glm::uvec3& q : live) raw[v.index(q.x, q.y, q.z)] = 200;
  v.values = raw;
  v.value_range = ValueRange{0.0, 200.0};
  TransferFunction tf = TransferFunction::preset(ColorMapPreset::Viridis);
  tf.set_opacities({{0.0f, 0.0f}, {1.0f, 0.8f}});
  const Camera cam = view_of(v, 64);
  ParticleSamplingParams p;
  p.repetitions = 4;

  const Bounds local = v.bounds();
  const ParticleDensityTable rho(tf, particle_length(local, v.xform, cam, 1), p.step);
  double brute = 0.0;
  for (unsigned k = 0; k + 1 < v.dims.z; ++k)
    for (unsigned j = 0; j + 1 < v.dims.y; ++j)
      for (unsigned i = 0; i + 1 < v.dims.x; ++i) {
        double sum = 0.0;
        for (int n = 0; n < 8; ++n)
          sum +=
              rho.at(float(raw[v.index(i + (n & 1), j + ((n >> 1) & 1), k + (n >> 2))]) / 200.0f);
        brute += sum / 8.0 * (1.0 * 0.5 * 2.0);
      }
  ASSERT_GT(brute, 1.0);
  EXPECT_NEAR(expected_particle_count(v, tf, cam, p), brute, 1e-5 * brute);

  StructuredVolumeObject f = v;
  Array<float> as_float(v.node_count());
  for (std::size_t n = 0; n < as_float.size(); ++n) as_float[n] = float(raw[n]);
  f.values = as_float;
  // One set: the u8 count pass goes by runs of cells.
  expect_same_particles(v, f, tf, cam, p, {4u, 1u}, 0);
  // The same on a rectilinear grid with uneven spacing (cell volumes per cell).
  StructuredVolumeObject vr = v, fr = f;
  for (StructuredVolumeObject* r : {&vr, &fr}) {
    r->grid = GridType::Rectilinear;
    for (int a = 0; a < 3; ++a) {
      r->coords[a] = Array<float>(v.dims[a]);
      for (unsigned i = 0; i < v.dims[a]; ++i)
        r->coords[a][i] = v.spacing[a] * (float(i) + 0.3f * float(i % 3));
    }
  }
  expect_same_particles(vr, fr, tf, cam, p, {4u, 1u}, 0);
}

// The live spans of 8-bit volumes are found 16 nodes at a time where the
// transfer function is transparent exactly below some value: rows longer than
// 16 nodes with two live nodes each, at and around the 16-node boundaries and
// the row ends, transparent nonzero values around them, and empty rows give
// the particles of the float copy (found node by node).
TEST(CellByCellSampling, LiveSpansOfLongRowsKeepEveryLiveCell) {
  StructuredVolumeObject v;
  v.dims = {70, 6, 5};
  Array<std::uint8_t> raw(v.node_count(), 0);
  const unsigned xs[] = {0, 15, 16, 17, 31, 32, 47, 48, 63, 64, 69};
  for (unsigned k = 0; k < v.dims.z; ++k)
    for (unsigned j = 0; j < v.dims.y; ++j) {
      if ((j + k) % 4 == 3) continue;  // an empty row
      const unsigned x = xs[(j * 5 + k * 3) % 11];
      raw[v.index(x, j, k)] = 200;
      raw[v.index(xs[(j * 5 + k * 3 + 4) % 11], j, k)] = 200;
      raw[v.index(69 - x, j, k)] = (j + k) % 2 ? 50 : 0;  // transparent, not zero
      raw[v.index((x + 7) % 70, j, k)] = 50;
    }
  v.values = raw;
  v.value_range = ValueRange{0.0, 200.0};
  TransferFunction tf = TransferFunction::preset(ColorMapPreset::Viridis);
  tf.set_opacities({{0.0f, 0.0f}, {0.3f, 0.0f}, {1.0f, 0.8f}});
  StructuredVolumeObject f = v;
  Array<float> as_float(v.node_count());
  for (std::size_t n = 0; n < as_float.size(); ++n) as_float[n] = float(raw[n]);
  f.values = as_float;
  const Camera cam = view_of(v, 64);
  ParticleSamplingParams p;
  p.subpixel_level = 4.0f;
  EXPECT_NEAR(expected_particle_count(v, tf, cam, p), expected_particle_count(f, tf, cam, p),
              1e-6 * expected_particle_count(f, tf, cam, p));
  expect_same_particles(v, f, tf, cam, p, {1u, 3u}, 100);
}

// One set is generated apart from several (the count pass keeps each cell's
// count, 1, 2 or "3 or more", for the fill instead of a bit per cell); its
// particles are those of set 0 of a run with more sets, the same keys. Cells
// hold 0 to about 10 particles here, so every code is used, on a u8 volume
// (tabulated densities) and a float one, shaded and not (unshaded, the
// uniform sampler's one set goes by blocks of particles, uniform_block.hpp),
// with colours as bytes and packed in words.
TEST(CellByCellSampling, OneSetIsTheFirstSetOfSeveral) {
  const StructuredVolumeObject f = marschner_lobb(18);
  StructuredVolumeObject b = f;
  const Array<float>& fv = *f.values.get_if<float>();
  Array<std::uint8_t> raw(fv.size());
  for (std::size_t n = 0; n < raw.size(); ++n)
    raw[n] = std::uint8_t(std::lround(std::clamp(fv[n], 0.0f, 1.0f) * 255.0f));
  b.values = raw;
  b.value_range = ValueRange{0.0, 255.0};
  const TransferFunction tf = ramp_tf();
  for (int shading = 0; shading < 4; ++shading)
    for (const StructuredVolumeObject* v : {&f, static_cast<const StructuredVolumeObject*>(&b)}) {
      ParticleSamplingParams p;
      p.subpixel_level = 3.0f;
      p.shading = shading & 1;
      p.compact = shading & 2;
      p.seed = 5;
      const Camera cam = view_of(*v, 64);
      for (ParticleSampler s : kSamplers) {
        const PointObject one = cell_by_cell_sampling(s, *v, tf, cam, p);
        p.repetitions = 3;
        const PointObject three = cell_by_cell_sampling(s, *v, tf, cam, p);
        p.repetitions = 1;
        const std::size_t n = one.point_count();
        ASSERT_GT(n, 5000u);
        ASSERT_EQ(three.set_offsets[1], n) << int(s);
        // Particles per cell: 1, 2 and 3 or more all occur.
        std::map<glm::ivec3, int, bool (*)(const glm::ivec3&, const glm::ivec3&)> per_cell(
            [](const glm::ivec3& a, const glm::ivec3& c) {
              return std::tie(a.x, a.y, a.z) < std::tie(c.x, c.y, c.z);
            });
        for (const glm::vec3& q : one.positions)
          ++per_cell[glm::ivec3(glm::floor((q - v->origin) / v->spacing))];
        int seen[4] = {0, 0, 0, 0};
        for (const auto& [cell, count] : per_cell) ++seen[std::min(count, 3)];
        EXPECT_GT(seen[1], 0);
        EXPECT_GT(seen[2], 0);
        EXPECT_GT(seen[3], 0);
        EXPECT_EQ(std::memcmp(one.positions.data(), three.positions.data(), n * 12), 0) << int(s);
        ASSERT_EQ(one.colors.size(), p.compact ? 0u : n);
        ASSERT_EQ(one.packed_normals.size(), p.shading && !p.compact ? n : 0u);
        ASSERT_EQ(one.packed_color_normals.size(), p.compact ? n : 0u);
        EXPECT_EQ(std::memcmp(one.colors.data(), three.colors.data(), one.colors.size() * 3), 0)
            << int(s);
        EXPECT_EQ(std::memcmp(one.packed_normals.data(), three.packed_normals.data(),
                              one.packed_normals.size() * 4),
                  0)
            << int(s);
        EXPECT_EQ(std::memcmp(one.packed_color_normals.data(), three.packed_color_normals.data(),
                              one.packed_color_normals.size() * 4),
                  0)
            << int(s);
      }
    }
}

// compact: the same particles (positions, sets) as the default, colour and
// normal packed into one word per particle: 16 bytes per particle shaded.
TEST(CellByCellSampling, CompactPacksColourAndNormalInSixteenBytes) {
  const StructuredVolumeObject v = marschner_lobb(16);
  const TransferFunction tf = ramp_tf();
  ParticleSamplingParams p;
  p.shading = true;
  p.repetitions = 2;
  const PointObject a =
      cell_by_cell_sampling(ParticleSampler::Metropolis, v, tf, view_of(v, 48), p);
  p.compact = true;
  const PointObject b =
      cell_by_cell_sampling(ParticleSampler::Metropolis, v, tf, view_of(v, 48), p);
  ASSERT_GT(a.point_count(), 100u);
  ASSERT_FALSE(b.validate().has_value());
  EXPECT_TRUE(same_bytes(a.positions, b.positions));
  EXPECT_TRUE(same_bytes(a.set_offsets, b.set_offsets));
  EXPECT_TRUE(b.colors.empty());
  EXPECT_TRUE(b.packed_normals.empty());
  ASSERT_EQ(b.packed_color_normals.size(), b.point_count());
  const double bytes = double(b.positions.size() * sizeof(glm::vec3) +
                              b.packed_color_normals.size() * sizeof(std::uint32_t)) /
                       double(b.point_count());
  EXPECT_EQ(bytes, 16.0);
  for (std::size_t i = 0; i < a.point_count(); i += 7) {
    const std::uint32_t w = b.packed_color_normals[i];
    EXPECT_EQ(unpack_color(w), unpack_rgb565(pack_rgb565(a.colors[i])));
    const glm::vec3 na = unpack_normal(a.packed_normals[i]), nb = unpack_normal_of(w);
    if (glm::length(na) > 0.0f) {
      EXPECT_GT(glm::dot(na, nb), std::cos(1.0f * 3.14159f / 180.0f));
    }
  }
}

TEST(CellByCellSampling, LayeredIsRejectedForStructuredVolumes) {
  const StructuredVolumeObject v = marschner_lobb(8);
  EXPECT_THROW(cell_by_cell_sampling(ParticleSampler::Layered, v, ramp_tf(), view_of(v, 32), {}),
               Error);
}

TEST(CellByCellSampling, BadParametersThrow) {
  const StructuredVolumeObject v = marschner_lobb(8);
  ParticleSamplingParams p;
  p.step = 0.0f;
  EXPECT_THROW(cell_by_cell_sampling(ParticleSampler::Uniform, v, ramp_tf(), view_of(v, 32), p),
               Error);
  p.step = 0.5f;
  p.repetitions = 0;
  EXPECT_THROW(cell_by_cell_sampling(ParticleSampler::Uniform, v, ramp_tf(), view_of(v, 32), p),
               Error);
  p.repetitions = 1;
  p.max_particles = 10;
  EXPECT_THROW(cell_by_cell_sampling(ParticleSampler::Uniform, v, ramp_tf(), view_of(v, 256), p),
               Error);
}

}  // namespace
}  // namespace tsubu
