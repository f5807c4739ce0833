// Per-node gradients of a structured volume, for VolumeGradient::NodeDifferences:
// central differences at the nodes, cached with the renderer (MacroCellCache)
// and interpolated trilinearly at a shaded sample, instead of six
// interpolations of the field around it. Internal to the library.
#pragma once

#include <cstddef>

#include "core/raw_buffer.hpp"
#include "render/volume_sampler.hpp"
#include "tsubu/core/parallel.hpp"
#include "tsubu/object/structured_volume_object.hpp"

namespace tsubu::detail {

// The gradient in index units at every node: (v[i+1] - v[i-1]) / 2 inside,
// one-sided at the faces (v[1] - v[0], v[n-1] - v[n-2]; never against a zero
// outside), 0 along an axis of one node; a NaN node gives NaN to its
// neighbours' gradients (such a sample keeps its unshaded colour). Stored as
// (gx, gy, gz, 0), x fastest, with an x axis of one node stored twice, so that
// the nodes x and x + 1 of every cell are adjacent (the SIMD march reads both
// with one 32-byte load).
struct NodeGradients {
  RawBuffer<glm::vec4> g;
  glm::ivec3 dims{0};  // the stored nodes (x at least 2)
  std::ptrdiff_t stride_y = 0, stride_z = 0;
  std::ptrdiff_t oy = 0, oz = 0;  // offset to the +1 neighbour along y, z (0: one node)

  std::size_t bytes() const { return g.size() * sizeof(glm::vec4); }
};

NodeGradients build_node_gradients(const StructuredVolumeObject& volume,
                                   const Threading& threading);

// The gradient at a sample of cell c (GridSampler::locate of the volume's own
// grid): per component, lerps along y, then z, then x (a + t (b - a), the
// order the SIMD march's corner-pair loads give it; volume_simd_ops.hpp).
TSUBU_HOT_INLINE glm::vec3 interpolate_gradient(const NodeGradients& ng, const GridCell& c) {
  const glm::vec4* p = ng.g.data() + (c.i.x + c.i.y * ng.stride_y + c.i.z * ng.stride_z);
  const auto lerp = [](const glm::vec4& a, const glm::vec4& b, float t) { return a + t * (b - a); };
  glm::vec4 z[2];
  for (int s = 0; s < 2; ++s) {
    const glm::vec4 y0 = lerp(p[s], p[s + ng.oy], c.f.y);
    const glm::vec4 y1 = lerp(p[s + ng.oz], p[s + ng.oy + ng.oz], c.f.y);
    z[s] = lerp(y0, y1, c.f.z);
  }
  return glm::vec3(lerp(z[0], z[1], c.f.x));
}

}  // namespace tsubu::detail
