#include "render/node_gradients.hpp"

#include <algorithm>
#include <variant>

namespace tsubu::detail {

namespace {

// d/di of the nodes v[0], v[s], ... (n of them) at node i, stride s.
template <class T>
inline float node_difference(const T* v, int i, int n, std::ptrdiff_t s) {
  if (n < 2) return 0.0f;
  if (i == 0) return float(v[s]) - float(v[0]);
  if (i == n - 1) return float(v[0]) - float(v[-s]);
  return (float(v[s]) - float(v[-s])) * 0.5f;
}

template <class T>
void build_typed(const T* v, glm::ivec3 n, NodeGradients& out, const Threading& threading) {
  const std::ptrdiff_t sy = n.x, sz = std::ptrdiff_t(n.x) * n.y;
  const std::size_t rows = std::size_t(n.y) * std::size_t(n.z);
  parallel_for(rows, 64, threading, [&](std::size_t r0, std::size_t r1) {
    for (std::size_t r = r0; r < r1; ++r) {
      const int j = int(r % std::size_t(n.y)), k = int(r / std::size_t(n.y));
      const T* row = v + std::ptrdiff_t(r) * sy;
      glm::vec4* dst = out.g.data() + std::ptrdiff_t(r) * out.stride_y;
      for (int i = 0; i < n.x; ++i) {
        const T* at = row + i;
        dst[i] = glm::vec4(node_difference(at, i, n.x, 1), node_difference(at, j, n.y, sy),
                           node_difference(at, k, n.z, sz), 0.0f);
      }
      if (n.x == 1) dst[1] = dst[0];
    }
  });
}

}  // namespace

NodeGradients build_node_gradients(const StructuredVolumeObject& volume,
                                   const Threading& threading) {
  NodeGradients ng;
  const glm::ivec3 n(volume.dims);
  ng.dims = glm::ivec3(std::max(n.x, 2), n.y, n.z);
  ng.stride_y = ng.dims.x;
  ng.stride_z = std::ptrdiff_t(ng.dims.x) * ng.dims.y;
  ng.oy = n.y > 1 ? ng.stride_y : 0;
  ng.oz = n.z > 1 ? ng.stride_z : 0;
  ng.g.resize(std::size_t(ng.stride_z) * std::size_t(ng.dims.z));
  std::visit([&](const auto& arr) { build_typed(arr.data(), n, ng, threading); },
             volume.values.variant());
  return ng;
}

}  // namespace tsubu::detail
