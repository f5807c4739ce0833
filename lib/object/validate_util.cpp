#include "object/validate_util.hpp"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

#include "tsubu/core/parallel.hpp"

namespace tsubu::detail {
namespace {

using V4 = float __attribute__((vector_size(16)));

constexpr std::size_t kBlock = std::size_t(1) << 15;  // points per block

std::size_t block_count(std::size_t n) {
  return (n + kBlock - 1) / kBlock;
}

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

// The bounds of points [i0, i1) of f (packed xyz), and with kFinite whether
// every coordinate is finite, in one pass over the memory. Four points (12
// floats) per step into three 4-lane running minima and maxima (lane k of
// vector j holds coordinate (4j + k) % 3): element-wise compare and select, a
// NaN never replacing the running value, as in Bounds::extend.
template <bool kFinite>
Bounds block_bounds(const float* f, std::size_t i0, std::size_t i1, bool* finite) {
  using V4i = std::int32_t __attribute__((vector_size(16)));
  constexpr float kLo = std::numeric_limits<float>::max();
  constexpr float kHi = std::numeric_limits<float>::lowest();
  V4 lo[3] = {{kLo, kLo, kLo, kLo}, {kLo, kLo, kLo, kLo}, {kLo, kLo, kLo, kLo}};
  V4 hi[3] = {{kHi, kHi, kHi, kHi}, {kHi, kHi, kHi, kHi}, {kHi, kHi, kHi, kHi}};
  V4i ok = {-1, -1, -1, -1};
  const V4 max_abs = {kLo, kLo, kLo, kLo};
  std::size_t i = i0;
  for (; i + 4 <= i1; i += 4)
    for (int j = 0; j < 3; ++j) {
      V4 x;
      std::memcpy(&x, f + 3 * i + 4 * std::size_t(j), sizeof x);
      lo[j] = x < lo[j] ? x : lo[j];
      hi[j] = x > hi[j] ? x : hi[j];
      if constexpr (kFinite) ok &= (x <= max_abs) & (-x <= max_abs);  // false for NaN, ±inf
    }
  float l[3] = {kLo, kLo, kLo}, h[3] = {kHi, kHi, kHi};
  for (int j = 0; j < 3; ++j)
    for (int k = 0; k < 4; ++k) {
      const int c = (4 * j + k) % 3;
      l[c] = lo[j][k] < l[c] ? lo[j][k] : l[c];
      h[c] = hi[j][k] > h[c] ? hi[j][k] : h[c];
    }
  bool tail_ok = true;
  for (; i < i1; ++i)
    for (int c = 0; c < 3; ++c) {
      const float x = f[3 * i + std::size_t(c)];
      l[c] = x < l[c] ? x : l[c];
      h[c] = x > h[c] ? x : h[c];
      if constexpr (kFinite) tail_ok = tail_ok && std::fabs(x) <= kLo;
    }
  if constexpr (kFinite) *finite = tail_ok && (ok[0] & ok[1] & ok[2] & ok[3]) != 0;
  Bounds b;
  b.min = glm::vec3(l[0], l[1], l[2]);
  b.max = glm::vec3(h[0], h[1], h[2]);
  return b;
}

// The bounds of every block, combined in block order (the result does not
// depend on the threads), and with kFinite each block's finite flag.
template <bool kFinite>
Bounds sweep_bounds(const Array<glm::vec3>& p, std::vector<std::uint8_t>* ok) {
  const std::size_t n = p.size();
  const std::size_t blocks = block_count(n);
  std::vector<Bounds> part(blocks);
  if (kFinite) ok->assign(blocks, 1);
  parallel_for(blocks, 1, Threading{}, [&](std::size_t b0, std::size_t b1) {
    for (std::size_t b = b0; b < b1; ++b) {
      bool finite = true;
      part[b] = block_bounds<kFinite>(&p[0].x, b * kBlock, std::min(n, (b + 1) * kBlock), &finite);
      if (kFinite) (*ok)[b] = finite ? 1 : 0;
    }
  });
  Bounds out;
  for (const Bounds& b : part) {
    out.min = glm::min(out.min, b.min);
    out.max = glm::max(out.max, b.max);
  }
  return out;
}

// The memo of this thread (PositionSweepMemo), or null.
thread_local PositionSweepMemo* t_memo = nullptr;

}  // namespace

PositionSweepMemo::PositionSweepMemo() : previous_(t_memo) {
  t_memo = this;
}
PositionSweepMemo::~PositionSweepMemo() {
  t_memo = previous_;
}

Validation check_finite_positions(const Array<glm::vec3>& p, const char* what) {
  const std::size_t n = p.size();
  const std::size_t blocks = block_count(n);
  std::vector<std::uint8_t> ok(blocks, 1);
  PositionSweepMemo* memo = t_memo;
  if (memo && n >= PositionSweepMemo::kMinPoints) {
    // The bounds come with the finite check: one pass over the memory.
    const Bounds box = sweep_bounds<true>(p, &ok);
    if (std::find(ok.begin(), ok.end(), 0) == ok.end())
      memo->entries_.push_back({p.identity(), p.watch(), p.data(), n, box});
  } else {
    parallel_for(blocks, 1, Threading{}, [&](std::size_t b0, std::size_t b1) {
      for (std::size_t b = b0; b < b1; ++b)
        ok[b] = all_finite(p.data(), b * kBlock, std::min(n, (b + 1) * kBlock)) ? 1 : 0;
    });
  }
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

std::size_t first_index_not_below(const std::uint32_t* idx, std::size_t count, std::size_t n) {
  if (count == 0 || n > std::numeric_limits<std::uint32_t>::max()) return count;
  const std::uint32_t limit = std::uint32_t(n);
  const std::size_t blocks = block_count(count);
  std::vector<std::uint8_t> bad(blocks, 0);
  parallel_for(blocks, 1, Threading{}, [&](std::size_t b0, std::size_t b1) {
    for (std::size_t b = b0; b < b1; ++b) {
      const std::size_t end = std::min(count, (b + 1) * kBlock);
      std::uint32_t m = 0;
      for (std::size_t i = b * kBlock; i < end; ++i) m = std::max(m, idx[i]);
      bad[b] = m >= limit ? 1 : 0;
    }
  });
  for (std::size_t b = 0; b < blocks; ++b) {
    if (!bad[b]) continue;
    for (std::size_t i = b * kBlock; i < std::min(count, (b + 1) * kBlock); ++i)
      if (idx[i] >= limit) return i;
  }
  return count;
}

Bounds bounds_of_points(const Array<glm::vec3>& p, const glm::mat4& xform) {
  if (const PositionSweepMemo* memo = t_memo; memo && p.size() >= PositionSweepMemo::kMinPoints)
    for (const PositionSweepMemo::Entry& e : memo->entries_)
      if (e.identity == p.identity() && !e.alive.expired() && e.data == p.data() &&
          e.size == p.size())
        return e.box.transformed(xform);
  return sweep_bounds<false>(p, nullptr).transformed(xform);
}

}  // namespace tsubu::detail
