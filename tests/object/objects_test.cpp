#include <gtest/gtest.h>

#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "object/validate_util.hpp"
#include "tsubu/object/object.hpp"

namespace tsubu {
namespace {

// The message of the first broken invariant, or "" when the object is sound.
template <class T>
std::string problem(const T& o) {
  const Validation v = o.validate();
  return v ? v->message() : std::string();
}

TEST(PointObject, ValidatesCountsAndSets) {
  PointObject p;
  p.positions = Array<glm::vec3>{{0, 0, 0}, {1, 1, 1}, {2, 0, 0}};
  EXPECT_EQ(problem(p), "");
  p.colors = Array<glm::u8vec3>{{1, 2, 3}};
  EXPECT_EQ(problem(p), "colors has 1 entries, expected 0 or 3");
  p.colors = {};
  p.set_offsets = Array<std::uint64_t>{0, 2, 2};
  EXPECT_EQ(problem(p), "the last set offset (2) must equal the point count (3)");
  p.set_offsets = Array<std::uint64_t>{0, 2, 3};
  EXPECT_EQ(problem(p), "");
  EXPECT_EQ(p.set_count(), 2u);
  p.positions[1].y = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(problem(p), "positions[1] is not finite");
}

TEST(PointObject, BoundsFollowXform) {
  PointObject p;
  p.positions = Array<glm::vec3>{{0, 0, 0}, {1, 2, 3}};
  p.xform = glm::translate(glm::mat4(1.0f), glm::vec3(10, 0, 0));
  const Bounds b = p.bounds();
  EXPECT_EQ(b.min, glm::vec3(10, 0, 0));
  EXPECT_EQ(b.max, glm::vec3(11, 2, 3));
}

TEST(Objects, CopySharesCloneDoesNot) {
  PolygonObject m;
  m.positions = Array<glm::vec3>{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  m.triangles = Array<glm::uvec3>{{0, 1, 2}};
  PolygonObject shallow = m;
  PolygonObject deep = m.clone();
  m.positions[0].x = 5.0f;
  EXPECT_EQ(shallow.positions[0].x, 5.0f);
  EXPECT_EQ(deep.positions[0].x, 0.0f);
}

TEST(LineObject, ValidatesConnections) {
  LineObject l;
  l.type = LineType::Segment;
  l.positions = Array<glm::vec3>{{0, 0, 0}, {1, 0, 0}};
  l.connections = Array<std::uint32_t>{0, 1, 1};
  EXPECT_EQ(problem(l), "connections must hold pairs, has 3 entries");
  l.connections = Array<std::uint32_t>{0, 2};
  EXPECT_EQ(problem(l), "connections[1] = 2 is out of range (2 vertices)");
  l.connections = Array<std::uint32_t>{0, 1};
  l.color_binding = ColorBinding::Primitive;
  l.colors = Array<glm::u8vec3>{{1, 1, 1}, {2, 2, 2}};
  EXPECT_EQ(problem(l), "colors has 2 entries, expected 1");
  l.colors = Array<glm::u8vec3>{{1, 1, 1}};
  EXPECT_EQ(problem(l), "");
}

TEST(PolygonObject, ValidatesIndicesBindingsAndOpacity) {
  PolygonObject m;
  m.positions = Array<glm::vec3>{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  m.triangles = Array<glm::uvec3>{{0, 1, 3}};
  EXPECT_EQ(problem(m), "triangles[0] refers to vertex 3, but there are 3 vertices");
  m.triangles = Array<glm::uvec3>{{0, 1, 2}};
  m.opacity_binding = ColorBinding::Vertex;
  m.opacities = Array<float>{1.0f, 0.5f, 2.0f};
  EXPECT_EQ(problem(m), "opacities[2] is outside [0, 1]");
  m.opacities[2] = 1.0f;
  EXPECT_EQ(problem(m), "");
  EXPECT_FALSE(m.is_opaque());
  m.normal_binding = NormalBinding::Face;
  EXPECT_EQ(problem(m), "normals has 0 entries, expected 1 (per face)");
}

TEST(StructuredVolumeObject, ValidatesGridKinds) {
  StructuredVolumeObject v;
  v.dims = {2, 2, 0};
  EXPECT_EQ(problem(v), "dims must be positive in every axis, got 2x2x0");
  v.dims = {2, 2, 2};
  v.values = Array<std::uint16_t>(7);
  EXPECT_EQ(problem(v), "values has 7 entries, expected 8 (nodes x veclen)");
  v.values = Array<std::uint16_t>(8, 3);
  EXPECT_EQ(problem(v), "");
  v.spacing.y = 0.0f;
  EXPECT_EQ(problem(v), "spacing must be finite and positive in every axis");
  v.spacing.y = 1.0f;
  v.grid = GridType::Rectilinear;
  v.coords[0] = Array<float>{0, 1};
  v.coords[1] = Array<float>{0, 1};
  v.coords[2] = Array<float>{1, 1};
  EXPECT_EQ(problem(v), "coords[2] must increase strictly (at 1)");
  v.coords[2] = Array<float>{1, 3};
  EXPECT_EQ(problem(v), "");
  EXPECT_EQ(v.bounds().max, glm::vec3(1, 1, 3));
  v.grid = GridType::Curvilinear;
  EXPECT_EQ(problem(v), "points has 0 entries, expected 8");
}

TEST(StructuredVolumeObject, RangeFromDataOrUser) {
  StructuredVolumeObject v;
  v.dims = {2, 1, 1};
  v.values = Array<float>{-1.0f, 4.0f};
  EXPECT_EQ(v.range().min, -1.0);
  EXPECT_EQ(v.range().max, 4.0);
  v.value_range = ValueRange{0.0, 10.0};
  EXPECT_EQ(v.range().max, 10.0);
}

TEST(UnstructuredVolumeObject, ValidatesCellsAndMixed) {
  UnstructuredVolumeObject u;
  u.positions = Array<glm::vec3>{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 1}};
  u.connectivity = Array<std::uint32_t>{0, 1, 2, 3, 4};
  EXPECT_EQ(problem(u), "connectivity has 5 entries, not a multiple of 4 (tetrahedra)");
  u.connectivity = Array<std::uint32_t>{0, 1, 2, 9};
  EXPECT_EQ(problem(u), "connectivity[3] = 9 is out of range (5 nodes)");
  u.connectivity = Array<std::uint32_t>{0, 1, 2, 3};
  u.values = Array<float>(5, 1.0f);
  EXPECT_EQ(problem(u), "");
  EXPECT_EQ(u.cell_count(), 1u);
  u.cell_type = CellType::Mixed;
  u.connectivity = Array<std::uint32_t>{0, 1, 2, 3, 1, 2, 3, 4, 0};
  u.cell_types = Array<CellType>{CellType::Tetrahedra, CellType::Pyramid};
  u.cell_offsets = Array<std::uint64_t>{0, 4, 9};
  EXPECT_EQ(problem(u), "");
  EXPECT_EQ(u.cell_count(), 2u);
  EXPECT_EQ(u.cell(1).size(), 5u);
  u.cell_offsets = Array<std::uint64_t>{0, 4, 8};
  EXPECT_EQ(problem(u), "cell 1 (pyramid) needs 5 nodes");
}

TEST(Object, VariantHelpers) {
  PointObject p;
  p.positions = Array<glm::vec3>{{1, 2, 3}};
  const Object o = p;
  EXPECT_EQ(type_name(o), "PointObject");
  EXPECT_FALSE(validate(o).has_value());
  EXPECT_EQ(bounds_of(o).min, glm::vec3(1, 2, 3));
}

}  // namespace
}  // namespace tsubu

// PointObject's bounds and finite check sweep blocks of points in parallel
// and vectorised: the same answers as one plain loop, at sizes around the
// block and vector edges, with NaN and infinite coordinates anywhere.
TEST(ObjectSweeps, BoundsAndFiniteCheckMatchAPlainLoop) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  for (std::size_t n :
       {std::size_t(0), std::size_t(1), std::size_t(3), std::size_t(4), std::size_t(5),
        std::size_t(32767), std::size_t(32768), std::size_t(32769), std::size_t(100003)}) {
    tsubu::PointObject o;
    o.positions = tsubu::Array<glm::vec3>(n);
    std::uint32_t s = 12345;
    auto next = [&] {
      s = s * 1664525u + 1013904223u;
      return float(s >> 8) / float(1 << 24) * 200.0f - 100.0f;
    };
    for (auto& v : o.positions) v = {next(), next(), next()};
    tsubu::Bounds plain;
    for (const auto& v : o.positions) plain.extend(v);
    tsubu::Bounds b = o.bounds();
    EXPECT_EQ(b.min, plain.min) << n;
    EXPECT_EQ(b.max, plain.max) << n;
    EXPECT_FALSE(o.validate()) << n;
    if (n < 5) continue;
    // A NaN y and an infinite z late in the array: bounds skip the NaN and
    // take the infinity (as Bounds::extend), validation names the first.
    const std::size_t a = n - 2, c = n / 2;
    o.positions[a].y = nan;
    o.positions[c].z = -inf;
    plain = tsubu::Bounds{};
    for (const auto& v : o.positions) plain.extend(v);
    b = o.bounds();
    EXPECT_EQ(b.min, plain.min) << n;
    EXPECT_EQ(b.max, plain.max) << n;
    EXPECT_EQ(b.min.z, -inf) << n;
    const auto e = o.validate();
    ASSERT_TRUE(e) << n;
    EXPECT_NE(e->message().find("positions[" + std::to_string(c) + "]"), std::string::npos)
        << e->message();
  }
}

