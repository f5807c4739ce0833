#include "render/march_values.hpp"

#include <cstring>
#include <utility>
#include <variant>

#include "tsubu/core/large_allocation.hpp"

namespace tsubu::detail {

namespace {

constexpr std::size_t kLine = 64;
constexpr std::size_t kAlign = 64;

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
  bytes_ = std::size_t(strides.z) * std::size_t(n.z) * e;
  data_ = allocate_large(bytes_, kAlign);
  std::visit(
      [&](const auto& arr) {
        using T = typename std::decay_t<decltype(arr)>::value_type;
        const T* src = arr.data();
        T* dst = static_cast<T*>(data_);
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

MarchValues::MarchValues(MarchValues&& o) noexcept
    : data_(std::exchange(o.data_, nullptr)),
      bytes_(std::exchange(o.bytes_, 0)),
      strides_(o.strides_) {}

MarchValues& MarchValues::operator=(MarchValues&& o) noexcept {
  if (this != &o) {
    release();
    data_ = std::exchange(o.data_, nullptr);
    bytes_ = std::exchange(o.bytes_, 0);
    strides_ = o.strides_;
  }
  return *this;
}

MarchValues::~MarchValues() {
  release();
}

void MarchValues::release() noexcept {
  deallocate_large(data_, bytes_, kAlign);
  data_ = nullptr;
  bytes_ = 0;
}

}  // namespace tsubu::detail
