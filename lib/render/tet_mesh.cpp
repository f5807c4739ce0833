#include "render/tet_mesh.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <numeric>

#include <embree3/rtcore.h>
#include <tbb/parallel_sort.h>

#include "render/tet_decomposition.hpp"
#include "tsubu/core/parallel.hpp"

namespace tsubu::detail {

namespace {

using Clock = std::chrono::steady_clock;
double ms_between(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

// Spreads the low 21 bits of x to every third bit (Morton order).
std::uint64_t spread3(std::uint64_t x) {
  x &= 0x1fffff;
  x = (x | x << 32) & 0x1f00000000ffffULL;
  x = (x | x << 16) & 0x1f0000ff0000ffULL;
  x = (x | x << 8) & 0x100f00f00f00f00fULL;
  x = (x | x << 4) & 0x10c30c30c30c30c3ULL;
  x = (x | x << 2) & 0x1249249249249249ULL;
  return x;
}

struct MortonQuantizer {
  glm::vec3 lo, scale;
  explicit MortonQuantizer(const Bounds& b) : lo(b.min) {
    const glm::vec3 e = b.extent();
    for (int a = 0; a < 3; ++a) scale[a] = e[a] > 0.0f ? 2097151.0f / e[a] : 0.0f;
  }
  std::uint64_t key(const glm::vec3& p) const {
    const glm::vec3 q = glm::clamp((p - lo) * scale, glm::vec3(0.0f), glm::vec3(2097151.0f));
    return spread3(std::uint64_t(q.x)) | spread3(std::uint64_t(q.y)) << 1 |
           spread3(std::uint64_t(q.z)) << 2;
  }
};

// The local vertices of face f (the face opposite local vertex f).
constexpr int kFaceVerts[4][3] = {{1, 2, 3}, {0, 2, 3}, {0, 1, 3}, {0, 1, 2}};

// Face adjacency by bucketing faces on their lowest node id (a counting sort,
// linear in the number of faces), then matching the (middle, highest) id pairs
// inside each small bucket. The result depends only on the mesh, not on
// thread count: buckets are filled sequentially and matched independently.
void build_adjacency(TetMesh& m, std::size_t node_count, const Threading& threading) {
  const std::size_t n = m.tets.size();
  std::vector<std::uint32_t> start(node_count + 1, 0);
  auto sorted_face = [&](std::size_t t, int f) {
    const glm::uvec4& v = m.tets[t];
    std::uint32_t a = v[kFaceVerts[f][0]], b = v[kFaceVerts[f][1]], c = v[kFaceVerts[f][2]];
    if (a > b) std::swap(a, b);
    if (b > c) std::swap(b, c);
    if (a > b) std::swap(a, b);
    return glm::uvec3(a, b, c);
  };
  for (std::size_t t = 0; t < n; ++t)
    for (int f = 0; f < 4; ++f) ++start[sorted_face(t, f).x + 1];
  std::partial_sum(start.begin(), start.end(), start.begin());
  struct Rec {
    std::uint64_t key;
    std::uint32_t code;
  };
  std::vector<Rec> recs(4 * n);
  std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
  for (std::size_t t = 0; t < n; ++t)
    for (int f = 0; f < 4; ++f) {
      const glm::uvec3 s = sorted_face(t, f);
      recs[fill[s.x]++] = {(std::uint64_t(s.y) << 32) | s.z, std::uint32_t(4 * t + std::size_t(f))};
    }
  m.neighbors.assign(n, glm::uvec4(kNoNeighbor));
  parallel_for(node_count, 4096, threading, [&](std::size_t b0, std::size_t b1) {
    for (std::size_t a = b0; a < b1; ++a) {
      Rec* first = recs.data() + start[a];
      Rec* last = recs.data() + start[a + 1];
      std::sort(first, last, [](const Rec& x, const Rec& y) {
        return x.key != y.key ? x.key < y.key : x.code < y.code;
      });
      // Equal keys in pairs; a third copy of a face (a non-manifold or
      // duplicated cell) stays on the boundary.
      for (Rec* r = first; r + 1 < last; ++r) {
        if (r[0].key != r[1].key) continue;
        m.neighbors[r[0].code >> 2][r[0].code & 3] = r[1].code;
        m.neighbors[r[1].code >> 2][r[1].code & 3] = r[0].code;
        ++r;
      }
    }
  });
}

}  // namespace

class BoundaryBvh {
 public:
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  ~BoundaryBvh() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
};

namespace {

// An Embree intersection context carrying what the filter needs: the face to
// skip (the one the ray just left) and the outward normals.
struct EntryContext {
  RTCIntersectContext base;
  const TetMesh* mesh;
  std::uint32_t exclude;
};

// Keeps only front-facing boundary faces other than the excluded one, so that
// Embree returns the next place where the ray goes *into* the mesh.
void entry_filter(const RTCFilterFunctionNArguments* args) {
  const auto* ctx = reinterpret_cast<const EntryContext*>(args->context);
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] == 0) continue;
    const unsigned prim = RTCHitN_primID(args->hit, args->N, i);
    const glm::vec3 d(RTCRayN_dir_x(args->ray, args->N, i), RTCRayN_dir_y(args->ray, args->N, i),
                      RTCRayN_dir_z(args->ray, args->N, i));
    if (ctx->mesh->boundary_codes[prim] == ctx->exclude ||
        !(glm::dot(ctx->mesh->boundary_normals[prim], d) < 0.0f))
      args->valid[i] = 0;
  }
}

