// The structured volume's values as the marches read them (VolumeLayout):
// the object's own array, or a copy whose slice stride (and, where rows are
// whole multiples of 4 KiB, row stride) is padded by one cache line, or (for
// the exact unshaded SIMD march of float values, MarchBricks below) a copy in
// bricks of 16³ cells.
//
// Why: a cell's fetch reads the rows (y, z), (y + 1, z), (y, z + 1) and
// (y + 1, z + 1). With x fastest and a slice of 256 x 256 floats, slices are
// 256 KiB apart, a multiple of the 4 KiB over which a 32 KiB 8-way L1 maps its
// 64 sets (and of the 64 KiB of a 512 KiB 8-way L2's 1024 sets), so every
// slice's line at one (x, y) falls in the same set: a ray crossing slices, the
// other rays of the tile beside it and the cells prefetched ahead of them all
// compete for 8 ways and evict each other. With one line more per slice, slice
// z + 1 starts one set further on, and the lines spread over every set
// (docs/structured_volumes.md, "2026-12-17, 08:20"). The copy holds the same
// values, so the image does not change; only the time and the memory do.
// Internal to the library.
#pragma once

#include <cstddef>
#include <cstdint>

#include "core/raw_buffer.hpp"
#include "tsubu/core/parallel.hpp"
#include "tsubu/object/structured_volume_object.hpp"

namespace tsubu::detail {

// Node strides of a layout: y and z (x is 1).
struct NodeStrides {
  std::ptrdiff_t y = 0, z = 0;
  bool operator==(const NodeStrides&) const = default;
};

// The dense strides of the object's array: n.x and n.x n.y.
NodeStrides dense_strides(glm::ivec3 dims);

// The padded layout's strides for nodes of `element_bytes` (1, 2, 4 or 8):
// a slice whose bytes are a multiple of 1 KiB (so that consecutive slices
// visit at most 4 of the L1's 64 sets at one (x, y)) gets 64 bytes more, which
// makes its length an odd number of cache lines (then consecutive slices
// start in every set in turn); a row whose bytes are a multiple of 4 KiB gets
// 64 bytes more. Other strides stay dense. Equal to dense_strides when
// nothing needs padding.
NodeStrides padded_strides(glm::ivec3 dims, std::size_t element_bytes);

// A copy of the volume's values in the layout `strides` (the padding between
// rows and slices is zero-filled and never read). Move-only.
class MarchValues {
 public:
  MarchValues() = default;
  MarchValues(const StructuredVolumeObject& volume, NodeStrides strides,
              const Threading& threading);

  // The values as T (the volume's own value type).
  template <class T>
  const T* data() const {
    return reinterpret_cast<const T*>(bytes_.data());
  }
  NodeStrides strides() const { return strides_; }
  std::size_t bytes() const { return bytes_.size(); }

 private:
  RawBuffer<std::byte> bytes_;  // large: 2 MiB aligned; else operator new's alignment
  NodeStrides strides_;
};

// The bricked copy of float values (VolumeLayout::Bricked) that the exact,
// unshaded SIMD march reads: the grid's cells in bricks of kCells³, brick
// (bx, by, bz) at ((bz nb.y + by) nb.x + bx) kBrick floats, holding the nodes
// kCells b .. kCells b + kCells of each axis (kNodes³, x fastest, rows kRow
// and slices kSlice floats apart; a brick's far faces are the next brick's
// near faces, repeated). Every cell's 8 corners then lie in one brick, within
// kSlice + kRow + 2 floats: the 4 lines of a cell's rows are about 1 KiB
// apart instead of a slice (docs/structured_volumes.md, "Layout"). Nodes
// past the grid's last (in the last bricks) are zero and never read: a cell's
// first node is at most n - 2. Move-only.
class MarchBricks {
 public:
  static constexpr int kCells = 16, kShift = 4, kNodes = kCells + 1;
  static constexpr std::ptrdiff_t kRow = kNodes, kSlice = kNodes * kNodes;
  // kNodes³ = 4913 floats rounded up to whole 64-byte lines.
  static constexpr std::ptrdiff_t kBrick = (kNodes * kSlice + 15) / 16 * 16;

  MarchBricks() = default;
  // Float values, at least two nodes on every axis (applies()).
  MarchBricks(const StructuredVolumeObject& volume, const Threading& threading);

  // The bricks per axis for a grid of `dims` nodes: ceil((n - 1) / kCells).
  static glm::ivec3 brick_count(glm::ivec3 dims);
  // The copy's bytes for a grid of `dims` nodes.
  static std::size_t bytes_for(glm::ivec3 dims);
  // Whether a volume can be bricked: float values, two nodes or more on every
  // axis, and every float of the copy addressable by an int32 index.
  static bool applies(const StructuredVolumeObject& volume);

  const float* data() const { return values_.data(); }
  glm::ivec3 bricks() const { return bricks_; }
  std::size_t bytes() const { return values_.size() * sizeof(float); }

 private:
  RawBuffer<float> values_;
  glm::ivec3 bricks_{0};
};

}  // namespace tsubu::detail
