#include "tsubu/filter/external_faces.hpp"

#include <algorithm>
#include <array>
#include <limits>
#include <vector>

#include "filter/cell_split.hpp"

namespace tsubu {

namespace {

using detail::CellFace;

// VTK_TETRA's faces, and the corner faces of the quadratic cells.
constexpr std::array<CellFace, 4> kTetFaces{
    {{3, {0, 1, 3, 0}}, {3, {1, 2, 3, 0}}, {3, {2, 0, 3, 0}}, {3, {0, 2, 1, 0}}}};

std::span<const CellFace> faces_of(CellType t) {
  switch (t) {
    case CellType::Tetrahedra:
    case CellType::QuadraticTetrahedra:
      return kTetFaces;
    case CellType::Hexahedra:
    case CellType::QuadraticHexahedra:
      return detail::kHexFaces;
    case CellType::Prism:
      return detail::kPrismFaces;
    case CellType::Pyramid:
      return detail::kPyramidFaces;
    case CellType::Mixed:
      break;
  }
  return {};
}

int corner_count(CellType t) {
  switch (t) {
    case CellType::QuadraticTetrahedra:
      return 4;
    case CellType::QuadraticHexahedra:
      return 8;
    default:
      return nodes_per_cell(t);
  }
}

// A face's identity: its global node ids sorted, padded with the largest id.
struct FaceRecord {
  std::array<std::uint32_t, 4> key;
  std::uint64_t cell;
  std::uint8_t face;
};

}  // namespace

PolygonObject external_faces(const UnstructuredVolumeObject& volume,
                             const ExternalFacesOptions& options) {
  if (auto e = volume.validate()) throw *e;
  const std::size_t cells = volume.cell_count();
  std::size_t total = 0;
  for (std::size_t c = 0; c < cells; ++c) total += faces_of(volume.type_of(c)).size();
  std::vector<FaceRecord> faces(total);
  std::size_t next = 0;
  for (std::size_t c = 0; c < cells; ++c) {
    const auto g = volume.cell(c);
    const auto fs = faces_of(volume.type_of(c));
    for (std::size_t f = 0; f < fs.size(); ++f) {
      FaceRecord& r = faces[next++];
      r.key.fill(std::numeric_limits<std::uint32_t>::max());
      for (int k = 0; k < fs[f].count; ++k) r.key[std::size_t(k)] = g[fs[f].v[std::size_t(k)]];
      std::sort(r.key.begin(), r.key.begin() + fs[f].count);
      r.cell = c;
      r.face = std::uint8_t(f);
    }
  }
  // Equal keys are neighbours after the sort; a key seen once is external.
  // The sort is total (key, then cell and face), so the output order does not
  // depend on the sort's algorithm.
  std::sort(faces.begin(), faces.end(), [](const FaceRecord& a, const FaceRecord& b) {
    if (a.key != b.key) return a.key < b.key;
    return a.cell != b.cell ? a.cell < b.cell : a.face < b.face;
  });
  std::vector<FaceRecord> outer;
  for (std::size_t i = 0; i < faces.size();) {
    std::size_t j = i + 1;
    while (j < faces.size() && faces[j].key == faces[i].key) ++j;
    if (j == i + 1) outer.push_back(faces[i]);
    i = j;
  }
  std::sort(outer.begin(), outer.end(), [](const FaceRecord& a, const FaceRecord& b) {
    return a.cell != b.cell ? a.cell < b.cell : a.face < b.face;
  });

  // Keep only the nodes the faces use, in their original order.
  constexpr std::uint32_t kUnused = std::numeric_limits<std::uint32_t>::max();
  std::vector<std::uint32_t> remap(volume.node_count(), kUnused);
  for (const FaceRecord& r : outer)
    for (std::uint32_t v : r.key)
      if (v != kUnused) remap[v] = 0;
  std::uint32_t used = 0;
  for (std::uint32_t& m : remap)
    if (m != kUnused) m = used++;

  PolygonObject out;
  out.xform = volume.xform;
  out.opacity = options.opacity;
  out.color = options.color;
  out.positions = Array<glm::vec3>(used);
  for (std::size_t v = 0; v < remap.size(); ++v)
    if (remap[v] != kUnused) out.positions[remap[v]] = volume.positions[v];

  std::vector<glm::uvec3> tris;
  tris.reserve(outer.size() * 2);
  for (const FaceRecord& r : outer) {
    const auto g = volume.cell(r.cell);
    const CellType type = volume.type_of(r.cell);
    const CellFace& f = faces_of(type)[r.face];
    // Outwards: away from the centroid of the cell's corners.
    glm::vec3 centre(0.0f);
    const int corners = corner_count(type);
    for (int k = 0; k < corners; ++k) centre += volume.positions[g[std::size_t(k)]];
    centre /= float(corners);
    std::array<std::uint32_t, 4> v{};
    for (int k = 0; k < f.count; ++k) v[std::size_t(k)] = g[f.v[std::size_t(k)]];
    // Start at the lowest id: a quadrilateral is then cut through it.
    int m = 0;
    for (int k = 1; k < f.count; ++k)
      if (v[std::size_t(k)] < v[std::size_t(m)]) m = k;
    std::array<std::uint32_t, 4> q{};
    for (int k = 0; k < f.count; ++k) q[std::size_t(k)] = v[std::size_t((m + k) % f.count)];
    const glm::vec3 p0 = volume.positions[q[0]], p1 = volume.positions[q[1]],
                    p2 = volume.positions[q[2]];
    const glm::vec3 n = glm::cross(p1 - p0, p2 - p0);
    const bool flip = glm::dot(n, p0 - centre) < 0.0f;
    auto emit = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c) {
      tris.push_back(flip ? glm::uvec3(remap[a], remap[c], remap[b])
                          : glm::uvec3(remap[a], remap[b], remap[c]));
    };
    emit(q[0], q[1], q[2]);
    if (f.count == 4) emit(q[0], q[2], q[3]);
  }
  out.triangles = Array<glm::uvec3>(tris.size());
  std::copy(tris.begin(), tris.end(), out.triangles.data());

  if (options.transfer_function && !volume.values.empty()) {
    const TransferFunction& tf = *options.transfer_function;
    const ValueRange range = volume.range();
    const double span = range.max - range.min;
    out.color_binding = ColorBinding::Vertex;
    out.colors = Array<glm::u8vec3>(used);
    const auto veclen = std::size_t(std::max(1, volume.veclen));
    for (std::size_t v = 0; v < remap.size(); ++v) {
      if (remap[v] == kUnused) continue;
      const double value = volume.values.at(v * veclen);
      const glm::vec4 c =
          tf.has_range()
              ? tf.sample(float(value))
              : tf.sample_normalized(span > 0.0 ? float((value - range.min) / span) : 0.0f);
      out.colors[remap[v]] = {to_unorm8(c.r), to_unorm8(c.g), to_unorm8(c.b)};
    }
  }
  return out;
}

}  // namespace tsubu
