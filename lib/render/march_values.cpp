#include "render/march_values.hpp"

#include <algorithm>
#include <cstring>
#include <variant>

namespace tsubu::detail {

namespace {

constexpr std::size_t kLine = 64;

// One line more where `bytes` is a multiple of `period` (a stride that maps
// consecutive rows or slices to few cache sets).
std::ptrdiff_t pad(std::ptrdiff_t nodes, std::size_t element_bytes, std::size_t period) {
  const std::size_t bytes = std::size_t(nodes) * element_bytes;
  return bytes > 0 && bytes % period == 0 ? nodes + std::ptrdiff_t(kLine / element_bytes) : nodes;
}

}  // namespace

NodeStrides dense_strides(glm::ivec3 dims) {
  return {std::ptrdiff_t(dims.x), std::ptrdiff_t(dims.x) * dims.y};
}

NodeStrides padded_strides(glm::ivec3 dims, std::size_t element_bytes) {
  NodeStrides s;
  s.y = pad(dims.x, element_bytes, 4096);
  s.z = pad(s.y * dims.y, element_bytes, 1024);
  return s;
}

MarchValues::MarchValues(const StructuredVolumeObject& volume, NodeStrides strides,
                         const Threading& threading)
    : strides_(strides) {
  const glm::ivec3 n(volume.dims);
  const std::size_t e = size_of(volume.values.type());
  bytes_.resize(std::size_t(strides.z) * std::size_t(n.z) * e);
  std::visit(
      [&](const auto& arr) {
        using T = typename std::decay_t<decltype(arr)>::value_type;
        const T* src = arr.data();
        T* dst = reinterpret_cast<T*>(bytes_.data());
        const std::size_t rows = std::size_t(n.y) * std::size_t(n.z);
        parallel_for(rows, 256, threading, [&](std::size_t r0, std::size_t r1) {
          for (std::size_t r = r0; r < r1; ++r) {
            const std::ptrdiff_t y = std::ptrdiff_t(r % std::size_t(n.y)),
                                 z = std::ptrdiff_t(r / std::size_t(n.y));
            T* row = dst + z * strides.z + y * strides.y;
            std::memcpy(row, src + std::ptrdiff_t(r) * n.x, std::size_t(n.x) * sizeof(T));
            std::memset(row + n.x, 0, std::size_t(strides.y - n.x) * sizeof(T));
            if (y == n.y - 1) {  // the slice's padding after its last row
              T* end = dst + z * strides.z + std::ptrdiff_t(n.y) * strides.y;
              std::memset(end, 0,
                          std::size_t(strides.z - std::ptrdiff_t(n.y) * strides.y) * sizeof(T));
            }
          }
        });
      },
      volume.values.variant());
}

glm::ivec3 MarchBricks::brick_count(glm::ivec3 dims) {
  return glm::max((dims - 1 + (kCells - 1)) / kCells, glm::ivec3(1));
}

std::size_t MarchBricks::bytes_for(glm::ivec3 dims) {
  const glm::ivec3 b = brick_count(dims);
  return std::size_t(b.x) * std::size_t(b.y) * std::size_t(b.z) * std::size_t(kBrick) *
         sizeof(float);
}

bool MarchBricks::applies(const StructuredVolumeObject& volume) {
  const glm::ivec3 n(volume.dims);
  return volume.values.type() == DataType::F32 && n.x >= 2 && n.y >= 2 && n.z >= 2 &&
         bytes_for(n) / sizeof(float) < (std::size_t(1) << 31) - std::size_t(kBrick);
}

MarchBricks::MarchBricks(const StructuredVolumeObject& volume, const Threading& threading) {
  const glm::ivec3 n(volume.dims);
  bricks_ = brick_count(n);
  values_.resize(bytes_for(n) / sizeof(float));
  const float* src = volume.values.get_if<float>()->data();
  const std::ptrdiff_t sy = n.x, sz = std::ptrdiff_t(n.x) * n.y;
  const glm::ivec3 nb = bricks_;
  const std::size_t count = std::size_t(nb.x) * std::size_t(nb.y) * std::size_t(nb.z);
  parallel_for(count, 16, threading, [&](std::size_t b0, std::size_t b1) {
    for (std::size_t b = b0; b < b1; ++b) {
      const int bx = int(b % std::size_t(nb.x)),
                by = int(b / std::size_t(nb.x) % std::size_t(nb.y)),
                bz = int(b / (std::size_t(nb.x) * std::size_t(nb.y)));
      float* dst = values_.data() + std::ptrdiff_t(b) * kBrick;
      std::fill(dst, dst + kBrick, 0.0f);
      const glm::ivec3 o(bx * kCells, by * kCells, bz * kCells);
      const glm::ivec3 m = glm::min(glm::ivec3(kNodes), n - o);  // nodes of the brick in the grid
      for (int z = 0; z < m.z; ++z)
        for (int y = 0; y < m.y; ++y)
          std::memcpy(dst + z * kSlice + y * kRow, src + (o.z + z) * sz + (o.y + y) * sy + o.x,
                      std::size_t(m.x) * sizeof(float));
    }
  });
}

}  // namespace tsubu::detail
