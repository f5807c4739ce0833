// The software framebuffer: a pass buffer that renderers write nearest opaque
// fragments into, an accumulation buffer that sums passes, and the image that
// the average makes.
#pragma once

#include <cstdint>
#include <memory>
#include <new>
#include <utility>
#include <vector>

#include "tsubu/core/default_init_allocator.hpp"
#include "tsubu/core/math.hpp"
#include "tsubu/core/parallel.hpp"

namespace tsubu {

// A float image: RGBA in [0, 1], alpha-premultiplied (associated), and a view-axis depth per
// pixel (infinity where nothing was drawn). Row 0 is the top of the image.
struct Image {
  int width = 0, height = 0;
  FrameVector<glm::vec4> color;
  FrameVector<float> depth;

  Image() = default;
  Image(int w, int h);
  Image(int w, int h, Uninitialized);  // for a caller that writes every pixel
  // 8-bit RGBA, rounded to nearest; NaN never appears (it maps to 0).
  std::vector<std::uint8_t> to_rgba8() const;
};

// What renderers write into during one pass: the nearest fragment's colour and
// depth per pixel. Colour is RGBA with alpha as coverage; a stochastic renderer
// writes alpha 1.
struct PassBuffer {
  int width = 0, height = 0;
  FrameVector<glm::vec4> color;
  FrameVector<float> depth;

  PassBuffer() = default;
  PassBuffer(int w, int h);  // cleared: transparent, infinitely far
  PassBuffer(int w, int h, Uninitialized);
  void clear_rect(int x0, int y0, int x1, int y1);
  // The depth test: keeps the fragment if it is nearer than what is there.
  void write(int x, int y, const glm::vec4& rgba, float z) {
    const std::size_t i = std::size_t(y) * width + x;
    if (z < depth[i]) {
      depth[i] = z;
      color[i] = rgba;
    }
  }
};

// Sums passes in double: 10,000 passes of 8-bit-quantised values stay exact to
// far below 1/255 (a float sum would lose about 10 bits by then).
struct AccumulationBuffer {
  int width = 0, height = 0;
  FrameVector<glm::dvec4> sum;
  FrameVector<glm::dvec4> sum_sq;  // per-channel sum of squares; empty without variance
  FrameVector<float> nearest;      // nearest depth seen in any pass
  std::uint32_t passes = 0;

  AccumulationBuffer() = default;
  AccumulationBuffer(int w, int h);  // zeroed, with variance
  // Uninitialised: the first add_rect of every pixel must pass first = true.
  // Without variance, sum_sq stays empty and estimated_mse() returns 0.
  AccumulationBuffer(int w, int h, bool with_variance, Uninitialized);
  // Adds a pass's pixels in the rectangle; `first` assigns instead of adding.
  void add_rect(const PassBuffer& pass, int x0, int y0, int x1, int y1, bool first = false);
  // Averages once and composites over the background: out = c + (1 - a) * bg.
  // Rows in parallel (each pixel on its own: the bytes do not depend on the
  // threads); the compositor passes its frame's threading.
  Image average(const glm::vec4& background, const Threading& threading = {}) const;
  // What average() gives for one pass, for the pixels of a rectangle, straight
  // from the pass (the same operations, so the same bytes): a frame of one pass
  // writes its image in the tile loop and keeps no sums.
  static void average_one_pass(const PassBuffer& pass, const glm::vec4& background, Image& out,
                               int x0, int y0, int x1, int y1);
  // The mean squared error of the running mean against its limit, estimated
  // from the sample variance of each pixel's RGB over passes: mean over pixels
  // and channels of s^2 / n. 0 with fewer than 2 passes.
  double estimated_mse() const;
};

}  // namespace tsubu
