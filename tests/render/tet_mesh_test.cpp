// Preparation of tetrahedral meshes: cell splitting with shared faces that
// agree, quadratic subdivision, adjacency, boundary, welding, the cache.
#include <gtest/gtest.h>

#include <thread>

#include "render/tet_decomposition.hpp"
#include "render/tet_mesh_cache.hpp"
#include "tet_test_meshes.hpp"

namespace tsubu {
namespace {

using detail::prepare_tet_mesh;

// Two unit hexahedra side by side along x, with the shared face's node ids
// permuted by `perm` so that the lowest id sits at different corners.
UnstructuredVolumeObject two_cells(CellType type, const std::vector<std::uint32_t>& relabel) {
  UnstructuredVolumeObject v;
  v.cell_type = type;
  std::vector<glm::vec3> p;
  std::vector<std::uint32_t> c;
  if (type == CellType::Hexahedra) {
    for (int k = 0; k < 2; ++k)
      for (int j = 0; j < 2; ++j)
        for (int i = 0; i < 3; ++i) p.push_back(glm::vec3(i, j, k));
    auto id = [](int i, int j, int k) { return std::uint32_t((k * 2 + j) * 3 + i); };
    for (int i = 0; i < 2; ++i)
      for (std::uint32_t n : {id(i, 0, 0), id(i + 1, 0, 0), id(i + 1, 1, 0), id(i, 1, 0),
                              id(i, 0, 1), id(i + 1, 0, 1), id(i + 1, 1, 1), id(i, 1, 1)})
        c.push_back(n);
  } else {  // two prisms sharing the quad at x = 1: triangles in (x, y), extruded in z
    p = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {2, 0, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {2, 0, 1}};
    c = {0, 1, 2, 4, 5, 6, 1, 3, 2, 5, 7, 6};
  }
  // Relabel nodes: node i becomes relabel[i].
  std::vector<glm::vec3> q(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) q[relabel[i % relabel.size()]] = p[i];
  for (auto& n : c) n = relabel[n];
  v.positions = Array<glm::vec3>(q);
  v.connectivity = Array<std::uint32_t>(c);
  Array<float> vals(q.size());
  for (std::size_t i = 0; i < q.size(); ++i) vals[i] = q[i].x;
  v.values = vals;
  return v;
}

TEST(TetMesh, HexahedraSharingAFaceSplitItTheSameWay) {
  // Every relabelling puts the lowest id of the shared face elsewhere.
  std::vector<std::uint32_t> perm(12);
  for (std::uint64_t trial = 0; trial < 40; ++trial) {
    for (std::uint32_t i = 0; i < 12; ++i) perm[i] = i;
    for (std::uint32_t i = 11; i > 0; --i)
      std::swap(perm[i], perm[mix64(trial * 31 + i) % (i + 1)]);
    const auto mesh = prepare_tet_mesh(two_cells(CellType::Hexahedra, perm));
    EXPECT_EQ(mesh->tets.size(), 12u);
    // 10 outer quads, 2 triangles each: the shared quad has no boundary triangle.
    EXPECT_EQ(mesh->boundary_codes.size(), 20u) << "trial " << trial;
    EXPECT_NEAR(test::total_volume(*mesh), 2.0, 1e-6);
  }
}

TEST(TetMesh, PrismsSharingAFaceSplitItTheSameWay) {
  std::vector<std::uint32_t> perm(8);
  for (std::uint64_t trial = 0; trial < 40; ++trial) {
    for (std::uint32_t i = 0; i < 8; ++i) perm[i] = i;
    for (std::uint32_t i = 7; i > 0; --i) std::swap(perm[i], perm[mix64(trial * 17 + i) % (i + 1)]);
    const auto mesh = prepare_tet_mesh(two_cells(CellType::Prism, perm));
    EXPECT_EQ(mesh->tets.size(), 6u);
    // 4 triangles (caps) + 4 outer quads x 2.
    EXPECT_EQ(mesh->boundary_codes.size(), 12u) << "trial " << trial;
    EXPECT_NEAR(test::total_volume(*mesh), 1.0, 1e-6);
  }
}

TEST(TetMesh, StructuredGridSplitsIntoFiveOrSixWithMatchingFaces) {
  for (auto split : {TetrahedraSplit::Five, TetrahedraSplit::Six}) {
    const auto v = test::cube_of_tets(5, split);
    EXPECT_EQ(v.cell_count(), 64u * (split == TetrahedraSplit::Five ? 5u : 6u));
    const auto mesh = prepare_tet_mesh(v);
    EXPECT_EQ(mesh->boundary_codes.size(), 6u * 16u * 2u);
    EXPECT_NEAR(test::total_volume(*mesh), 1.0, 1e-5);
    for (std::size_t t = 0; t < mesh->tets.size(); ++t)
      for (int f = 0; f < 4; ++f) {
        const std::uint32_t nb = mesh->neighbors[t][f];
        if (nb == detail::kNoNeighbor) continue;
        // Adjacency is symmetric and points back at the same face.
        EXPECT_EQ(mesh->neighbors[nb >> 2][nb & 3], std::uint32_t(4 * t + std::size_t(f)));
      }
  }
}

TEST(TetMesh, PreparationIsDeterministicAndMortonOrderKeepsTheMesh) {
  const auto v = test::cube_of_tets(6);
  const auto a = prepare_tet_mesh(v, {true}), b = prepare_tet_mesh(v, {true});
  EXPECT_EQ(a->tets, b->tets);
  EXPECT_EQ(a->neighbors, b->neighbors);
  const auto plain = prepare_tet_mesh(v, {false});
  EXPECT_EQ(plain->tets.size(), a->tets.size());
  EXPECT_EQ(plain->boundary_codes.size(), a->boundary_codes.size());
  EXPECT_NEAR(test::total_volume(*plain), test::total_volume(*a), 1e-9);
  EXPECT_NE(plain->tets, a->tets);  // the order did change
  EXPECT_LE(double(a->memory_bytes()) / double(a->tets.size()),
            64.0 + 200.0);  // small meshes: boundary heavy
}

TEST(TetMesh, QuadraticTetrahedronBecomesEightAndKeepsItsVolume) {
  UnstructuredVolumeObject v;
  v.cell_type = CellType::QuadraticTetrahedra;
  const glm::vec3 c[4] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  std::vector<glm::vec3> p(c, c + 4);
  const int mids[6][2] = {{0, 1}, {1, 2}, {0, 2}, {0, 3}, {1, 3}, {2, 3}};
  for (const auto& m : mids) p.push_back(0.5f * (c[m[0]] + c[m[1]]));
  v.positions = Array<glm::vec3>(p);
  v.connectivity = Array<std::uint32_t>({0, 1, 2, 3, 4, 5, 6, 7, 8, 9});
  // A quadratic field, exact at the 10 nodes.
  auto f = [](glm::vec3 q) { return q.x * q.x + 2.0f * q.y * q.z + q.z; };
  Array<float> vals(10);
  for (int i = 0; i < 10; ++i) vals[std::size_t(i)] = f(p[std::size_t(i)]);
  v.values = vals;
  const auto lin = detail::decompose_to_tetrahedra(v);
  ASSERT_EQ(lin.tets.size(), 8u);
  const auto mesh = prepare_tet_mesh(v);
  EXPECT_NEAR(test::total_volume(*mesh), 1.0 / 6.0, 1e-7);
  EXPECT_EQ(mesh->boundary_codes.size(), 16u);  // 4 faces x 4 triangles
  // The piecewise-linear interpolant's largest error at random points inside,
  // against the quadratic field (docs/unstructured_volumes.md quotes it): for
  // this field and these sub-tetrahedra, at most h^2/8 times the second
  // derivatives with h = 1/2, here below 0.07.
  double max_err = 0.0;
  for (std::uint64_t i = 0; i < 2000; ++i) {
    glm::vec3 b(to_unit_float(mix64(4 * i)), to_unit_float(mix64(4 * i + 1)),
                to_unit_float(mix64(4 * i + 2)));
    if (b.x + b.y + b.z > 1.0f) continue;
    const glm::vec3 q = b.x * c[1] + b.y * c[2] + b.z * c[3];
    // Locate and interpolate.
    const auto cell = mesh->locate(glm::vec3(glm::dvec3(q) - mesh->origin));
    ASSERT_NE(cell, detail::kNoCell);
    const glm::uvec4 t = mesh->tets[cell];
    glm::dvec3 P[4];
    for (int k = 0; k < 4; ++k) P[k] = glm::dvec3(glm::vec3(mesh->nodes[t[k]])) + mesh->origin;
    const glm::dmat3 M(P[1] - P[0], P[2] - P[0], P[3] - P[0]);
    const glm::dvec3 l = glm::inverse(M) * (glm::dvec3(q) - P[0]);
    const double lam[4] = {1 - l.x - l.y - l.z, l.x, l.y, l.z};
    double interp = 0.0, predicted = 0.0;
    for (int k = 0; k < 4; ++k) interp += lam[k] * mesh->nodes[t[k]].w;
    // For a quadratic f with Hessian H, linear interpolation errs by exactly
    // 1/2 sum_{i<j} l_i l_j (x_i - x_j)^T H (x_i - x_j): checks that the
    // sub-tetrahedra interpolate the right nodes.
    const glm::dmat3 H(2, 0, 0, 0, 0, 2, 0, 2, 0);
    for (int a = 0; a < 4; ++a)
      for (int bb = a + 1; bb < 4; ++bb)
        predicted += 0.5 * lam[a] * lam[bb] * glm::dot(P[a] - P[bb], H * (P[a] - P[bb]));
    EXPECT_NEAR(interp - double(f(q)), predicted, 2e-5);
    max_err = std::max(max_err, std::abs(interp - double(f(q))));
  }
  // docs/unstructured_volumes.md quotes this: about 0.16 for h = 1/2 (f's range on the tetrahedron
  // is 2).
  EXPECT_GT(max_err, 0.0);  // the approximation is not exact for a quadratic field
  EXPECT_LT(max_err, 0.2);
}

TEST(TetMesh, QuadraticHexahedraShareFaceCentresAndReproduceTheirField) {
  // Two straight-edged 20-node hexahedra side by side; a serendipity field
  // (quadratic along each axis) evaluated at the nodes.
  UnstructuredVolumeObject v;
  v.cell_type = CellType::QuadraticHexahedra;
  std::vector<glm::vec3> p;
  std::vector<std::uint32_t> conn;
  auto node = [&](glm::vec3 q) {
    for (std::size_t i = 0; i < p.size(); ++i)
      if (p[i] == q) return std::uint32_t(i);
    p.push_back(q);
    return std::uint32_t(p.size() - 1);
  };
  const int ref[20][3] = {{-1, -1, -1}, {1, -1, -1}, {1, 1, -1}, {-1, 1, -1}, {-1, -1, 1},
                          {1, -1, 1},   {1, 1, 1},   {-1, 1, 1}, {0, -1, -1}, {1, 0, -1},
                          {0, 1, -1},   {-1, 0, -1}, {0, -1, 1}, {1, 0, 1},   {0, 1, 1},
                          {-1, 0, 1},   {-1, -1, 0}, {1, -1, 0}, {1, 1, 0},   {-1, 1, 0}};
  for (int cell = 0; cell < 2; ++cell)
    for (const auto& r : ref)
      conn.push_back(
          node(glm::vec3(float(cell) * 2.0f + float(r[0] + 1), float(r[1] + 1), float(r[2] + 1)) *
               0.5f));
  auto f = [](glm::vec3 q) { return q.x * q.x + q.y - q.z * q.z; };
  Array<float> vals(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) vals[i] = f(p[i]);
  v.positions = Array<glm::vec3>(p);
  v.connectivity = Array<std::uint32_t>(conn);
  v.values = vals;
  ASSERT_FALSE(v.validate());
  const auto mesh = prepare_tet_mesh(v);
  EXPECT_EQ(mesh->tets.size(), 2u * 8u * 6u);
  EXPECT_NEAR(test::total_volume(*mesh), 2.0, 1e-6);
  // 10 outer faces x 4 sub-quads x 2 triangles; the shared face is interior.
  EXPECT_EQ(mesh->boundary_codes.size(), 80u);
  // Face centres and body centres carry the serendipity value: exact for
  // this field (quadratic per axis without cross terms).
  for (const glm::vec4& n : mesh->nodes) {
    const glm::vec3 q = glm::vec3(glm::dvec3(glm::vec3(n)) + mesh->origin);
    EXPECT_NEAR(n.w, f(q), 1e-5) << q.x << " " << q.y << " " << q.z;
  }
}

TEST(TetMesh, MixedCellTypesFormOneClosedMesh) {
  // A unit cube cut by the plane x = 0.5... simpler: a hexahedron [0,1]^3, a
  // prism on its x = 1 face ... a pyramid on its top face, a tetrahedron on the
  // prism's free quad is not possible; put the tetrahedron on the pyramid's side.
  UnstructuredVolumeObject v;
  v.cell_type = CellType::Mixed;
  std::vector<glm::vec3> p = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1},      {1, 0, 1},
                              {1, 1, 1}, {0, 1, 1}, {2, 0, 0}, {2, 0, 1}, {0.5f, 0.5f, 2}};
  v.positions = Array<glm::vec3>(p);
  // hex 0-7; prism (1,8,2 | 5,9,6) on the x = 1 face; pyramid (4,5,6,7 | 10) on top;
  // tetrahedron (5, 9, 6, 10) leaning on the prism's top and the pyramid's side.
  v.connectivity =
      Array<std::uint32_t>({0, 1, 2, 3, 4, 5, 6, 7, 1, 8, 2, 5, 9, 6, 4, 5, 6, 7, 10, 5, 9, 6, 10});
  v.cell_types = Array<CellType>(
      {CellType::Hexahedra, CellType::Prism, CellType::Pyramid, CellType::Tetrahedra});
  v.cell_offsets = Array<std::uint64_t>({0, 8, 14, 19, 23});
  Array<float> vals(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) vals[i] = p[i].z;
  v.values = vals;
  ASSERT_FALSE(v.validate());
  const auto mesh = prepare_tet_mesh(v);
  EXPECT_EQ(mesh->tets.size(), 6u + 3u + 2u + 1u);
  const double vol = 1.0 + 0.5 + 1.0 / 3.0 +
                     std::abs(glm::dot(glm::cross(p[9] - p[5], p[6] - p[5]), p[10] - p[5])) / 6.0;
  EXPECT_NEAR(test::total_volume(*mesh), vol, 1e-6);
  // Each shared quad or triangle is interior: count matched faces.
  std::size_t matched = 0;
  for (const auto& n : mesh->neighbors)
    for (int f = 0; f < 4; ++f) matched += n[f] != detail::kNoNeighbor;
  const std::size_t faces = 4 * mesh->tets.size();
  EXPECT_EQ(faces - matched, mesh->boundary_codes.size());
  // Hex-prism quad (2 tri), hex-pyramid quad (2), prism-tet triangle, pyramid-tet triangle: 6
  // cell-cell triangles, plus the internal faces of each split cell.
  const std::size_t internal_per_cell = (6 * 4 - 12) / 2 + (3 * 4 - 8) / 2 + (2 * 4 - 6) / 2;
  EXPECT_EQ(matched / 2, internal_per_cell + 6);
}

