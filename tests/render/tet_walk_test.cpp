// The per-ray walk through tetrahedra: the hard cases of the issue, each a
// named test, and the no-lost-ray test. The oracle is geometry: the summed
// segment lengths must equal the chord through the mesh.
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <span>

#include <gtest/gtest.h>

#include "render/tet_packet.hpp"
#include "render/tet_walk.hpp"
#ifdef TSUBU_WITH_TETGEN
#include "tsubu/filter/tetrahedralize.hpp"
#endif
#include "tet_test_meshes.hpp"

namespace tsubu {
namespace {

using detail::prepare_tet_mesh;
const Bounds kUnit{glm::vec3(0.0f), glm::vec3(1.0f)};

// A ray from far outside through point p along d.
void expect_chord(const detail::TetMesh& m, glm::vec3 p, glm::vec3 d, double tol = 2e-5,
                  bool node_values = true) {
  d = glm::normalize(d);
  const glm::vec3 o = p - 3.0f * d;
  const auto r = test::walk_ray(m, o, d);
  EXPECT_TRUE(r.ordered());
  EXPECT_FALSE(r.counters.truncated);
  EXPECT_NEAR(r.length(), test::chord(o, d, kUnit), tol)
      << "through " << p.x << "," << p.y << "," << p.z;
  // Contiguous: each segment starts where the previous ended, and node
  // values are continuous across faces (a linear field: v = a.p + b).
  for (std::size_t i = 1; i < r.segments.size(); ++i) {
    EXPECT_EQ(r.segments[i].t0, r.segments[i - 1].t1);
    if (node_values) {
      EXPECT_NEAR(r.segments[i].v0, r.segments[i - 1].v1, 1e-4);
    }
  }
}

TEST(TetWalk, RayThroughVertex) {
  const auto m = prepare_tet_mesh(test::cube_of_tets(5));
  // Interior nodes are shared by many tetrahedra; try several directions.
  for (std::uint64_t i = 0; i < 50; ++i)
    expect_chord(*m, glm::vec3(0.5f, 0.25f, 0.75f), test::random_direction(i));
  expect_chord(*m, glm::vec3(0.5f), glm::vec3(1, 1, 1));  // through a node along the cube diagonal
}

TEST(TetWalk, RayAlongEdge) {
  const auto m = prepare_tet_mesh(test::cube_of_tets(5));
  // Grid lines are tetrahedron edges (both splits); so are the 5-split's face diagonals.
  expect_chord(*m, glm::vec3(0.5f, 0.5f, 0.5f), glm::vec3(0, 0, 1));
  expect_chord(*m, glm::vec3(0.25f, 0.5f, 0.5f), glm::vec3(1, 0, 0));
  expect_chord(*m, glm::vec3(0.25f, 0.25f, 0.5f), glm::vec3(0, 1, 0));
  expect_chord(*m, glm::vec3(0.0f, 0.0f, 0.5f),
               glm::vec3(1, 1, 0));  // a face diagonal, on the boundary plane
  const auto six = prepare_tet_mesh(test::cube_of_tets(5, TetrahedraSplit::Six));
  expect_chord(*six, glm::vec3(0.5f), glm::vec3(1, 1, 1));
  expect_chord(*six, glm::vec3(0.5f), glm::vec3(0, 1, 1));
}

TEST(TetWalk, RayInFacePlane) {
  const auto m = prepare_tet_mesh(test::cube_of_tets(5));
  // The planes z = 0.5 and x = 0.25 hold faces of many cells.
  expect_chord(*m, glm::vec3(0.5f, 0.5f, 0.5f), glm::vec3(1, 0.3f, 0));
  expect_chord(*m, glm::vec3(0.25f, 0.4f, 0.6f), glm::vec3(0, 0.7f, -0.2f));
  // In a boundary plane the chord is ambiguous (0 or the full length); the
  // walk must not loop, lose order or produce NaN.
  const glm::vec3 d = glm::normalize(glm::vec3(1, 0.3f, 0));
  const auto r = test::walk_ray(*m, glm::vec3(0.5f, 0.5f, 0.0f) - 3.0f * d, d);
  EXPECT_TRUE(r.ordered());
  EXPECT_FALSE(r.counters.truncated);
  EXPECT_LE(r.length(), 2.0);
}

// An octahedron whose equator square is cut along one diagonal above and the
// other below, joined by a flat tetrahedron of the four equator nodes; its
// height is `h` (0: zero volume).
UnstructuredVolumeObject octahedron_with_flat_tet(float h) {
  UnstructuredVolumeObject v;
  v.positions = Array<glm::vec3>(
      {{0, 0, 0}, {1, 0, 0}, {1, 1, h}, {0, 1, 0}, {0.5f, 0.5f, 1}, {0.5f, 0.5f, -1}});
  // Upper pair on diagonal 0-2, lower pair on 1-3, the flat tet in between.
  v.connectivity =
      Array<std::uint32_t>({4, 0, 1, 2, 4, 0, 2, 3, 5, 0, 1, 3, 5, 1, 2, 3, 0, 1, 2, 3});
  Array<float> vals(6);
  for (std::size_t i = 0; i < 6; ++i) vals[i] = v.positions[i].z;
  v.values = vals;
  return v;
}

void expect_octahedron_chords(const detail::TetMesh& m) {
  EXPECT_TRUE(m.boundary_codes.size() == 8u);
  for (std::uint64_t i = 0; i < 200; ++i) {
    // Vertical rays through the square: two square pyramids of height 1.
    const float x = 0.2f + 0.6f * to_unit_float(mix64(3 * i)),
                y = 0.2f + 0.6f * to_unit_float(mix64(3 * i + 1));
    const double l1 = std::max(std::abs(x - 0.5),
                               std::abs(y - 0.5));  // the pyramids' height falls with the max norm
    const auto r = test::walk_ray(m, glm::vec3(x, y, 3.0f), glm::vec3(0, 0, -1));
    EXPECT_TRUE(r.ordered());
    EXPECT_FALSE(r.counters.truncated);
    EXPECT_NEAR(r.length(), 2.0 * (1.0 - 2.0 * l1), 1e-5) << x << "," << y;
  }
}

TEST(TetWalk, ZeroVolumeTetrahedron) {
  expect_octahedron_chords(*prepare_tet_mesh(octahedron_with_flat_tet(0.0f)));
}

TEST(TetWalk, SliverTetrahedron) {
  // A sliver: the fourth equator node lifted by 1e-6 (a tetrahedron of volume ~1e-7).
  const auto m = prepare_tet_mesh(octahedron_with_flat_tet(1e-6f));
  for (std::uint64_t i = 0; i < 200; ++i) {
    const float x = 0.3f + 0.4f * to_unit_float(mix64(5 * i)),
                y = 0.3f + 0.4f * to_unit_float(mix64(5 * i + 1));
    const auto r = test::walk_ray(*m, glm::vec3(x, y, 3.0f), glm::vec3(0, 0, -1));
    EXPECT_TRUE(r.ordered());
    EXPECT_FALSE(r.counters.truncated);
    const double l1 = std::max(std::abs(x - 0.5), std::abs(y - 0.5));
    EXPECT_NEAR(r.length(), 2.0 * (1.0 - 2.0 * l1), 2e-5);
  }
}

TEST(TetWalk, DuplicatedVertices) {
  // Nodes duplicated per cell: welded in preparation, so rays cross every face.
  const auto shared = test::cube_of_tets(4);
  UnstructuredVolumeObject dup = shared;
  std::vector<glm::vec3> p;
  std::vector<std::uint32_t> c;
  for (std::uint32_t n : shared.connectivity)
    c.push_back(std::uint32_t(p.size())), p.push_back(shared.positions[n]);
  dup.positions = Array<glm::vec3>(p);
  dup.connectivity = Array<std::uint32_t>(c);
  dup.values = ValueArray();
  dup.cell_values = Array<float>(shared.cell_count(), 1.0f);
  const auto m = prepare_tet_mesh(dup);
  for (std::uint64_t i = 0; i < 100; ++i)
    expect_chord(*m, glm::vec3(0.5f), test::random_direction(i + 1000), 2e-5, false);
}

TEST(TetWalk, InvertedCells) {
  // Every other tetrahedron negatively oriented: same segments.
  auto v = test::cube_of_tets(4);
  const auto ref = prepare_tet_mesh(v);
  UnstructuredVolumeObject inv = v.clone();
  for (std::size_t t = 0; t < inv.cell_count(); t += 2)
    std::swap(inv.connectivity[4 * t], inv.connectivity[4 * t + 1]);
  const auto m = prepare_tet_mesh(inv);
  for (std::uint64_t i = 0; i < 100; ++i) {
    const glm::vec3 d = test::random_direction(i + 77);
    const glm::vec3 o = glm::vec3(0.5f) - 3.0f * d;
    const auto a = test::walk_ray(*ref, o, d), b = test::walk_ray(*m, o, d);
    EXPECT_NEAR(a.length(), b.length(), 1e-5);
    EXPECT_EQ(a.segments.size(), b.segments.size());
    expect_chord(*m, glm::vec3(0.5f), d);
  }
}

TEST(TetWalk, SmallMeshFarFromOrigin) {
  // Cells of 1e-3 at 1e6: object-space floats cannot hold 1e-3 steps at 1e6
  // (the spacing of floats there is 0.0625), so such a mesh is given near its
  // own origin with an xform; in mesh space the walk is as accurate as at the
  // origin. Here the positions are at 1e3 + k * 1e-3 (float spacing 6e-5):
  // preparation recentres them, and chords stay accurate to 1e-8.
  const float s = 4e-3f;
  const glm::vec3 lo(1000.0f);
  const auto m =
      prepare_tet_mesh(test::cube_of_tets(5, TetrahedraSplit::Five, {1, 1, 1}, 0.0f, lo, s));
  const Bounds box{glm::vec3(m->bounds.min) + glm::vec3(m->origin),
                   glm::vec3(m->bounds.max) + glm::vec3(m->origin)};
  for (std::uint64_t i = 0; i < 200; ++i) {
    const glm::vec3 d = test::random_direction(i + 5);
    const glm::vec3 o = lo + glm::vec3(0.5f * s) - 0.01f * d;
    const auto r = test::walk_ray(*m, o, d);
    EXPECT_TRUE(r.ordered());
    // Both sides are computed from the same float nodes; the chord through
    // the (rounded) box is the reference.
    EXPECT_NEAR(r.length(), test::chord(o, d, box), 1e-6 * s + 2e-7);
  }
}

TEST(TetWalk, CameraInsideMesh) {
  const auto m = prepare_tet_mesh(test::cube_of_tets(5));
  const glm::vec3 eye(0.3f, 0.6f, 0.45f);
  const glm::vec3 e(glm::dvec3(eye) - m->origin);
  const std::vector<std::uint32_t> cell = m->locate_all(e);
  ASSERT_FALSE(cell.empty());
  for (std::uint64_t i = 0; i < 200; ++i) {
    const glm::vec3 d = test::random_direction(i + 9);
    const auto r = test::walk_ray(*m, eye, d, cell);
    EXPECT_TRUE(r.ordered());
    // From the eye to the box exit.
    Ray ray{eye, d, 0.0f, INFINITY};
    float t0, t1;
    ASSERT_TRUE(clip_ray_to_box(ray, kUnit, t0, t1));
    EXPECT_NEAR(r.length(), double(t1), 2e-5);
    ASSERT_FALSE(r.segments.empty());
    EXPECT_EQ(r.segments.front().t0, 0.0f);
    // The value at the eye is the linear field there.
    EXPECT_NEAR(r.segments.front().v0, glm::dot(glm::vec3(1, 2, 3), eye) + 0.5f, 1e-4);
  }
}

TEST(TetWalk, CameraOnFace) {
  const auto m = prepare_tet_mesh(test::cube_of_tets(5));
  // On an interior face (the plane x = 0.5 holds faces), on an interior edge
  // and node, and on the boundary face x = 0.
  for (const glm::vec3 eye : {glm::vec3(0.5f, 0.6f, 0.4f), glm::vec3(0.5f, 0.5f, 0.4f),
                              glm::vec3(0.5f), glm::vec3(0.0f, 0.4f, 0.6f)}) {
    const std::vector<std::uint32_t> cell = m->locate_all(glm::vec3(glm::dvec3(eye) - m->origin));
    ASSERT_GT(cell.size(), 1u);
    for (std::uint64_t i = 0; i < 100; ++i) {
      glm::vec3 d = test::random_direction(i + 31);
      if (eye.x == 0.0f) d.x = std::abs(d.x);  // into the mesh
      const auto r = test::walk_ray(*m, eye, d, cell);
      EXPECT_TRUE(r.ordered());
      Ray ray{eye, d, 0.0f, INFINITY};
      float t0, t1;
      ASSERT_TRUE(clip_ray_to_box(ray, kUnit, t0, t1));
      EXPECT_NEAR(r.length(), double(t1), 2e-5)
          << eye.x << " " << eye.y << " " << eye.z << " dir " << i;
    }
  }
}

// A 4x4x4-cell cube [0,1]^3 with cells removed: a tunnel along z through the
// middle (a hole) and a notch in one corner (non-convex). The oracle is the
// sum of the chords through the kept cells.
struct HoledCube {
  UnstructuredVolumeObject volume;
  std::vector<Bounds> kept;
};
HoledCube holed_cube() {
  HoledCube h;
  const unsigned n = 5;
  const auto full = test::cube_of_tets(n, TetrahedraSplit::Six);
  h.volume = full;
  std::vector<std::uint32_t> conn;
  const float s = 0.25f;
  std::size_t t = 0;
  for (unsigned k = 0; k < 4; ++k)
    for (unsigned j = 0; j < 4; ++j)
      for (unsigned i = 0; i < 4; ++i, t += 6) {
        const bool tunnel = (i == 1 || i == 2) && (j == 1 || j == 2);
        const bool notch = i == 3 && j == 3 && k >= 2;
        if (tunnel || notch) continue;
        for (std::size_t c = 0; c < 24; ++c) conn.push_back(full.connectivity[4 * t + c]);
        h.kept.push_back({glm::vec3(i, j, k) * s, glm::vec3(i + 1, j + 1, k + 1) * s});
      }
  h.volume.connectivity = Array<std::uint32_t>(conn);
  return h;
}
// The holed cube's volume with its node values, or with cell values instead.
UnstructuredVolumeObject holed_cube_volume(bool cell_values) {
  UnstructuredVolumeObject h = holed_cube().volume;
  if (cell_values) {
    h.values = ValueArray();
    Array<float> cv(h.cell_count());
    for (std::size_t i = 0; i < cv.size(); ++i) cv[i] = float(i % 11);
    h.cell_values = cv;
  }
  return h;
}

TEST(TetWalk, NonConvexMeshWithHoles) {
  const HoledCube h = holed_cube();
  const auto m = prepare_tet_mesh(h.volume);
  int multi_entry = 0;
  for (std::uint64_t i = 0; i < 2000; ++i) {
    const glm::vec3 d = test::random_direction(i + 400);
    const glm::vec3 p(to_unit_float(mix64(7 * i)), to_unit_float(mix64(7 * i + 1)),
                      to_unit_float(mix64(7 * i + 2)));
    const glm::vec3 o = p - 3.0f * d;
    double expected = 0.0;
    for (const Bounds& b : h.kept) expected += test::chord(o, d, b);
    const auto r = test::walk_ray(*m, o, d);
    EXPECT_TRUE(r.ordered());
    EXPECT_NEAR(r.length(), expected, 3e-5);
    multi_entry += r.counters.entries > 1;
  }
  EXPECT_GT(multi_entry, 200);  // many rays cross the tunnel or the notch
}

TEST(TetWalk, MixedCellTypes) {
  // Hexahedra, prisms and pyramids filling [0,1]^3: the lower half as two
  // prisms, the upper half as a hexahedron... simplest closed split: a
  // unit-cube hexahedron on top of two prisms, and pyramids are checked in
  // tet_mesh_test. Chords must add up through the cell-type boundaries.
  UnstructuredVolumeObject v;
  v.cell_type = CellType::Mixed;
  v.positions = Array<glm::vec3>({{0, 0, 0},
                                  {1, 0, 0},
                                  {1, 1, 0},
                                  {0, 1, 0},
                                  {0, 0, 0.5f},
                                  {1, 0, 0.5f},
                                  {1, 1, 0.5f},
                                  {0, 1, 0.5f},
                                  {0, 0, 1},
                                  {1, 0, 1},
                                  {1, 1, 1},
                                  {0, 1, 1},
                                  {0.5f, 0.5f, 0.5f}});
  // Bottom half: two prisms (triangles 0-1-2 and 0-2-3 extruded to z = .5);
  // top half: four pyramids around the cube [0,1]x[0,1]x[.5,1]? Use one
  // hexahedron split by a centre node into 6 pyramids would need face nodes;
  // here the top half is one hexahedron.
  v.connectivity =
      Array<std::uint32_t>({0, 1, 2, 4, 5, 6, 0, 2, 3, 4, 6, 7, 4, 5, 6, 7, 8, 9, 10, 11});
  v.cell_types = Array<CellType>({CellType::Prism, CellType::Prism, CellType::Hexahedra});
  v.cell_offsets = Array<std::uint64_t>({0, 6, 12, 20});
  v.cell_values = Array<float>({1.0f, 2.0f, 3.0f});
  ASSERT_FALSE(v.validate());
  const auto m = prepare_tet_mesh(v);
  // Top and sides of the hexahedron, sides and bottoms of the prisms, 2 triangles each quad.
  EXPECT_EQ(m->boundary_codes.size(), 2u + 8u + 8u + 2u);
  for (std::uint64_t i = 0; i < 300; ++i)
    expect_chord(*m, glm::vec3(0.5f, 0.4f, 0.45f), test::random_direction(i + 3), 2e-5, false);
}

// The walk's lanes (SSE2 on x86-64) against their scalar twin: every
// segment the same, bit for bit, on hashed rays through a mesh with a
// non-linear field, on rays through nodes, along edges and in face planes
// (where the tie-break decides), and from a start cell inside the mesh.
template <class Lanes>
std::vector<detail::TetSegment> walk_with(const detail::TetMesh& m, glm::vec3 o, glm::vec3 d,
                                          std::span<const std::uint32_t> start = {}) {
  std::vector<detail::TetSegment> out;
  detail::BasicTetWalker<Lanes>(m, glm::vec3(glm::dvec3(o) - m.origin), d)
      .walk(0.0f, INFINITY, start, [&](const detail::TetSegment& s) {
        out.push_back(s);
        return true;
      });
  return out;
}

// A cube of 7^3 cells split into tetrahedra with an irregular node field.
std::shared_ptr<const detail::TetMesh> wavy_cube() {
  UnstructuredVolumeObject v = test::cube_of_tets(7);
  Array<float> values(v.values.size());
  for (std::size_t i = 0; i < values.size(); ++i)
    values[i] = std::sin(0.37f * float(i)) + 0.01f * float(i % 13);
  v.values = values;
  return prepare_tet_mesh(v);
}

// The same cells, t and values, bit for bit.
bool same_segments(const std::vector<detail::TetSegment>& a,
                   const std::vector<detail::TetSegment>& b) {
  bool same = a.size() == b.size();
  for (std::size_t i = 0; same && i < a.size(); ++i)
    same = a[i].cell == b[i].cell &&
           std::memcmp(&a[i].t0, &b[i].t0, 4 * sizeof(float)) == 0;  // t0, t1, v0, v1
  return same;
}

TEST(TetWalk, SseAndScalarLanesGiveTheSameSegments) {
  const auto m = wavy_cube();
  std::size_t rays = 0, segments = 0, differing = 0;
  auto compare = [&](glm::vec3 o, glm::vec3 d, std::span<const std::uint32_t> start = {}) {
    const auto a = walk_with<detail::WalkLanes>(*m, o, d, start);
    const auto b = walk_with<detail::ScalarLanes>(*m, o, d, start);
    ++rays;
    segments += a.size();
    differing += !same_segments(a, b);
  };
  for (std::uint64_t i = 0; i < 20000; ++i) {
    const glm::vec3 d = test::random_direction(i);
    const glm::vec3 p(to_unit_float(mix64(3 * i + 7)), to_unit_float(mix64(3 * i + 8)),
                      to_unit_float(mix64(3 * i + 9)));
    compare(1.2f * p - 0.1f - 2.0f * d, d);
  }
  // Grid lines, face diagonals and body diagonals through nodes (spacing 1/6).
  for (int i = 0; i <= 6; ++i)
    for (int j = 0; j <= 6; ++j) {
      const float a = float(i) / 6.0f, b = float(j) / 6.0f;
      compare({a, b, -1.0f}, {0, 0, 1});
      compare({a, -1.0f, b}, {0, 1, 0});
      compare({-1.0f, a, b}, {1, 0, 0});
      compare({a, -1.0f, b - 1.0f}, {0, 1, 1});
      compare({a - 1.0f, b - 1.0f, -1.0f}, {1, 1, 1});
    }
  const glm::vec3 eye(0.3f, 0.6f, 0.45f);
  const std::vector<std::uint32_t> cells = m->locate_all(glm::vec3(glm::dvec3(eye) - m->origin));
  ASSERT_FALSE(cells.empty());
  for (std::uint64_t i = 0; i < 500; ++i) compare(eye, test::random_direction(i + 5), cells);
  EXPECT_GT(segments, 10u * rays);
  EXPECT_EQ(differing, 0u) << "of " << rays << " rays";
}

// The lanes' position of a node id among a cell's four (a compare and a
// mask on SSE2) against the scalar twin and the truth: each position of
// distinct ids, ids with the high bit set, and an id the cell does not hold.
TEST(TetWalk, LocalIndexMatchesTheScalarTwin) {
  const glm::uvec4 cells[] = {
      {7, 3, 11, 5}, {0, 1, 2, 3}, {0xfffffff0u, 0x80000000u, 12, 0x7fffffffu}};
  for (const glm::uvec4& ids : cells) {
    for (int k = 0; k < 4; ++k) {
      EXPECT_EQ(detail::WalkLanes::local_index(ids, ids[k]), k);
      EXPECT_EQ(detail::ScalarLanes::local_index(ids, ids[k]), k);
    }
    EXPECT_EQ(detail::WalkLanes::local_index(ids, 99u), 0);
    EXPECT_EQ(detail::ScalarLanes::local_index(ids, 99u), 0);
  }
}

// The step's exit lane as a mask straight from the sides, on SSE2 and in
// the scalar twin: for every combination of side signs (with zeros, a
// negative zero and NaN) the same bits in both; where no side is 0 and a
// face fits, the kLeftOutBySigns lane; and pick returns that lane's id.
TEST(TetWalk, LeftOutMaskMatchesTheTableAndTheScalarTwin) {
  const float values[] = {-2.0f, -0.0f, 0.0f, 3.0f, std::nanf("")};
  int regular = 0;
  for (const float a : values)
    for (const float b : values)
      for (const float c : values) {
        const auto sse = detail::WalkLanes::set(a, b, c, 0.0f).left_out_mask();
        const auto scalar = detail::ScalarLanes::set(a, b, c, 0.0f).left_out_mask();
        std::uint32_t bits_sse[4], bits_scalar[4];
        for (int l = 0; l < 4; ++l) {
          bits_sse[l] = std::bit_cast<std::uint32_t>(sse.get(l));
          bits_scalar[l] = std::bit_cast<std::uint32_t>(scalar.get(l));
          EXPECT_EQ(bits_sse[l], bits_scalar[l]) << a << " " << b << " " << c << " lane " << l;
        }
        EXPECT_EQ(detail::WalkLanes::pick(sse, 11, 22, 33),
                  detail::ScalarLanes::pick(scalar, 11, 22, 33));
        const auto s = detail::ScalarLanes::set(a, b, c, 0.0f);
        const int pos = s.positive_bits() & 7, neg = s.negative_bits() & 7;
        const int k2 = detail::kLeftOutBySigns[std::size_t(pos | neg << 3)];
        if ((pos | neg) != 7 || k2 < 0) continue;
        ++regular;
        for (int l = 0; l < 4; ++l) EXPECT_EQ(bits_scalar[l], detail::kLaneMasks[k2][l]);
        EXPECT_EQ(detail::WalkLanes::pick(sse, 11, 22, 33), std::uint32_t(11 * (k2 + 1)));
      }
  EXPECT_EQ(regular, 6);  // the 6 patterns of two signs that have an exit
}

// Two meshes in one object (the second's node ids shifted).
UnstructuredVolumeObject merged(const UnstructuredVolumeObject& a,
                                const UnstructuredVolumeObject& b) {
  UnstructuredVolumeObject m = a.clone();
  std::vector<glm::vec3> p(a.positions.begin(), a.positions.end());
  p.insert(p.end(), b.positions.begin(), b.positions.end());
  std::vector<std::uint32_t> c(a.connectivity.begin(), a.connectivity.end());
  for (std::uint32_t i : b.connectivity) c.push_back(i + std::uint32_t(a.positions.size()));
  std::vector<float> v;
  for (std::size_t i = 0; i < a.values.size(); ++i) v.push_back(float(a.values.at(i)));
  for (std::size_t i = 0; i < b.values.size(); ++i) v.push_back(float(b.values.at(i)));
  m.positions = Array<glm::vec3>(p);
  m.connectivity = Array<std::uint32_t>(c);
  m.values = Array<float>(v);
  return m;
}

TEST(TetWalk, ConvexMeshesAreRecognised) {
  // Only a mesh filling one convex region skips the search for a re-entry.
  EXPECT_TRUE(prepare_tet_mesh(test::cube_of_tets(5))->convex);
  EXPECT_TRUE(prepare_tet_mesh(test::cube_of_tets(4, TetrahedraSplit::Six))->convex);
  EXPECT_FALSE(prepare_tet_mesh(octahedron_with_flat_tet(0.0f))->convex);  // a flat cell
  EXPECT_FALSE(prepare_tet_mesh(holed_cube().volume)->convex);             // a tunnel, a notch
  const UnstructuredVolumeObject a = test::cube_of_tets(3);
  const UnstructuredVolumeObject b =
      test::cube_of_tets(3, TetrahedraSplit::Five, {1, 2, 3}, 0.5f, glm::vec3(2.0f));
  EXPECT_FALSE(prepare_tet_mesh(merged(a, b))->convex);  // two convex pieces
  const auto two = prepare_tet_mesh(merged(a, b));
  // ... so a ray through both enters twice.
  // through (0.5, 0.6, 0.7) in the first cube and (2.5, 2.6, 2.7) in the second
  const auto r =
      test::walk_ray(*two, glm::vec3(-1.0f, -0.9f, -0.8f), glm::normalize(glm::vec3(1.0f)));
  EXPECT_EQ(r.counters.entries, 2u);
}

TEST(TetWalk, EntryHintGivesTheSameWalk) {
  // Rays of a small perspective image, walked pixel after pixel with the
  // previous pixel's entry face as the hint, and without: the same segments,
  // bit for bit, and most entries found without Embree.
  const auto m = prepare_tet_mesh(test::cube_of_tets(5));
  ASSERT_TRUE(m->convex);
  const glm::vec3 eye(2.5f, -1.7f, 1.9f);
  const glm::vec3 fwd = glm::normalize(glm::vec3(0.5f) - eye);
  const glm::vec3 right = glm::normalize(glm::cross(fwd, glm::vec3(0, 0, 1)));
  const glm::vec3 up = glm::cross(right, fwd);
  const glm::vec3 o(glm::dvec3(eye) - m->origin);
  detail::EntryHint hint;
  detail::WalkCounters with, without;
  std::size_t differing = 0;
  for (int y = 0; y < 96; ++y)
    for (int x = 0; x < 96; ++x) {
      const glm::vec3 d =
          fwd + (float(x) / 48.0f - 1.0f) * 0.45f * right + (float(y) / 48.0f - 1.0f) * 0.45f * up;
      differing += !test::same_walk_with_hint(*m, o, d, hint, with, without);
    }
  EXPECT_EQ(differing, 0u);
  EXPECT_EQ(with.entries, without.entries);
  EXPECT_GT(with.entries, 1500u);
  EXPECT_GT(with.hinted, with.entries / 2);
  EXPECT_EQ(without.hinted, 0u);
}

TEST(TetWalk, NoLostRay) {
  // 10^6 random rays through a closed mesh of 5 x 4^3 tetrahedra: every ray
  // that enters leaves through the boundary (the walk ends with no step limit
  // hit), and the summed segment lengths equal the chord through the cube to
  // 2e-5 (float positions and t; the cube has side 1).
  const auto m = prepare_tet_mesh(test::cube_of_tets(5));
  std::size_t entered = 0, lost = 0, off = 0;
  double worst = 0.0;
  for (std::uint64_t i = 0; i < 1000000; ++i) {
    const glm::vec3 d = test::random_direction(i);
    const glm::vec3 p(to_unit_float(mix64(3 * i + 100)), to_unit_float(mix64(3 * i + 101)),
                      to_unit_float(mix64(3 * i + 102)));
    const glm::vec3 o = 1.2f * p - 0.1f - 2.0f * d;
    const double expected = test::chord(o, d, kUnit);
    double length = 0.0;
    float last = -1.0f;
    bool ok = true;
    detail::WalkCounters c;
    detail::TetWalker(*m, glm::vec3(glm::dvec3(o) - m->origin), d)
        .walk(
            0.0f, INFINITY, {},
            [&](const detail::TetSegment& s) {
              ok = ok && s.t0 >= last;
              last = s.t1;
              length += double(s.t1) - double(s.t0);
              return true;
            },
            &c);
    entered += c.entries > 0;
    lost += c.truncated || !ok;
    const double err = std::abs(length - expected);
    worst = std::max(worst, err);
    off += err > 2e-5;
  }
  EXPECT_GT(entered, 300000u);
  EXPECT_EQ(lost, 0u);
  EXPECT_EQ(off, 0u) << "worst error " << worst;
}

#ifdef TSUBU_WITH_TETGEN

TEST(TetWalk, TetGenMeshOfAClosedSurface) {
  // An unstructured (Delaunay, quality) mesh of the unit cube by TetGen:
  // irregular cells, every ray's segments add up to the chord.
  PolygonObject cube;
  cube.positions = Array<glm::vec3>{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                                    {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  cube.triangles =
      Array<glm::uvec3>{{0, 2, 1}, {0, 3, 2}, {4, 5, 6}, {4, 6, 7}, {0, 1, 5}, {0, 5, 4},
                        {1, 2, 6}, {1, 6, 5}, {2, 3, 7}, {2, 7, 6}, {3, 0, 4}, {3, 4, 7}};
  TetrahedralizeOptions o;
  o.max_volume = 0.002;
  UnstructuredVolumeObject v = tetrahedralize(cube, o);
  Array<float> vals(v.node_count());
  for (std::size_t i = 0; i < vals.size(); ++i) vals[i] = v.positions[i].x;
  v.values = vals;
  const auto m = prepare_tet_mesh(v);
  EXPECT_GT(m->tets.size(), 500u);
  for (std::uint64_t i = 0; i < 20000; ++i) {
    const glm::vec3 p(to_unit_float(mix64(3 * i + 7)), to_unit_float(mix64(3 * i + 8)),
                      to_unit_float(mix64(3 * i + 9)));
    expect_chord(*m, p, test::random_direction(i + 50000), 3e-5);
  }
}
#endif

// Rays in lanes (tet_packet.hpp: four in SSE2 or VEX, eight in AVX2) against
// the scalar walk, ray by ray and
// segment by segment, bit for bit: random rays, rays along grid lines and
// diagonals through nodes (ties: the scalar step in a lane), rays starting in
// cells (camera inside), clipped to [t_min, t_max], stopped by the callback
// after a few segments, and on a mesh with a tunnel and a notch (boundary
// exits and re-entries) and one with cell values.
struct LaneRay {
  LaneRay(glm::vec3 origin, glm::vec3 direction) : o(origin), d(direction) {}
  glm::vec3 o, d;
  float t_min = 0.0f, t_max = INFINITY;
  std::span<const std::uint32_t> start;
  std::size_t stop_after = ~std::size_t(0);  // the callback returns false at this segment
};
template <int Lanes>
std::size_t lane_walk_differences(const detail::TetMesh& m, const std::vector<LaneRay>& rays,
                                  std::size_t& segments) {
  std::vector<std::vector<detail::TetSegment>> lanes(rays.size()), scalar(rays.size());
  int lane_of[Lanes];
  std::fill_n(lane_of, Lanes, -1);
  std::vector<int> ended(rays.size(), 0);
  detail::EntryHint hint_lanes, hint_scalar;
  detail::walk_rays_in_lanes<Lanes>(
      m, int(rays.size()),
      [&](int lane, int i, detail::TetRayStart& r) {
        const LaneRay& q = rays[std::size_t(i)];
        if (i % 97 == 5) return false;  // a skipped ray
        r.o = q.o, r.d = q.d, r.t_min = q.t_min, r.t_max = q.t_max, r.start_cells = q.start;
        lane_of[lane] = i;
        return true;
      },
      [&](int lane, const detail::TetSegment& s) {
        auto& out = lanes[std::size_t(lane_of[lane])];
        out.push_back(s);
        return out.size() < rays[std::size_t(lane_of[lane])].stop_after;
      },
      [&](int lane, int i) {
        EXPECT_EQ(lane_of[lane], i);
        ++ended[std::size_t(i)];
      },
      &hint_lanes);
  std::size_t differing = 0;
  for (std::size_t i = 0; i < rays.size(); ++i) {
    const LaneRay& q = rays[i];
    if (i % 97 != 5)
      detail::TetWalker(m, q.o, q.d)
          .walk(
              q.t_min, q.t_max, q.start,
              [&](const detail::TetSegment& s) {
                scalar[i].push_back(s);
                return scalar[i].size() < q.stop_after;
              },
              nullptr, &hint_scalar);
    EXPECT_EQ(ended[i], i % 97 == 5 ? 0 : 1) << "ray " << i;
    segments += scalar[i].size();
    differing += !same_segments(lanes[i], scalar[i]);
  }
  return differing;
}

TEST(TetWalk, LaneWalkGivesTheScalarSegments) {
  const auto m = wavy_cube();
  const auto rel = [&](glm::vec3 p) { return glm::vec3(glm::dvec3(p) - m->origin); };
  std::vector<LaneRay> rays;
  for (std::uint64_t i = 0; i < 8000; ++i) {
    const glm::vec3 d = test::random_direction(i);
    const glm::vec3 p(to_unit_float(mix64(3 * i + 7)), to_unit_float(mix64(3 * i + 8)),
                      to_unit_float(mix64(3 * i + 9)));
    LaneRay r{rel(1.2f * p - 0.1f - 2.0f * d), d};
    if (i % 5 == 1) r.t_min = 1.5f + 0.5f * p.x, r.t_max = 2.0f + p.y;  // clipped at both ends
    if (i % 7 == 2) r.stop_after = 1 + i % 6;                           // stopped by the callback
    rays.push_back(r);
  }
  for (int i = 0; i <= 6; ++i)
    for (int j = 0; j <= 6; ++j) {
      const float a = float(i) / 6.0f, b = float(j) / 6.0f;
      rays.emplace_back(rel({a, b, -1.0f}), glm::vec3{0, 0, 1});
      rays.emplace_back(rel({a, -1.0f, b}), glm::vec3{0, 1, 0});
      rays.emplace_back(rel({-1.0f, a, b}), glm::vec3{1, 0, 0});
      rays.emplace_back(rel({a, -1.0f, b - 1.0f}), glm::vec3{0, 1, 1});
      rays.emplace_back(rel({a - 1.0f, b - 1.0f, -1.0f}), glm::vec3{1, 1, 1});
    }
  const glm::vec3 eye(0.3f, 0.6f, 0.45f);
  const std::vector<std::uint32_t> cells = m->locate_all(rel(eye));
  ASSERT_FALSE(cells.empty());
  for (std::uint64_t i = 0; i < 500; ++i) {
    LaneRay r{rel(eye), test::random_direction(i + 5)};
    r.start = cells;
    rays.push_back(r);
  }
  // Every form of the lanes' step: four lanes in SSE2 and, where the CPU has
  // AVX2, four in VEX and eight in AVX2 (eight asked without AVX2: four).
  for (const bool avx2 : {false, true}) {
#if defined(__SSE2__)
    detail::set_tet_lanes_avx2(avx2);
#endif
    std::size_t segments = 0, wide_segments = 0;
    EXPECT_EQ(lane_walk_differences<4>(*m, rays, segments), 0u)
        << "of " << rays.size() << " rays, four lanes, AVX2 form asked " << avx2;
    EXPECT_GT(segments, 5u * rays.size());
    EXPECT_EQ(lane_walk_differences<detail::kTetWideLanes>(*m, rays, wide_segments), 0u)
        << "of " << rays.size() << " rays, eight lanes, AVX2 form asked " << avx2;
    EXPECT_EQ(wide_segments, segments);
  }
#if defined(__SSE2__)
  detail::set_tet_lanes_avx2(true);
#endif

  // Boundary exits and re-entries (a tunnel and a notch), and cell values.
  for (const bool cell_values : {false, true}) {
    const auto hm = prepare_tet_mesh(holed_cube_volume(cell_values));
    ASSERT_FALSE(hm->convex);
    std::vector<LaneRay> hr;
    for (std::uint64_t i = 0; i < 3000; ++i) {
      const glm::vec3 d = test::random_direction(i + 40000);
      const glm::vec3 p(to_unit_float(mix64(3 * i + 1)), to_unit_float(mix64(3 * i + 2)),
                        to_unit_float(mix64(3 * i + 3)));
      hr.emplace_back(glm::vec3(glm::dvec3(p - 2.0f * d) - hm->origin), d);
    }
    std::size_t hs = 0, hs8 = 0;
    EXPECT_EQ(lane_walk_differences<4>(*hm, hr, hs), 0u)
        << (cell_values ? "cell values" : "node values");
    EXPECT_GT(hs, hr.size());
    EXPECT_EQ(lane_walk_differences<detail::kTetWideLanes>(*hm, hr, hs8), 0u)
        << (cell_values ? "cell values" : "node values") << ", eight lanes";
    EXPECT_EQ(hs8, hs);
  }
}

TEST(TetWalk, ReusedCursorStartsLikeANewOne) {
  // start() sets every field of the cursor but the face (which it writes
  // before returning true): rays walked one after another through one
  // cursor, filled with junk first, give a new cursor's segments and counts
  // bit for bit. Boundary re-entries (the holed cube), cell values, rays
  // clipped to [t_min, t_max] and empty ranges.
  for (const bool cell_values : {false, true}) {
    const auto m = prepare_tet_mesh(holed_cube_volume(cell_values));
    using Walker = detail::BasicTetWalker<detail::WalkLanes>;
    Walker::Cursor reused;
    std::memset(static_cast<void*>(&reused), 0xff, sizeof(reused));  // NaN floats, all flags set
    std::size_t differing = 0, entries = 0;
    for (std::uint64_t i = 0; i < 2000; ++i) {
      const glm::vec3 d = test::random_direction(i + 70000);
      const glm::vec3 p(to_unit_float(mix64(3 * i + 11)), to_unit_float(mix64(3 * i + 12)),
                        to_unit_float(mix64(3 * i + 13)));
      const Walker w(*m, glm::vec3(glm::dvec3(p - 2.0f * d) - m->origin), d);
      const float t_min = i % 3 == 1 ? 1.5f + p.x : 0.0f;
      const float t_max = i % 5 == 2 ? t_min + p.y : i % 11 == 3 ? t_min : INFINITY;
      std::vector<detail::TetSegment> a, b;
      detail::WalkCounters ca, cb;
      const auto run = [&](Walker::Cursor& c, std::vector<detail::TetSegment>& out,
                           detail::WalkCounters& counters) {
        auto seg = [&](const detail::TetSegment& s) {
          out.push_back(s);
          return true;
        };
        if (w.start(c, t_min, t_max, {}, seg))
          while (w.step(c, seg)) {
          }
        Walker::finish(c, &counters);
      };
      Walker::Cursor fresh;
      run(fresh, a, ca);
      run(reused, b, cb);
      bool same = a.size() == b.size() && ca.steps == cb.steps && ca.entries == cb.entries &&
                  ca.hinted == cb.hinted && ca.truncated == cb.truncated;
      for (std::size_t k = 0; same && k < a.size(); ++k)
        same = a[k].cell == b[k].cell && std::memcmp(&a[k].t0, &b[k].t0, 4 * sizeof(float)) == 0;
      differing += !same;
      entries += ca.entries;
    }
    EXPECT_EQ(differing, 0u) << (cell_values ? "cell values" : "node values");
    EXPECT_GT(entries, 1000u);
  }
}

}  // namespace
}  // namespace tsubu