void build_boundary(TetMesh& m) {
  for (std::size_t t = 0; t < m.tets.size(); ++t)
    for (int f = 0; f < 4; ++f) {
      if (m.neighbors[t][f] != kNoNeighbor) continue;
      const glm::uvec4& v = m.tets[t];
      const glm::vec3 a(m.nodes[v[kFaceVerts[f][0]]]), b(m.nodes[v[kFaceVerts[f][1]]]),
          c(m.nodes[v[kFaceVerts[f][2]]]), apex(m.nodes[v[f]]);
      glm::vec3 nrm = glm::cross(b - a, c - a);
      // Outward: away from the cell's own fourth vertex, whatever the cell's orientation.
      const bool inward = glm::dot(nrm, apex - a) > 0.0f;
      if (inward) nrm = -nrm;
      m.boundary_codes.push_back(std::uint32_t(4 * t + std::size_t(f)));
      m.boundary_normals.push_back(nrm);
      const std::uint32_t ga = v[kFaceVerts[f][0]], gb = v[kFaceVerts[f][1]],
                          gc = v[kFaceVerts[f][2]];
      m.boundary_nodes.push_back(inward ? glm::uvec3(ga, gc, gb) : glm::uvec3(ga, gb, gc));
    }
  // Edge adjacency: the boundary's edges sorted by their (lower, higher)
  // node, the faces of an edge met exactly twice made neighbours.
  {
    struct Edge {
      std::uint64_t key;
      std::uint32_t face, k;
    };
    std::vector<Edge> edges;
    edges.reserve(3 * m.boundary_nodes.size());
    for (std::size_t b = 0; b < m.boundary_nodes.size(); ++b)
      for (std::uint32_t k = 0; k < 3; ++k) {
        const std::uint32_t i = m.boundary_nodes[b][int(k)],
                            j = m.boundary_nodes[b][int((k + 1) % 3)];
        edges.push_back(
            {std::uint64_t(std::min(i, j)) << 32 | std::max(i, j), std::uint32_t(b), k});
      }
    std::sort(edges.begin(), edges.end(), [](const Edge& x, const Edge& y) {
      return x.key != y.key ? x.key < y.key : x.face < y.face;
    });
    m.boundary_adjacent.assign(m.boundary_nodes.size(), glm::uvec3(kNoNeighbor));
    for (std::size_t i = 0; i < edges.size();) {
      std::size_t j = i + 1;
      while (j < edges.size() && edges[j].key == edges[i].key) ++j;
      if (j - i == 2) {
        m.boundary_adjacent[edges[i].face][int(edges[i].k)] = edges[i + 1].face;
        m.boundary_adjacent[edges[i + 1].face][int(edges[i + 1].k)] = edges[i].face;
      }
      i = j;
    }
  }
  m.boundary_star_offsets.assign(m.nodes.size() + 1, 0);
  for (std::uint32_t code : m.boundary_codes)
    for (int k = 0; k < 3; ++k)
      ++m.boundary_star_offsets[m.tets[code >> 2][kFaceVerts[code & 3][k]] + 1];
  std::partial_sum(m.boundary_star_offsets.begin(), m.boundary_star_offsets.end(),
                   m.boundary_star_offsets.begin());
  m.boundary_star.resize(m.boundary_star_offsets.back());
  {
    std::vector<std::uint32_t> fill(m.boundary_star_offsets.begin(),
                                    m.boundary_star_offsets.end() - 1);
    for (std::size_t b = 0; b < m.boundary_codes.size(); ++b)
      for (int k = 0; k < 3; ++k)
        m.boundary_star
            [fill[m.tets[m.boundary_codes[b] >> 2][kFaceVerts[m.boundary_codes[b] & 3][k]]]++] =
            std::uint32_t(b);
  }
  m.bvh = std::make_unique<BoundaryBvh>();
  m.bvh->device = rtcNewDevice(nullptr);
  if (!m.bvh->device) throw Error(ErrorKind::Unsupported, "Embree could not create a device");
  m.bvh->scene = rtcNewScene(m.bvh->device);
  rtcSetSceneFlags(m.bvh->scene, RTC_SCENE_FLAG_ROBUST);
  RTCGeometry geom = rtcNewGeometry(m.bvh->device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(
      geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), m.nodes.size()));
  for (std::size_t i = 0; i < m.nodes.size(); ++i)
    for (int a = 0; a < 3; ++a) vb[3 * i + std::size_t(a)] = m.nodes[i][a];
  auto* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0,
                                                            RTC_FORMAT_UINT3, 3 * sizeof(unsigned),
                                                            m.boundary_codes.size()));
  for (std::size_t i = 0; i < m.boundary_codes.size(); ++i) {
    const std::uint32_t t = m.boundary_codes[i] >> 2, f = m.boundary_codes[i] & 3;
    for (int k = 0; k < 3; ++k) ib[3 * i + std::size_t(k)] = m.tets[t][kFaceVerts[f][k]];
  }
  rtcSetGeometryIntersectFilterFunction(geom, entry_filter);
  rtcCommitGeometry(geom);
  rtcAttachGeometry(m.bvh->scene, geom);
  rtcReleaseGeometry(geom);
  rtcCommitScene(m.bvh->scene);
}