TEST(TetMesh, DuplicatedVerticesAreWelded) {
  // Every tetrahedron with its own copy of its nodes.
  const auto shared = test::cube_of_tets(4);
  UnstructuredVolumeObject dup = shared;
  std::vector<glm::vec3> p;
  std::vector<std::uint32_t> c;
  std::vector<float> vals;
  for (std::uint32_t n : shared.connectivity) {
    c.push_back(std::uint32_t(p.size()));
    p.push_back(shared.positions[n]);
    vals.push_back(shared.values.get_if<float>()->operator[](n));
  }
  dup.positions = Array<glm::vec3>(p);
  dup.connectivity = Array<std::uint32_t>(c);
  dup.values = Array<float>(vals);
  const auto a = prepare_tet_mesh(shared), b = prepare_tet_mesh(dup);
  EXPECT_EQ(b->boundary_codes.size(), a->boundary_codes.size());
  EXPECT_EQ(b->nodes.size(), a->nodes.size());
  EXPECT_EQ(b->welded_nodes, p.size() - shared.positions.size());
}

TEST(TetMesh, CacheBuildsOncePerArraysAndIsThreadSafe) {
  detail::TetMeshCache cache;
  const auto v = test::cube_of_tets(5);
  std::shared_ptr<const detail::TetMesh> got[4];
  std::vector<std::thread> threads;
  for (int i = 0; i < 4; ++i) threads.emplace_back([&, i] { got[i] = cache.get(v); });
  for (auto& t : threads) t.join();
  EXPECT_EQ(cache.preparations(), 1u);
  for (int i = 1; i < 4; ++i) EXPECT_EQ(got[i], got[0]);
  const UnstructuredVolumeObject copy = v;  // shallow: same arrays
  EXPECT_EQ(cache.get(copy), got[0]);
  const UnstructuredVolumeObject deep = v.clone();
  EXPECT_NE(cache.get(deep), got[0]);
  EXPECT_EQ(cache.preparations(), 2u);
}

}  // namespace
}  // namespace tsubu
