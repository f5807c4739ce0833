// The colour of a normalised value under a transfer function, inline, as
// floats or as 8-bit channels, for the particle generators' fill loops.
// Internal to the library.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

#if defined(__SSE2__)
#include <emmintrin.h>
#elif defined(__SSE__)
#include <xmmintrin.h>
#endif

#include "tsubu/render/transfer_function.hpp"

namespace tsubu::detail {

// to_unorm8 without branches (the same bytes: a NaN or a value <= 0 gives 0,
// >= 1 gives 255): a rainbow colour's channels sit at 0 and 1 as often as
// between, which a branch cannot predict.
[[gnu::always_inline]] inline std::uint8_t unorm8(float v) {
#if defined(__SSE__)
  // maxss(v, 0) is v > 0 ? v : 0 and minss(t, 1) is t < 1 ? t : 1, in one
  // instruction each (written as ?:, the compiler makes branches again).
  const __m128 t = _mm_min_ss(_mm_max_ss(_mm_set_ss(v), _mm_setzero_ps()), _mm_set_ss(1.0f));
  return std::uint8_t(
      _mm_cvttss_si32(_mm_add_ss(_mm_mul_ss(t, _mm_set_ss(255.0f)), _mm_set_ss(0.5f))));
#else
  const float t = std::min(v > 0.0f ? v : 0.0f, 1.0f);
  return std::uint8_t(int(t * 255.0f + 0.5f));
#endif
}

// TransferFunction::sample_normalized's colour, inline (the same operations
// in the same order, so the same floats): a call per particle cost more than
// the interpolation. The differences between neighbouring entries are
// tabulated once (the same subtractions sample_normalized does per call).
class ColorLookup {
 public:
  explicit ColorLookup(const TransferFunction& tf)
      : tf_(tf),
        table_(tf.color_table().data()),
        size_(tf.opacity_table().size()),
        inline_(size_ >= 2 && tf.color_table().size() == size_) {
    if (!inline_) return;
    lanes_.assign(8 * (size_ - 1), 0.0f);
    for (std::size_t i = 0; i + 1 < size_; ++i) {
      const glm::vec3 d = table_[i + 1] - table_[i];
      for (int ch = 0; ch < 3; ++ch) {
        lanes_[8 * i + std::size_t(ch)] = table_[i][ch];
        lanes_[8 * i + 4 + std::size_t(ch)] = d[ch];
      }
    }
  }
  [[gnu::always_inline]] glm::vec3 operator()(float u) const {
    if (!inline_) return glm::vec3(tf_.sample_normalized(u));
    if (std::isnan(u)) return glm::vec3(0.0f);
    u = std::clamp(u, 0.0f, 1.0f);
    const float f = u * scale_;
    // int, not size_t: the same values (0 <= f < 2^31) without the unsigned
    // conversions' extra instructions.
    const int i = std::min(int(f), last_);
    const float t = f - float(i);
    const float* e = lanes_.data() + 8 * std::size_t(i);
    return glm::vec3(e[0], e[1], e[2]) + t * glm::vec3(e[4], e[5], e[6]);
  }
  // unorm8 of each channel of operator()(u), as r | g << 8 | b << 16. With
  // SSE2 the three channels go through one register: the same products, sums,
  // max, min and truncation per channel (so the same bytes), a third of the
  // instructions.
  [[gnu::always_inline]] std::uint32_t rgb8(float u) const {
#if defined(__SSE2__)
    if (inline_) return rgb8_lanes(u, lanes_.data(), scale_, last_);
#endif
    const glm::vec3 c = (*this)(u);
    return std::uint32_t(unorm8(c.r)) | std::uint32_t(unorm8(c.g)) << 8 |
           std::uint32_t(unorm8(c.b)) << 16;
  }
  // rgb8 of u[0], ..., u[n - 1] as 3 bytes each from out: a 4-byte store per
  // colour whose next byte is the next colour's first (stored after it), 3
  // bytes for the last, whose next byte may be another's. The table's pointer
  // and sizes in locals: read through `this`, the byte stores (which may alias
  // anything) made the loop reload them per colour.
  [[gnu::always_inline]] void put_rgb8(const float* u, std::size_t n, std::uint8_t* out) const {
#if defined(__SSE2__)
    if (inline_) {
      const float* lanes = lanes_.data();
      const float scale = scale_;
      const int last = last_;
      for (std::size_t t = 0; t < n; ++t, out += 3) {
        const std::uint32_t c = rgb8_lanes(u[t], lanes, scale, last);
        if (t + 1 < n) {
          std::memcpy(out, &c, 4);
        } else {
          out[0] = std::uint8_t(c);
          out[1] = std::uint8_t(c >> 8);
          out[2] = std::uint8_t(c >> 16);
        }
      }
      return;
    }
#endif
    for (std::size_t t = 0; t < n; ++t, out += 3) {
      const std::uint32_t c = rgb8(u[t]);
      out[0] = std::uint8_t(c);
      out[1] = std::uint8_t(c >> 8);
      out[2] = std::uint8_t(c >> 16);
    }
  }

 private:
#if defined(__SSE2__)
  [[gnu::always_inline]] static std::uint32_t rgb8_lanes(float u, const float* lanes, float scale,
                                                         int last) {
    if (std::isnan(u)) return 0;
    u = std::clamp(u, 0.0f, 1.0f);
    const float f = u * scale;
    const int i = std::min(int(f), last);
    const float t = f - float(i);
    const float* e = lanes + 8 * std::size_t(i);
    const __m128 c = _mm_add_ps(_mm_loadu_ps(e), _mm_mul_ps(_mm_set1_ps(t), _mm_loadu_ps(e + 4)));
    const __m128 k = _mm_min_ps(_mm_max_ps(c, _mm_setzero_ps()), _mm_set1_ps(1.0f));
    const __m128i n =
        _mm_cvttps_epi32(_mm_add_ps(_mm_mul_ps(k, _mm_set1_ps(255.0f)), _mm_set1_ps(0.5f)));
    const __m128i w = _mm_packs_epi32(n, n);  // 0..255 in 16 bits
    return std::uint32_t(_mm_cvtsi128_si32(_mm_packus_epi16(w, w)));
  }
#endif
  const TransferFunction& tf_;
  const glm::vec3* table_;
  std::size_t size_;
  bool inline_;
  int last_ = int(size_) - 2;
  float scale_ = float(size_ - 1);
  std::vector<float> lanes_;  // entry i: table r, g, b, 0, difference to entry i + 1 r, g, b, 0
};

}  // namespace tsubu::detail