// True when the mesh fills one convex region: no tetrahedron is flat, every
// edge of the boundary belongs to exactly two boundary faces, the boundary
// is connected through its edges, and at every boundary edge the far vertex
// of each face lies on or behind the other face's plane (a convex dihedral).
// A closed, connected, locally convex set is convex (Tietze-Nakajima), so a
// straight ray leaves it once and the walk needs no search for a re-entry.
// The signs are taken in double; a coplanar pair (a grid's side) gives an
// exact 0, and any doubt answers "not convex", which only costs the search.
bool fills_convex_region(const TetMesh& m) {
  const std::size_t nf = m.boundary_codes.size();
  if (nf < 4) return false;
  auto pos = [&](std::uint32_t n) { return glm::dvec3(glm::vec3(m.nodes[n])); };
  std::atomic<bool> flat{false};
  parallel_for(m.tets.size(), 16384, Threading{}, [&](std::size_t begin, std::size_t end) {
    for (std::size_t t = begin; t < end && !flat.load(std::memory_order_relaxed); ++t) {
      const glm::uvec4& v = m.tets[t];
      const glm::dvec3 a = pos(v[0]);
      if (glm::dot(glm::cross(pos(v[1]) - a, pos(v[2]) - a), pos(v[3]) - a) == 0.0)
        flat.store(true, std::memory_order_relaxed);
    }
  });
  if (flat) return false;
  struct Edge {
    std::uint32_t lo, hi, face, far;
  };
  std::vector<Edge> edges;
  edges.reserve(3 * nf);
  std::vector<std::array<std::uint32_t, 3>> verts(nf);
  std::vector<glm::dvec3> normals(nf);  // outward, from the cell's fourth vertex
  for (std::size_t b = 0; b < nf; ++b) {
    const std::uint32_t code = m.boundary_codes[b];
    const glm::uvec4& v = m.tets[code >> 2];
    for (int k = 0; k < 3; ++k) verts[b][std::size_t(k)] = v[kFaceVerts[code & 3][k]];
    const glm::dvec3 a = pos(verts[b][0]);
    glm::dvec3 n = glm::cross(pos(verts[b][1]) - a, pos(verts[b][2]) - a);
    if (glm::dot(n, pos(v[code & 3]) - a) > 0.0) n = -n;
    normals[b] = n;
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t i = verts[b][std::size_t(k)], j = verts[b][std::size_t((k + 1) % 3)];
      edges.push_back(
          {std::min(i, j), std::max(i, j), std::uint32_t(b), verts[b][std::size_t((k + 2) % 3)]});
    }
  }
  std::sort(edges.begin(), edges.end(), [](const Edge& x, const Edge& y) {
    return x.lo != y.lo ? x.lo < y.lo : x.hi != y.hi ? x.hi < y.hi : x.face < y.face;
  });
  std::vector<std::uint32_t> parent(nf);
  std::iota(parent.begin(), parent.end(), 0u);
  auto root = [&](std::uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  auto behind = [&](std::uint32_t face, std::uint32_t node) {
    return glm::dot(normals[face], pos(node) - pos(verts[face][0])) <= 0.0;
  };
  std::size_t components = nf;
  for (std::size_t i = 0; i < edges.size(); i += 2) {
    const Edge &e = edges[i], &f = edges[i + 1];
    const bool pair = i + 1 < edges.size() && f.lo == e.lo && f.hi == e.hi;
    const bool third = i + 2 < edges.size() && edges[i + 2].lo == e.lo && edges[i + 2].hi == e.hi;
    if (!pair || third || !behind(e.face, f.far) || !behind(f.face, e.far)) return false;
    const std::uint32_t r0 = root(e.face), r1 = root(f.face);
    if (r0 != r1) parent[r0] = r1, --components;
  }
  return components == 1;
}

}  // namespace

