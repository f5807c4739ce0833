#include "object/validate_util.hpp"

#include <algorithm>
#include <cstring>
#include <limits>
#include <vector>

#include "tsubu/core/parallel.hpp"

namespace tsubu::detail {
namespace {

using V4 = float __attribute__((vector_size(16)));

constexpr std::size_t kBlock = std::size_t(1) << 15;  // points per block

std::size_t block_count(std::size_t n) { return (n + kBlock - 1) / kBlock; }

// True when every coordinate of p[begin, end) is finite. |x| <= FLT_MAX is
// false for NaN and for ±inf; no branch in the loop.
bool all_finite(const glm::vec3* p, std::size_t begin, std::size_t end) {
  const float* f = &p[begin].x;
  const std::size_t m = 3 * (end - begin);
  constexpr float kMax = std::numeric_limits<float>::max();
  unsigned bad = 0;
  for (std::size_t i = 0; i < m; ++i) bad |= unsigned(!(std::fabs(f[i]) <= kMax));
  return bad == 0;
}

}  // namespace

Validation check_finite_positions(const Array<glm::vec3>& p, const char* what) {
  const std::size_t n = p.size();
  const std::size_t blocks = block_count(n);
  std::vector<std::uint8_t> ok(blocks, 1);
  parallel_for(blocks, 1, Threading{}, [&](std::size_t b0, std::size_t b1) {
    for (std::size_t b = b0; b < b1; ++b)
      ok[b] = all_finite(p.data(), b * kBlock, std::min(n, (b + 1) * kBlock)) ? 1 : 0;
  });
  for (std::size_t b = 0; b < blocks; ++b) {
    if (ok[b]) continue;
    for (std::size_t i = b * kBlock; i < std::min(n, (b + 1) * kBlock); ++i) {
      const auto& v = p[i];
      if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z))
        return invalid_object(std::string(what) + "[" + std::to_string(i) + "] is not finite");
    }
  }
  return std::nullopt;
}

Bounds bounds_of_points(const Array<glm::vec3>& p, const glm::mat4& xform) {
  const std::size_t n = p.size();
  const std::size_t blocks = block_count(n);
  std::vector<Bounds> part(blocks);
  parallel_for(blocks, 1, Threading{}, [&](std::size_t b0, std::size_t b1) {
    for (std::size_t b = b0; b < b1; ++b) {
      // Four points (12 floats) per step into three 4-lane running minima
      // and maxima (lane k of vector j holds coordinate (4j + k) % 3):
      // element-wise compare and select, a NaN never replacing the running
      // value, as in Bounds::extend.
      const float* f = &p[0].x;
      const std::size_t i0 = b * kBlock, i1 = std::min(n, (b + 1) * kBlock);
      constexpr float kLo = std::numeric_limits<float>::max();
      constexpr float kHi = std::numeric_limits<float>::lowest();
      V4 lo[3] = {{kLo, kLo, kLo, kLo}, {kLo, kLo, kLo, kLo}, {kLo, kLo, kLo, kLo}};
      V4 hi[3] = {{kHi, kHi, kHi, kHi}, {kHi, kHi, kHi, kHi}, {kHi, kHi, kHi, kHi}};
      std::size_t i = i0;
      for (; i + 4 <= i1; i += 4)
        for (int j = 0; j < 3; ++j) {
          V4 x;
          std::memcpy(&x, f + 3 * i + 4 * std::size_t(j), sizeof x);
          lo[j] = x < lo[j] ? x : lo[j];
          hi[j] = x > hi[j] ? x : hi[j];
        }
      float l[3] = {kLo, kLo, kLo}, h[3] = {kHi, kHi, kHi};
      for (int j = 0; j < 3; ++j)
        for (int k = 0; k < 4; ++k) {
          const int c = (4 * j + k) % 3;
          l[c] = lo[j][k] < l[c] ? lo[j][k] : l[c];
          h[c] = hi[j][k] > h[c] ? hi[j][k] : h[c];
        }
      for (; i < i1; ++i)
        for (int c = 0; c < 3; ++c) {
          const float x = f[3 * i + std::size_t(c)];
          l[c] = x < l[c] ? x : l[c];
          h[c] = x > h[c] ? x : h[c];
        }
      part[b].min = glm::vec3(l[0], l[1], l[2]);
      part[b].max = glm::vec3(h[0], h[1], h[2]);
    }
  });
  Bounds out;
  for (const Bounds& b : part) {
    out.min = glm::min(out.min, b.min);
    out.max = glm::max(out.max, b.max);
  }
  return out.transformed(xform);
}

}  // namespace tsubu::detail
