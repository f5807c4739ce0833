// The entry hint's walk over the boundary (TetWalker::enter_near, the
// mesh's boundary_nodes and boundary_adjacent): rays walked one after the
// other with the hint give the walk without it bit for bit, and the hint,
// not Embree, finds nearly every entry.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "tet_test_meshes.hpp"

namespace tsubu {
namespace {

using detail::prepare_tet_mesh;

TEST(TetEntryHint, BoundaryEdgesJoinTheFacesThatShareThem) {
  const auto m = prepare_tet_mesh(test::cube_of_tets(6));
  ASSERT_EQ(m->boundary_nodes.size(), m->boundary_codes.size());
  for (std::uint32_t b = 0; b < m->boundary_nodes.size(); ++b) {
    const glm::uvec3 g = m->boundary_nodes[b];
    // Counter-clockwise from outside: the winding's normal is the outward one.
    const glm::vec3 p0(m->nodes[g.x]), p1(m->nodes[g.y]), p2(m->nodes[g.z]);
    EXPECT_GT(glm::dot(glm::cross(p1 - p0, p2 - p0), m->boundary_normals[b]), 0.0f);
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t c = m->boundary_adjacent[b][k];
      ASSERT_NE(c, detail::kNoNeighbor);  // a closed surface
      const glm::uvec3 h = m->boundary_nodes[c];
      const std::uint32_t i = g[k], j = g[(k + 1) % 3];
      // The neighbour runs the shared edge the other way, and points back.
      int back = -1;
      for (int l = 0; l < 3; ++l)
        if (h[l] == j && h[(l + 1) % 3] == i) back = l;
      ASSERT_GE(back, 0);
      EXPECT_EQ(m->boundary_adjacent[c][back], b);
    }
  }
}

// One image's rays in row order with the hint and each without: perspective
// views from several sides, and orthographic ones whose rays pass exactly
// through boundary nodes and edges (the grid's coordinates are multiples of
// 1/8) or graze the side faces (tilted by a hair).
TEST(TetEntryHint, WalkOverTheBoundaryGivesEmbreesEntries) {
  const auto m = prepare_tet_mesh(test::cube_of_tets(9));
  ASSERT_TRUE(m->convex);
  const glm::vec3 centre(0.5f);
  std::size_t differing = 0, entries = 0, hinted = 0, rays = 0;
  for (int view = 0; view < 6; ++view) {
    const bool ortho = view >= 3;
    const glm::vec3 tilt =
        view == 3 ? glm::vec3(0.0f) : glm::vec3(1e-4f, view == 5 ? 2e-4f : 0.0f, 0.0f);
    const glm::vec3 dir = ortho ? glm::normalize(tilt + glm::vec3(0.0f, 0.0f, -1.0f))
                                : test::random_direction(std::uint64_t(view));
    const glm::vec3 eye = ortho ? glm::vec3(0.5f, 0.5f, 3.0f) : centre - 3.2f * dir;
    const glm::vec3 right = glm::normalize(glm::cross(dir, glm::vec3(0.3f, 1.0f, 0.1f)));
    const glm::vec3 up = glm::cross(right, dir);
    detail::EntryHint hint;
    detail::WalkCounters with, without;
    const int n = 96;
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x) {
        // Orthographic: origins on a grid of step 1/64 through (0.5, 0.5),
        // on the nodes' lines (x, y multiples of 1/8) every 8th ray.
        const float sx = float(x - n / 2) / 64.0f, sy = float(y - n / 2) / 64.0f;
        // Not the rays that lie in a side face's plane (x or y 0 or 1 along
        // the z axis): there the perturbed ray's entry and Embree's can
        // differ, for the hint's own face as before its walk.
        const bool in_side = view == 3 && (std::abs(sx) == 0.5f || std::abs(sy) == 0.5f);
        if (in_side) continue;
        glm::vec3 o = eye, d = dir;
        if (ortho)
          o = eye + glm::vec3(sx, sy, 0.0f);
        else
          d = dir + 0.75f * (sx * right + sy * up);
        const glm::vec3 om(glm::dvec3(o) - m->origin);
        differing += !test::same_walk_with_hint(*m, om, d, hint, with, without);
        ++rays;
      }
    EXPECT_EQ(with.entries, without.entries);
    EXPECT_EQ(without.hinted, 0u);
    entries += with.entries;
    hinted += with.hinted;
  }
  EXPECT_EQ(differing, 0u);
  EXPECT_GT(entries, rays / 4);
  // Only a row's first ray, rays near the silhouette and those near the
  // faces' edges after a walk are left to Embree.
  EXPECT_GT(double(hinted), 0.9 * double(entries));
}

}  // namespace
}  // namespace tsubu