TetMesh::TetMesh() = default;
TetMesh::~TetMesh() = default;
TetMesh::TetMesh(TetMesh&&) noexcept = default;

std::size_t TetMesh::memory_bytes() const {
  // Embree's BVH is not reported by its API: count its buffers (12 B per node,
  // 12 B per triangle) and about 32 B of tree per triangle.
  return nodes.size() * sizeof(glm::vec4) + tets.size() * (sizeof(glm::uvec4) * 2) +
         cell_values.size() * sizeof(float) +
         boundary_codes.size() * (sizeof(std::uint32_t) + sizeof(glm::vec3) + 12 + 32 + 12) +
         boundary_star_offsets.size() * sizeof(std::uint32_t) + nodes.size() * 12 +
         boundary_nodes.size() * (sizeof(glm::uvec3) * 2);
}

bool TetMesh::next_entry(const glm::vec3& o, const glm::vec3& d, float t_from, float t_max,
                         std::uint32_t exclude_code, std::uint32_t& code, float& t) const {
  if (boundary_codes.empty() || !(t_from <= t_max)) return false;
  EntryContext ctx;
  rtcInitIntersectContext(&ctx.base);
  ctx.mesh = this;
  ctx.exclude = exclude_code;
  RTCRayHit rh{};
  rh.ray.org_x = o.x, rh.ray.org_y = o.y, rh.ray.org_z = o.z;
  rh.ray.dir_x = d.x, rh.ray.dir_y = d.y, rh.ray.dir_z = d.z;
  rh.ray.tnear = std::max(t_from, 0.0f);
  rh.ray.tfar = t_max;
  rh.ray.mask = 0xffffffffu;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(bvh->scene, &ctx.base, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return false;
  code = rh.hit.primID;
  t = rh.ray.tfar;
  return true;
}

std::vector<std::uint32_t> TetMesh::locate_all(const glm::vec3& p) const {
  std::vector<std::pair<double, std::uint32_t>> found;
  const glm::dvec3 q(p);
  const double tol = 1e-6;
  for (std::size_t t = 0; t < tets.size(); ++t) {
    const glm::uvec4& v = tets[t];
    const glm::vec3 a(nodes[v[0]]), b(nodes[v[1]]), c(nodes[v[2]]), d(nodes[v[3]]);
    const glm::vec3 lo = glm::min(glm::min(a, b), glm::min(c, d)),
                    hi = glm::max(glm::max(a, b), glm::max(c, d));
    const glm::vec3 pad = 1e-6f * (hi - lo);
    if (glm::any(glm::lessThan(p, lo - pad)) || glm::any(glm::greaterThan(p, hi + pad))) continue;
    const glm::dvec3 A(a), B(b), C(c), D(d);
    auto vol4 = [](const glm::dvec3& w, const glm::dvec3& x, const glm::dvec3& y,
                   const glm::dvec3& z) { return glm::dot(glm::cross(x - w, y - w), z - w); };
    const double vol = vol4(A, B, C, D);
    if (vol == 0.0) continue;
    // Barycentric coordinates as ratios of signed volumes: orientation-free.
    const double l0 = vol4(q, B, C, D) / vol, l1 = vol4(A, q, C, D) / vol,
                 l2 = vol4(A, B, q, D) / vol, l3 = vol4(A, B, C, q) / vol;
    const double depth = std::min(std::min(l0, l1), std::min(l2, l3));
    if (depth >= -tol) found.push_back({-depth, std::uint32_t(t)});
  }
  std::sort(found.begin(), found.end());
  std::vector<std::uint32_t> out;
  for (const auto& f : found) out.push_back(f.second);
  return out;
}

std::uint32_t TetMesh::locate(const glm::vec3& p) const {
  const std::vector<std::uint32_t> all = locate_all(p);
  return all.empty() ? kNoCell : all.front();
}

std::shared_ptr<const TetMesh> prepare_tet_mesh(const UnstructuredVolumeObject& volume,
                                                const TetMeshOptions& options) {
  if (auto e = volume.validate()) throw *e;
  const auto t0 = Clock::now();
  auto mesh = std::make_shared<TetMesh>();
  TetMesh& m = *mesh;
  m.source_cells = volume.cell_count();
  LinearTetrahedra lin = decompose_to_tetrahedra(volume);
  const auto t1 = Clock::now();

  // Weld nodes at identical positions, so that cells meeting at duplicated
  // nodes still share faces; a welded node keeps the lowest index's value.
  const std::size_t n_in = lin.positions.size();
  std::vector<std::uint32_t> order(n_in);
  std::iota(order.begin(), order.end(), 0u);
  auto less_pos = [&](std::uint32_t i, std::uint32_t j) {
    const glm::vec3 &a = lin.positions[i], &b = lin.positions[j];
    if (a.x != b.x) return a.x < b.x;
    if (a.y != b.y) return a.y < b.y;
    if (a.z != b.z) return a.z < b.z;
    return i < j;
  };
  tbb::parallel_sort(order.begin(), order.end(), less_pos);
  std::vector<std::uint32_t> rep(n_in);
  for (std::size_t k = 0; k < n_in; ++k) {
    const std::uint32_t i = order[k];
    rep[i] = (k > 0 && lin.positions[order[k - 1]] == lin.positions[i]) ? rep[order[k - 1]] : i;
  }
  const auto t2 = Clock::now();

  // Keep the representatives that a tetrahedron uses, in Morton or input order.
  Bounds box;
  for (const glm::vec3& p : lin.positions) box.extend(p);
  m.origin = box.empty() ? glm::dvec3(0.0) : 0.5 * (glm::dvec3(box.min) + glm::dvec3(box.max));
  std::vector<std::uint8_t> used(n_in, 0);
  std::vector<glm::uvec4> tets;
  std::vector<std::uint32_t> source;
  tets.reserve(lin.tets.size());
  for (std::size_t t = 0; t < lin.tets.size(); ++t) {
    glm::uvec4 v = lin.tets[t];
    for (int k = 0; k < 4; ++k) v[k] = rep[v[k]];
    if (v[0] == v[1] || v[0] == v[2] || v[0] == v[3] || v[1] == v[2] || v[1] == v[3] ||
        v[2] == v[3]) {
      ++m.dropped_tets;
      continue;
    }
    for (int k = 0; k < 4; ++k) used[v[k]] = 1;
    tets.push_back(v);
    source.push_back(lin.source[t]);
  }
  std::vector<std::uint32_t> nodes_kept;
  for (std::uint32_t i = 0; i < n_in; ++i)
    if (used[i])
      nodes_kept.push_back(i);
    else if (rep[i] != i)
      ++m.welded_nodes;
  const MortonQuantizer mq(box);
  if (options.morton_order) {
    std::vector<std::pair<std::uint64_t, std::uint32_t>> keys(nodes_kept.size());
    for (std::size_t k = 0; k < keys.size(); ++k)
      keys[k] = {mq.key(lin.positions[nodes_kept[k]]), nodes_kept[k]};
    tbb::parallel_sort(keys.begin(), keys.end());
    for (std::size_t k = 0; k < keys.size(); ++k) nodes_kept[k] = keys[k].second;
  }
  std::vector<std::uint32_t> new_index(n_in, kNoCell);
  m.nodes.resize(nodes_kept.size());
  for (std::size_t k = 0; k < nodes_kept.size(); ++k) {
    const std::uint32_t i = nodes_kept[k];
    new_index[i] = std::uint32_t(k);
    const glm::vec3 p(glm::dvec3(lin.positions[i]) - m.origin);
    m.nodes[k] = glm::vec4(p, lin.values.empty() ? 0.0f : lin.values[i]);
    m.bounds.extend(p);
  }
  std::vector<std::uint32_t> tet_order(tets.size());
  std::iota(tet_order.begin(), tet_order.end(), 0u);
  if (options.morton_order) {
    std::vector<std::pair<std::uint64_t, std::uint32_t>> keys(tets.size());
    for (std::size_t t = 0; t < tets.size(); ++t) {
      const glm::uvec4& v = tets[t];
      const glm::vec3 c = 0.25f * (lin.positions[v[0]] + lin.positions[v[1]] + lin.positions[v[2]] +
                                   lin.positions[v[3]]);
      keys[t] = {mq.key(c), std::uint32_t(t)};
    }
    tbb::parallel_sort(keys.begin(), keys.end());
    for (std::size_t t = 0; t < tets.size(); ++t) tet_order[t] = keys[t].second;
  }
  m.tets.resize(tets.size());
  const bool cell_data = volume.values.empty() && !volume.cell_values.empty();
  if (cell_data) m.cell_values.resize(tets.size());
  for (std::size_t t = 0; t < tets.size(); ++t) {
    const glm::uvec4& v = tets[tet_order[t]];
    m.tets[t] = glm::uvec4(new_index[v[0]], new_index[v[1]], new_index[v[2]], new_index[v[3]]);
    if (cell_data) {
      const std::size_t c = source[tet_order[t]];
      if (volume.veclen == 1) {
        m.cell_values[t] = float(volume.cell_values.at(c));
      } else {
        const double x = volume.cell_values.at(3 * c), y = volume.cell_values.at(3 * c + 1),
                     z = volume.cell_values.at(3 * c + 2);
        m.cell_values[t] = float(std::sqrt(x * x + y * y + z * z));
      }
    }
  }
  m.has_node_values = !lin.values.empty();
  const auto t3 = Clock::now();

  build_adjacency(m, m.nodes.size(), Threading{});
  const auto t4 = Clock::now();
  build_boundary(m);
  m.convex = fills_convex_region(m);
  const auto t5 = Clock::now();

  // Value range and a typical edge length (sampled: it only sizes a table).
  float lo = INFINITY, hi = -INFINITY;
  if (m.has_node_values)
    for (const glm::vec4& n : m.nodes) lo = std::min(lo, n.w), hi = std::max(hi, n.w);
  for (float v : m.cell_values) lo = std::min(lo, v), hi = std::max(hi, v);
  m.value_min = lo <= hi ? lo : 0.0f;
  m.value_max = lo <= hi ? hi : 0.0f;
  double sum = 0.0;
  std::size_t count = 0;
  const std::size_t stride = std::max<std::size_t>(1, m.tets.size() / 65536);
  for (std::size_t t = 0; t < m.tets.size(); t += stride) {
    const glm::uvec4& v = m.tets[t];
    for (int a = 0; a < 4; ++a)
      for (int b = a + 1; b < 4; ++b)
        sum += glm::length(glm::vec3(m.nodes[v[a]]) - glm::vec3(m.nodes[v[b]]));
    count += 6;
  }
  m.mean_edge_length = count ? sum / double(count) : 0.0;
  m.timings = {ms_between(t0, t1), ms_between(t1, t2), ms_between(t2, t3),
               ms_between(t3, t4), ms_between(t4, t5), ms_between(t0, Clock::now())};
  return mesh;
}

}  // namespace tsubu::detail
