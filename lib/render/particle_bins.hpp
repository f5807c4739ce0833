// Particles projected and binned to (pass, tile) once per frame, into scratch
// kept between frames: ParticleBasedRenderer's per-frame preparation.
// Internal to the library.
//
// Two sweeps over fixed chunks of each pass's particles (chunks depend on the
// particle and pass counts only, never on threads): the first projects and
// counts per (chunk, tile), an exclusive prefix sum in (pass, tile, chunk) order
// gives every chunk its cursor in every tile, and the second projects again
// and writes each record once, in its final place. A bin therefore holds
// its pass's particles in particle order: splatting it with a strict depth test
// gives the same bytes for any thread count. No per-particle scratch besides the
// records themselves (20 bytes per drawn disc and tile), and their storage is
// reused from frame to frame (ScratchPool). Records carry the particle's id,
// not its colour: a tile shades only the particle nearest in each pixel
// (deferred shading, at most one shading per pixel and pass instead of one per
// particle).
#pragma once

#include <cmath>
#include <cstdint>
#include <memory>
#include <mutex>
#include <vector>

#include "core/scratch_buffer.hpp"
#include "tsubu/core/parallel.hpp"
#include "tsubu/render/camera.hpp"

namespace tsubu::detail {

// A particle's projected disc: what a bin holds, 20 bytes.
struct SplatRecord {
  float x, y;        // pixel position of the centre
  float z;           // view-axis depth
  float radius;      // disc radius in pixels
  std::uint32_t id;  // the particle: shaded only if it is a tile's nearest
};

struct ParticleBinScratch {
  ScratchBuffer<SplatRecord> records;
  std::vector<std::uint32_t> counts;   // [chunk * tiles + tile]
  std::vector<std::uint64_t> cursor;   // [chunk * tiles + tile]
  std::vector<std::uint64_t> offsets;  // [pass * tiles + tile] .. +1: that bin's records
  // One big set split into passes by hashing: the order depends only on
  // (count, passes, seed, object), so it is kept while those stay the same.
  std::vector<std::uint32_t> order;  // pass order -> particle
  std::vector<std::uint64_t> order_ranges;
  std::uint64_t order_key[4] = {~0ull, ~0ull, ~0ull, ~0ull};
};

// Scratch shared by the frames of one renderer; a mutex per frame, never per
// particle or pixel. Keeps at most `kKeep` idle scratches.
class ScratchPool {
 public:
  std::unique_ptr<ParticleBinScratch> acquire() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (free_.empty()) return std::make_unique<ParticleBinScratch>();
    std::unique_ptr<ParticleBinScratch> s = std::move(free_.back());
    free_.pop_back();
    return s;
  }
  void release(std::unique_ptr<ParticleBinScratch> s) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (free_.size() < kKeep) free_.push_back(std::move(s));
  }

 private:
  static constexpr std::size_t kKeep = 2;
  std::mutex mutex_;
  std::vector<std::unique_ptr<ParticleBinScratch>> free_;
};

// CameraFrame::project's arithmetic, inline for the per-particle loop (the same
// operations in the same order: the same floats).
inline glm::vec3 project_point(const CameraFrame& c, const glm::vec3& p) {
  const glm::vec3 d = p - c.eye;
  const float z = glm::dot(d, c.forward);
  float sx = glm::dot(d, c.right), sy = glm::dot(d, c.up);
  if (c.projection == Projection::Perspective) {
    if (!(z > 0.0f)) return {0.0f, 0.0f, z};
    sx /= z;
    sy /= z;
  }
  return {(sx / c.half_w + 1.0f) * 0.5f * float(c.width),
          (1.0f - sy / c.half_h) * 0.5f * float(c.height), z};
}

// Tile column of every pixel column and tile row of every pixel row: a table
// lookup instead of integer divisions per particle.
struct TileLookup {
  std::vector<int> col, row;
  explicit TileLookup(const TileGrid& g)
      : col(std::size_t(std::max(g.image_width, 0))),
        row(std::size_t(std::max(g.image_height, 0))) {
    for (std::size_t x = 0; x < col.size(); ++x) col[x] = int(x) / g.tile_size;
    for (std::size_t y = 0; y < row.size(); ++y) row[y] = int(y) / g.tile_size;
  }
};

// floor(v) clamped to [-1, 65537] for a finite v: an image coordinate is
// compared with 0 and the image size right after, so the clamp changes nothing.
// (std::floor is a library call without SSE4.1; this is two instructions.)
inline int floor_coord(float v) {
  v = std::min(std::max(v, -1.0f), 65537.0f);
  const int i = int(v);
  return i - (float(i) > v ? 1 : 0);
}

