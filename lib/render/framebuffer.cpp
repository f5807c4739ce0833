#include "tsubu/render/framebuffer.hpp"

#include <algorithm>
#include <limits>

namespace tsubu {

namespace {
constexpr float kFar = std::numeric_limits<float>::infinity();

// A pixel of the average: the mean c = sum / n over the background.
glm::vec4 over_background(const glm::dvec4& sum, double inv, const glm::dvec4& bg) {
  const glm::dvec4 c = sum * inv;
  return glm::vec4(c + (1.0 - c.a) * bg);
}
}  // namespace

Image::Image(int w, int h)
    : width(w),
      height(h),
      color(std::size_t(w) * h, glm::vec4(0.0f)),
      depth(std::size_t(w) * h, kFar) {}

Image::Image(int w, int h, Uninitialized)
    : width(w), height(h), color(std::size_t(w) * h), depth(std::size_t(w) * h) {}

std::vector<std::uint8_t> Image::to_rgba8() const {
  std::vector<std::uint8_t> out(color.size() * 4);
  for (std::size_t i = 0; i < color.size(); ++i)
    for (int c = 0; c < 4; ++c) out[4 * i + c] = to_unorm8(color[i][c]);
  return out;
}

PassBuffer::PassBuffer(int w, int h)
    : width(w),
      height(h),
      color(std::size_t(w) * h, glm::vec4(0.0f)),
      depth(std::size_t(w) * h, kFar) {}

PassBuffer::PassBuffer(int w, int h, Uninitialized)
    : width(w), height(h), color(std::size_t(w) * h), depth(std::size_t(w) * h) {}

void PassBuffer::clear_rect(int x0, int y0, int x1, int y1) {
  for (int y = y0; y < y1; ++y) {
    const std::size_t row = std::size_t(y) * width;
    for (int x = x0; x < x1; ++x) {
      color[row + x] = glm::vec4(0.0f);
      depth[row + x] = kFar;
    }
  }
}

AccumulationBuffer::AccumulationBuffer(int w, int h)
    : width(w),
      height(h),
      sum(std::size_t(w) * h, glm::dvec4(0.0)),
      sum_sq(std::size_t(w) * h, glm::dvec4(0.0)),
      nearest(std::size_t(w) * h, kFar) {}

AccumulationBuffer::AccumulationBuffer(int w, int h, bool with_variance, Uninitialized)
    : width(w),
      height(h),
      sum(std::size_t(w) * h),
      sum_sq(with_variance ? std::size_t(w) * h : 0),
      nearest(std::size_t(w) * h) {}

void AccumulationBuffer::add_rect(const PassBuffer& pass, int x0, int y0, int x1, int y1,
                                  bool first) {
  const bool variance = !sum_sq.empty();
  for (int y = y0; y < y1; ++y) {
    const std::size_t row = std::size_t(y) * width;
    for (int x = x0; x < x1; ++x) {
      const std::size_t i = row + x;
      const glm::dvec4 c(pass.color[i]);
      if (first) {
        sum[i] = c;
        if (variance) sum_sq[i] = c * c;
        nearest[i] = pass.depth[i];
        continue;
      }
      sum[i] += c;
      if (variance) sum_sq[i] += c * c;
      if (pass.depth[i] < nearest[i]) nearest[i] = pass.depth[i];
    }
  }
}

Image AccumulationBuffer::average(const glm::vec4& background, const Threading& threading) const {
  if (passes == 0) return Image(width, height);
  Image img(width, height, Uninitialized{});
  const double inv = 1.0 / double(passes);
  const glm::dvec4 bg(background);
  const std::size_t w = std::size_t(width);
  parallel_for(std::size_t(height), 16, threading, [&](std::size_t y0, std::size_t y1) {
    for (std::size_t i = y0 * w; i < y1 * w; ++i) {
      img.color[i] = over_background(sum[i], inv, bg);
      img.depth[i] = nearest[i];
    }
  });
  return img;
}

void AccumulationBuffer::average_one_pass(const PassBuffer& pass, const glm::vec4& background,
                                          Image& out, int x0, int y0, int x1, int y1) {
  const glm::dvec4 bg(background);
  for (int y = y0; y < y1; ++y) {
    const std::size_t row = std::size_t(y) * std::size_t(pass.width);
    for (int x = x0; x < x1; ++x) {
      const std::size_t i = row + std::size_t(x);
      out.color[i] = over_background(glm::dvec4(pass.color[i]), 1.0, bg);
      out.depth[i] = pass.depth[i];
    }
  }
}

double AccumulationBuffer::estimated_mse() const {
  if (passes < 2 || sum.empty() || sum_sq.empty()) return 0.0;
  const double n = double(passes);
  double total = 0.0;
  for (std::size_t i = 0; i < sum.size(); ++i) {
    for (int c = 0; c < 3; ++c) {
      const double mean = sum[i][c] / n;
      // Sample variance with Bessel's correction; clamp the rounding below 0.
      const double var = std::max(0.0, (sum_sq[i][c] - n * mean * mean) / (n - 1.0));
      total += var / n;
    }
  }
  return total / double(sum.size() * 3);
}

}  // namespace tsubu
