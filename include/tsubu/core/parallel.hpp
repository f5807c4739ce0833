// Parallel loops over image tiles and index ranges, on oneTBB (kept out of the
// public headers). A tile's work never depends on which thread runs it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>

namespace tsubu {

// How many threads a parallel loop may use. 0 runs in the caller's oneTBB task
// arena (the whole machine by default, or whatever arena a server set up); a
// positive count runs in a private arena of exactly that many threads.
struct Threading {
  int threads = 0;
};

struct Tile {
  int x0 = 0, y0 = 0;  // first pixel, inclusive
  int x1 = 0, y1 = 0;  // last pixel, exclusive
  int index = 0;       // row-major tile index, stable for a given image and tile size
  int width() const { return x1 - x0; }
  int height() const { return y1 - y0; }
};

struct TileGrid {
  int image_width = 0, image_height = 0, tile_size = 16;
  int tiles_x() const { return (image_width + tile_size - 1) / tile_size; }
  int tiles_y() const { return (image_height + tile_size - 1) / tile_size; }
  int count() const { return tiles_x() * tiles_y(); }
  Tile tile(int index) const;
};

// Runs fn(tile) once for every tile of the grid, in parallel, in no fixed order.
void parallel_for_tiles(const TileGrid& grid, const Threading& threading,
                        const std::function<void(const Tile&)>& fn);

// Runs fn(begin, end) over chunks of [0, n) in parallel. Chunks are fixed by
// `grain` alone, so per-chunk results merged in chunk order are deterministic.
void parallel_for(std::size_t n, std::size_t grain, const Threading& threading,
                  const std::function<void(std::size_t begin, std::size_t end)>& fn);

// The number of threads a loop with these settings would use.
int thread_count(const Threading& threading);

}  // namespace tsubu