// The index check runs over blocks of 32768 in parallel: the first index out
// of range is named wherever it lies (in any block, the last element, several
// bad ones), as a plain loop would, for meshes, lines and triangles.
TEST(ObjectSweeps, FirstIndexOutOfRangeMatchesAPlainLoop) {
  using namespace tsubu;
  for (std::size_t count : {std::size_t(1), std::size_t(32767), std::size_t(32768),
                            std::size_t(32769), std::size_t(100003)}) {
    std::vector<std::uint32_t> idx(count);
    for (std::size_t i = 0; i < count; ++i) idx[i] = std::uint32_t((i * 7919u) % 1000u);
    EXPECT_EQ(detail::first_index_not_below(idx.data(), count, 1000), count) << count;
    EXPECT_EQ(detail::first_index_not_below(idx.data(), count, std::size_t(1) << 40), count);
    for (std::size_t bad : {count - 1, count / 2, std::size_t(0)}) {
      idx[bad] = 1000;
      EXPECT_EQ(detail::first_index_not_below(idx.data(), count, 1000), bad) << count;
    }
    EXPECT_EQ(detail::first_index_not_below(idx.data(), count, 1001), count) << count;
  }
  // Through the objects: a bad index in the third block of a large mesh, and a
  // later one that must not be named.
  UnstructuredVolumeObject u;
  u.positions = Array<glm::vec3>(10, glm::vec3(0.0f));
  u.connectivity = Array<std::uint32_t>(4 * 30000, 3u);
  u.connectivity[70001] = 10;
  u.connectivity[100000] = 11;
  EXPECT_EQ(problem(u), "connectivity[70001] = 10 is out of range (10 nodes)");
  PolygonObject m;
  m.positions = Array<glm::vec3>(5, glm::vec3(0.0f));
  m.triangles = Array<glm::uvec3>(20000, glm::uvec3(0, 1, 2));
  m.triangles[15000].z = 5;
  m.triangles[19999].x = 6;
  EXPECT_EQ(problem(m), "triangles[15000] refers to vertex 5, but there are 5 vertices");
  LineObject l;
  l.type = LineType::Segment;
  l.positions = Array<glm::vec3>(4, glm::vec3(0.0f));
  l.connections = Array<std::uint32_t>(40000, 1u);
  l.connections[39999] = 4;
  EXPECT_EQ(problem(l), "connections[39999] = 4 is out of range (4 vertices)");
}

