// One pass of particles splatted without binning: ParticleBasedRenderer's
// per-pass kernel. Internal to the library.
//
// Every thread splats fixed chunks of the pass's particles into its own
// whole-image buffer of 64-bit keys, (depth bits << 32) | particle id, keeping
// the minimum per (sub-)pixel: the nearest particle, ties to the lowest id.
// A tile then takes the minimum over the threads' buffers for its pixels. A
// minimum depends neither on which thread drew which particle nor on the
// order: the same keys for any thread count, chunking and tile size, and the
// same image as drawing the pass's particles in order with a strict depth test
// (within a pass the drawing order is increasing id). Depths are > 0 and
// finite, and positive floats order as their bit patterns.
//
// Cost per particle: one projection (a 3x4 transform, the camera's dot
// products and divisions, in CameraFrame::project's order so the floats are
// the same) and one 8-byte read-modify-write per covered pixel. No
// per-particle scratch: the particles are read where they are, in the order
// the mappers wrote them (cell order, so a chunk touches a compact part of the
// image).
#pragma once

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <mutex>
#include <vector>

#include "core/scratch_buffer.hpp"
#include "tsubu/render/camera.hpp"

namespace tsubu::detail {

inline constexpr std::uint64_t kNoParticle = ~std::uint64_t(0);

// Everything fixed for projecting one frame's particles.
struct SplatFrame {
  glm::mat4 model{1.0f};  // object to world
  CameraFrame cam;        // the (sub-)pixel camera
  float scale = 1.0f;     // object-space size to world size
  float pixel_h = 1.0f;   // one (sub-)pixel's height at depth 1 (perspective) or its height
  const glm::vec3* positions = nullptr;
  const float* sizes = nullptr;  // per particle, or null: `size`
  float size = 0.0f;
  const std::uint32_t* order = nullptr;  // drawing position -> particle, or null: identity
};

// floor(v) clamped to [-1, 65537] for a finite v: an image coordinate is
// compared with 0 and the image size right after, so the clamp changes nothing
// for images up to 65536 wide. (std::floor is a library call without SSE4.1;
// this is two instructions.)
inline int floor_coord(float v) {
  v = std::min(std::max(v, -1.0f), 65537.0f);
  const int i = int(v);
  return i - (float(i) > v ? 1 : 0);
}

// A key buffer: the image's (sub-)pixels and a margin of kKeyMargin slots
// around them on every side, then kKeyPad pad slots; the margin and the pads
// are written but never read. The near discs' code (particle_splat.cpp)
// writes the 2 x 2 pixels around a centre up to one pixel outside the image
// with no test of the image's bounds: the margin takes those writes. A disc
// that covers fewer than two pixels writes the rest of its two keys into
// the pads: lane l of a block's eight uses pad slots pad() + l and pad() + 8
// + l, so two neighbouring particles never wait for each other's write to
// the same slot.
inline constexpr int kKeyMargin = 2;
inline constexpr std::size_t kKeyPad = 16;
struct KeyGrid {
  int width = 0, height = 0;  // the (sub-)image
  std::size_t stride() const { return std::size_t(width) + 2 * kKeyMargin; }
  std::size_t pad() const { return stride() * (std::size_t(height) + 2 * kKeyMargin); }
  std::size_t size() const { return pad() + kKeyPad; }  // slots in all
  // The slot of pixel (x, y), for x in [-kKeyMargin, width + kKeyMargin) and
  // y alike.
  std::size_t at(int x, int y) const {
    return std::size_t(y + kKeyMargin) * stride() + std::size_t(x + kKeyMargin);
  }
};

// A block of particles projected (particle_splat.cpp), structure of arrays:
// project_block's output, which the tests compare with CameraFrame::project
// and the disc rule (splat_range computes the same lanes without it).
struct ProjectedBlock {
  static constexpr int kSize = 256;
  // Key slots (KeyGrid::at): slot0 the pixel that holds the centre, slot1
  // the one other pixel of the 2 x 2 around it that the disc covers; a pad
  // slot where there is none (or the particle is not drawn): no branch on
  // how many.
  alignas(64) std::uint32_t slot0[kSize];
  alignas(64) std::uint32_t slot1[kSize];
  // Usually 0; 1 for a drawn disc of radius kNearRadius or more, or that
  // covers three or four pixels: splat_disc draws it.
  alignas(64) std::uint32_t general[kSize];
  alignas(64) std::uint32_t zbits[kSize];  // the view depth's bits (> 0, finite where drawn)
  alignas(64) float x[kSize], y[kSize], r[kSize];  // centre and radius in pixels
};

// Below this radius (in pixels) the pixels a disc covers lie in the 2 x 2
// pixels around its centre: a pixel other than the centre's is covered when
// its centre is within the radius, and of the columns cx - 1 and cx + 1
// (cx = floor(x)) the first is within r only if frac(x) <= r - 1/2 and the
// second only if frac(x) >= 3/2 - r, both impossible for r < 1 (so the
// block is cx - 1, cx when frac(x) < 1/2, else cx, cx + 1; rows alike). 0.9
// leaves a margin far larger than the rounding of the distance test.
inline constexpr float kNearRadius = 0.9f;

// Instruction sets the projection is compiled for. Every one gives the same
// bytes: the same IEEE operations in the same order (-ffp-contract=off, and
// the AVX2 version does not enable FMA, so nothing is contracted), divisions
// kept as divisions.
enum class SplatIsa { Scalar, Avx2 };
SplatIsa best_splat_isa();  // AVX2 when the processor has it

// Projects particles q[0 .. n) (object space; sizes per particle or null)
// into `out`, n <= ProjectedBlock::kSize.
void project_block(const SplatFrame& f, const glm::vec3* q, const float* sizes, int n,
                   ProjectedBlock& out, SplatIsa isa);

// Every pixel of a disc: pixel centres within the radius, and always the
// pixel that holds the centre; pixels of the image only.
inline void splat_disc(float x, float y, float r, std::uint64_t key, const KeyGrid& g,
                       std::uint64_t* keys) {
  const float r2 = r * r;
  const int cx = floor_coord(x), cy = floor_coord(y);
  const int bx0 = floor_coord(x - r), bx1 = floor_coord(x + r);
  const int by0 = floor_coord(y - r), by1 = floor_coord(y + r);
  const int x0 = std::max(0, bx0), x1 = std::min(g.width - 1, bx1);
  const int y0 = std::max(0, by0), y1 = std::min(g.height - 1, by1);
  for (int yy = y0; yy <= y1; ++yy) {
    const float ddy = float(yy) + 0.5f - y;
    std::uint64_t* row = keys + g.at(0, yy);
    for (int xx = x0; xx <= x1; ++xx) {
      const float ddx = float(xx) + 0.5f - x;
      if (ddx * ddx + ddy * ddy <= r2 || (xx == cx && yy == cy)) {
        std::uint64_t& k = row[xx];
        k = key < k ? key : k;
      }
    }
  }
}

// Splats drawing positions [j0, j1) into `keys`, a KeyGrid of cam.width x
// cam.height (every slot initialised, the margin's contents meaning nothing).
// Pixels covered: pixel centres within the radius, and always the pixel that
// holds the centre (so a sub-pixel disc is never lost).
void splat_range(const SplatFrame& f, std::uint64_t j0, std::uint64_t j1, std::uint64_t* keys,
                 SplatIsa isa);

// What a renderer keeps between frames: one key buffer per thread slot, and
// the pass order of one big set.
struct SplatScratch {
  std::vector<std::unique_ptr<ScratchBuffer<std::uint64_t>>> keys;  // per thread slot
  std::vector<char> touched;                                        // slot used this pass
  // One big set split into passes by hashing: the order depends only on
  // (count, passes, seed, object), so it is kept while those stay the same.
  std::vector<std::uint32_t> order;  // pass order -> particle
  std::vector<std::uint64_t> order_ranges;
  std::uint64_t order_key[4] = {~0ull, ~0ull, ~0ull, ~0ull};
};

// Scratch shared by the frames of one renderer; a mutex per frame, never per
// particle or pixel. Keeps at most `kKeep` idle scratches.
class SplatScratchPool {
 public:
  std::unique_ptr<SplatScratch> acquire() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (free_.empty()) return std::make_unique<SplatScratch>();
    std::unique_ptr<SplatScratch> s = std::move(free_.back());
    free_.pop_back();
    return s;
  }
  void release(std::unique_ptr<SplatScratch> s) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (free_.size() < kKeep) free_.push_back(std::move(s));
  }

 private:
  static constexpr std::size_t kKeep = 2;
  std::mutex mutex_;
  std::vector<std::unique_ptr<SplatScratch>> free_;
};

}  // namespace tsubu::detail
