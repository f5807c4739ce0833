// A tetrahedral mesh prepared for ray traversal (internal).
//
// Built once per mesh (and cached, see tet_mesh_cache.hpp) from any
// UnstructuredVolumeObject: cells cut into linear tetrahedra, coincident nodes
// welded, optionally reordered along a Morton curve, face adjacency, the
// boundary (external) faces and an Embree BVH over them for the points where
// a ray enters, or re-enters, the mesh.
//
// Layout (structure of arrays; what one traversal step reads):
//   nodes[i]      position relative to `origin` (xyz) and node value (w): 16 B,
//                 read together at every step, so packed in one record;
//   tets[c]       the four node indices of tetrahedron c;
//   neighbors[c]  per local face f (the face opposite local vertex f): the
//                 neighbour's index * 4 + the shared face's local index in the
//                 neighbour, or kNoNeighbor on the boundary.
// Memory: 32 B per tetrahedron + 16 B per node + the boundary and its BVH.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "tsubu/core/math.hpp"
#include "tsubu/object/unstructured_volume_object.hpp"

namespace tsubu::detail {

inline constexpr std::uint32_t kNoNeighbor = 0xffffffffu;
inline constexpr std::uint32_t kNoCell = 0xffffffffu;

struct TetMeshOptions {
  bool morton_order = false;  // reorder nodes and cells along a Morton curve (measured: no gain on
                              // grid-ordered meshes)
};

struct TetMeshTimings {
  double decompose_ms = 0, weld_ms = 0, order_ms = 0, adjacency_ms = 0, bvh_ms = 0, total_ms = 0;
};

class BoundaryBvh;  // Embree, kept in tet_mesh.cpp

struct TetMesh {
  std::vector<glm::vec4> nodes;
  std::vector<glm::uvec4> tets;
  std::vector<glm::uvec4> neighbors;
  std::vector<float> cell_values;  // one per tetrahedron (its source cell's value), or empty
  bool has_node_values = false;
  glm::dvec3 origin{0.0};  // object-space position of mesh-space (0, 0, 0)
  Bounds bounds;           // of the nodes, in mesh space
  float value_min = 0.0f, value_max = 0.0f;
  double mean_edge_length = 0.0;  // a typical segment length, for the pre-integration table

  // Boundary faces: the cell and face (cell * 4 + face) and the outward normal.
  std::vector<std::uint32_t> boundary_codes;
  std::vector<glm::vec3> boundary_normals;
  // For each node, the boundary faces (indices into boundary_codes) that use
  // it: node n's are boundary_star[boundary_star_offsets[n] .. [n + 1]).
  std::vector<std::uint32_t> boundary_star_offsets;
  std::vector<std::uint32_t> boundary_star;
  // Per boundary face, its nodes in the order that winds counter-clockwise
  // seen from outside ((p1 - p0) x (p2 - p0) along the outward normal), and
  // the boundary face across its edge (node k, node k + 1), or kNoNeighbor
  // where that edge has not exactly two boundary faces: the entry hint's
  // walk over the boundary (TetWalker::enter_near).
  std::vector<glm::uvec3> boundary_nodes;
  std::vector<glm::uvec3> boundary_adjacent;
  std::unique_ptr<BoundaryBvh> bvh;
  // The mesh fills one convex region (no flat cell, a closed, connected,
  // convex boundary): a ray that leaves it does not come back, so the walk
  // does not ask Embree for a re-entry, and an entry face found by a
  // neighbouring ray can be tested before asking Embree.
  bool convex = false;

  std::size_t source_cells = 0;
  std::size_t welded_nodes = 0;  // nodes merged into an identical one
  std::size_t dropped_tets = 0;  // tetrahedra with a repeated node
  TetMeshTimings timings;

  TetMesh();
  ~TetMesh();
  TetMesh(TetMesh&&) noexcept;

  std::size_t cell_count() const { return tets.size(); }
  // Bytes held for traversal (nodes, cells, adjacency, cell values, boundary).
  std::size_t memory_bytes() const;

  // The first boundary face, front-facing for the ray (its outward normal
  // against the direction), hit at t in [t_from, t_max], other than
  // `exclude_code`. Writes the face's index in boundary_codes and t. Mesh-space ray.
  bool next_entry(const glm::vec3& origin, const glm::vec3& direction, float t_from, float t_max,
                  std::uint32_t exclude_code, std::uint32_t& boundary, float& t) const;

  // The tetrahedron containing mesh-space point p (within a small tolerance),
  // preferring the one where p lies deepest; kNoCell if none does.
  std::uint32_t locate(const glm::vec3& p) const;
  // Every tetrahedron containing p within the tolerance, deepest first (ties
  // by index): a point on a face, an edge or a node lies in several.
  std::vector<std::uint32_t> locate_all(const glm::vec3& p) const;
};

std::shared_ptr<const TetMesh> prepare_tet_mesh(const UnstructuredVolumeObject& volume,
                                                const TetMeshOptions& options = {});

}  // namespace tsubu::detail
