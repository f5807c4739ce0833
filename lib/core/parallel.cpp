#include "tsubu/core/parallel.hpp"

#include <algorithm>

#include <tbb/blocked_range.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

namespace tsubu {

Tile TileGrid::tile(int index) const {
  const int tx = index % tiles_x();
  const int ty = index / tiles_x();
  Tile t;
  t.index = index;
  t.x0 = tx * tile_size;
  t.y0 = ty * tile_size;
  t.x1 = std::min(t.x0 + tile_size, image_width);
  t.y1 = std::min(t.y0 + tile_size, image_height);
  return t;
}

namespace {
template <class F>
void in_arena(const Threading& threading, F&& f) {
  if (threading.threads <= 0) {
    f();  // the caller's arena
  } else {
    tbb::task_arena arena(threading.threads);
    arena.execute(f);
  }
}
}  // namespace

void parallel_for_tiles(const TileGrid& grid, const Threading& threading,
                        const std::function<void(const Tile&)>& fn) {
  const int n = grid.count();
  if (n <= 0) return;
  in_arena(threading, [&] {
    tbb::parallel_for(tbb::blocked_range<int>(0, n, 1), [&](const tbb::blocked_range<int>& r) {
      for (int i = r.begin(); i != r.end(); ++i) fn(grid.tile(i));
    });
  });
}

void parallel_for(std::size_t n, std::size_t grain, const Threading& threading,
                  const std::function<void(std::size_t, std::size_t)>& fn) {
  if (n == 0) return;
  grain = std::max<std::size_t>(grain, 1);
  const std::size_t chunks = (n + grain - 1) / grain;
  in_arena(threading, [&] {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, chunks, 1),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                        for (std::size_t c = r.begin(); c != r.end(); ++c)
                          fn(c * grain, std::min(n, (c + 1) * grain));
                      });
  });
}

int thread_count(const Threading& threading) {
  return threading.threads > 0 ? threading.threads : tbb::this_task_arena::max_concurrency();
}

}  // namespace tsubu