// The tiles a disc's pixels may lie in; false when it draws nothing. A disc of
// radius below half a pixel covers exactly the pixel holding its centre (any
// other pixel centre is at least 0.5 away), so it goes to that pixel's tile.
inline bool disc_tiles(const SplatRecord& p, const TileGrid& g, const TileLookup& lut, int& a0,
                       int& a1, int& b0, int& b1) {
  if (!(p.z > 0.0f) || !std::isfinite(p.x) || !std::isfinite(p.y)) return false;
  const float r = p.radius;
  int px0, px1, py0, py1;
  if (r * r < 0.25f) {
    px0 = px1 = floor_coord(p.x);
    py0 = py1 = floor_coord(p.y);
    if (px0 < 0 || py0 < 0 || px0 >= g.image_width || py0 >= g.image_height) return false;
  } else {
    px0 = std::max(0, floor_coord(p.x - r));
    px1 = std::min(g.image_width - 1, floor_coord(p.x + r));
    py0 = std::max(0, floor_coord(p.y - r));
    py1 = std::min(g.image_height - 1, floor_coord(p.y + r));
    if (px0 > px1 || py0 > py1) return false;
  }
  a0 = lut.col[std::size_t(px0)];
  a1 = lut.col[std::size_t(px1)];
  b0 = lut.row[std::size_t(py0)];
  b1 = lut.row[std::size_t(py1)];
  return true;
}

struct ParticleBins {
  TileGrid grid;
  const SplatRecord* records = nullptr;
  const std::uint64_t* offsets = nullptr;  // [pass * tiles + tile] .. +1
  std::uint64_t total = 0;
};

// Bins the particles of every pass. ranges[p] .. ranges[p + 1] are pass p's
// particles (positions j in the drawing order); project(j, disc) fills the
// disc and its particle id and returns whether it is in front of the camera. The image must be at
// most 65536 pixels wide and high.
template <class ProjectFn>
ParticleBins bin_particles(ParticleBinScratch& s, const TileGrid& grid,
                           const std::vector<std::uint64_t>& ranges, const Threading& threading,
                           ProjectFn project) {
  constexpr std::uint64_t kGrain = 1 << 16;
  const std::size_t passes = ranges.size() - 1, tiles = std::size_t(grid.count());
  const int tx = grid.tiles_x();
  struct Chunk {
    std::uint64_t j0, j1;
  };
  std::vector<Chunk> chunks;
  std::vector<std::size_t> first_chunk(passes + 1);
  for (std::size_t p = 0; p < passes; ++p) {
    first_chunk[p] = chunks.size();
    for (std::uint64_t j = ranges[p]; j < ranges[p + 1]; j += kGrain)
      chunks.push_back({j, std::min(ranges[p + 1], j + kGrain)});
  }
  first_chunk[passes] = chunks.size();
  s.counts.assign(chunks.size() * tiles, 0);
  const TileLookup lut(grid);

  parallel_for(chunks.size(), 1, threading, [&](std::size_t c, std::size_t) {
    std::uint32_t* cnt = s.counts.data() + c * tiles;
    SplatRecord r;
    int a0, a1, b0, b1;
    for (std::uint64_t j = chunks[c].j0; j < chunks[c].j1; ++j) {
      if (!project(j, r) || !disc_tiles(r, grid, lut, a0, a1, b0, b1)) continue;
      for (int b = b0; b <= b1; ++b)
        for (int a = a0; a <= a1; ++a) ++cnt[b * tx + a];
    }
  });

  s.cursor.resize(s.counts.size());
  s.offsets.resize(passes * tiles + 1);
  std::uint64_t total = 0;
  for (std::size_t p = 0; p < passes; ++p)
    for (std::size_t t = 0; t < tiles; ++t) {
      s.offsets[p * tiles + t] = total;
      for (std::size_t c = first_chunk[p]; c < first_chunk[p + 1]; ++c) {
        s.cursor[c * tiles + t] = total;
        total += s.counts[c * tiles + t];
      }
    }
  s.offsets[passes * tiles] = total;
  SplatRecord* out = s.records.reserve(total);

  parallel_for(chunks.size(), 1, threading, [&](std::size_t c, std::size_t) {
    std::uint64_t* cur = s.cursor.data() + c * tiles;
    SplatRecord r;
    int a0, a1, b0, b1;
    for (std::uint64_t j = chunks[c].j0; j < chunks[c].j1; ++j) {
      if (!project(j, r) || !disc_tiles(r, grid, lut, a0, a1, b0, b1)) continue;
      for (int b = b0; b <= b1; ++b)
        for (int a = a0; a <= a1; ++a) out[cur[b * tx + a]++] = r;
    }
  });
  return {grid, out, s.offsets.data(), total};
}

// Pixels of tile t a record covers: pixel centres within its radius, and always
// the pixel that holds its centre (so a sub-pixel disc is never lost).
template <class Fn>
inline void for_each_record_pixel(const SplatRecord& p, const Tile& t, Fn&& fn) {
  const float r2 = p.radius * p.radius;
  const int cx = floor_coord(p.x), cy = floor_coord(p.y);
  if (r2 < 0.25f) {
    if (cx >= t.x0 && cx < t.x1 && cy >= t.y0 && cy < t.y1) fn(cx, cy);
    return;
  }
  const int x0 = std::max(t.x0, floor_coord(p.x - p.radius));
  const int x1 = std::min(t.x1 - 1, floor_coord(p.x + p.radius));
  const int y0 = std::max(t.y0, floor_coord(p.y - p.radius));
  const int y1 = std::min(t.y1 - 1, floor_coord(p.y + p.radius));
  for (int y = y0; y <= y1; ++y) {
    const float dy = float(y) + 0.5f - p.y;
    for (int x = x0; x <= x1; ++x) {
      const float dx = float(x) + 0.5f - p.x;
      if (dx * dx + dy * dy <= r2 || (x == cx && y == cy)) fn(x, y);
    }
  }
}

}  // namespace tsubu::detail