// While a PositionSweepMemo is alive (the compositor keeps one per frame),
// validate() keeps the bounds of its sweep and bounds() of the same array
// takes them: the bytes of a sweep of its own, signed zeros included; another
// array of the same size, a non-finite one or a small one is swept again.
TEST(ObjectSweeps, MemoKeepsTheBoundsOfTheValidationSweep) {
  const std::size_t n = 100003;
  tsubu::PointObject o;
  o.positions = tsubu::Array<glm::vec3>(n);
  std::uint32_t s = 777;
  auto next = [&] {
    s = s * 1664525u + 1013904223u;
    const float v = float(s >> 8) / float(1 << 24) * 200.0f - 100.0f;
    return (s & 0x300u) == 0 ? ((s & 0x400u) ? -0.0f : 0.0f) : v;
  };
  for (auto& v : o.positions) v = {next(), next(), next()};
  const tsubu::Bounds plain = o.bounds();
  auto same_bytes = [](const tsubu::Bounds& a, const tsubu::Bounds& b) {
    return std::memcmp(&a, &b, sizeof a) == 0;
  };
  tsubu::PointObject copy = o.clone();
  {
    const tsubu::detail::PositionSweepMemo memo;
    ASSERT_FALSE(o.validate());
    EXPECT_TRUE(same_bytes(o.bounds(), plain));
    // Only a write the memo cannot see shows that the kept box is used.
    const glm::vec3 kept = o.positions[5];
    o.positions[5].x = 1000.0f;
    EXPECT_TRUE(same_bytes(o.bounds(), plain));
    o.positions[5] = kept;
    // A clone of the same size has its own storage: swept on its own.
    copy.positions[7].y = -500.0f;
    EXPECT_EQ(copy.bounds().min.y, -500.0f);
    // A non-finite array is not kept.
    copy.positions[9].z = std::numeric_limits<float>::infinity();
    EXPECT_TRUE(copy.validate());
    EXPECT_EQ(copy.bounds().max.z, std::numeric_limits<float>::infinity());
  }
  // Without the memo every call sweeps.
  o.positions[5].x = 1000.0f;
  EXPECT_EQ(o.bounds().max.x, 1000.0f);
}
