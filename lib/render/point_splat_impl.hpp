#pragma once

#include <algorithm>
#include <cmath>

namespace tsubu::detail {

template <class PositionFn, class DiameterFn>
TileBins bin_points(std::size_t n, const CameraFrame& cam, const TileGrid& grid,
                    const Threading& threading, PositionFn position, DiameterFn diameter_px) {
  TileBins bins;
  bins.grid = grid;
  bins.projected.resize(n);
  const int tiles = grid.count();
  const int tx = grid.tiles_x(), ts = grid.tile_size;
  constexpr std::size_t kGrain = 1 << 16;
  const std::size_t chunks = (n + kGrain - 1) / kGrain;
  // counts[c * tiles + t]: how many of chunk c's points land in tile t.
  std::vector<std::uint32_t> counts(chunks * std::size_t(tiles), 0);

  // A point's tile range; empty (x0 > x1) when it is not drawn.
  auto tile_range = [&](const ProjectedPoint& p, int& a0, int& a1, int& b0, int& b1) {
    a0 = 1;
    a1 = 0;
    b0 = b1 = 0;
    if (!(p.z > 0.0f) || !std::isfinite(p.x) || !std::isfinite(p.y)) return;
    const float r = p.radius;
    const int px0 = std::max(0, int(std::floor(p.x - r)));
    const int px1 = std::min(grid.image_width - 1, int(std::floor(p.x + r)));
    const int py0 = std::max(0, int(std::floor(p.y - r)));
    const int py1 = std::min(grid.image_height - 1, int(std::floor(p.y + r)));
    if (px0 > px1 || py0 > py1) return;
    a0 = px0 / ts;
    a1 = px1 / ts;
    b0 = py0 / ts;
    b1 = py1 / ts;
  };

  parallel_for(n, kGrain, threading, [&](std::size_t begin, std::size_t end) {
    std::uint32_t* cnt = counts.data() + (begin / kGrain) * tiles;
    for (std::size_t i = begin; i < end; ++i) {
      const glm::vec3 s = cam.project(position(i));
      ProjectedPoint p{s.x, s.y, s.z, 0.5f * diameter_px(i)};
      bins.projected[i] = p;
      int a0, a1, b0, b1;
      tile_range(p, a0, a1, b0, b1);
      for (int b = b0; b <= b1 && a0 <= a1; ++b)
        for (int a = a0; a <= a1; ++a) ++cnt[b * tx + a];
    }
  });

  // Exclusive prefix sum in (tile, chunk) order: a tile's ids come out sorted.
  bins.offsets.assign(std::size_t(tiles) + 1, 0);
  std::vector<std::uint64_t> cursor(counts.size());
  std::uint64_t total = 0;
  for (int t = 0; t < tiles; ++t) {
    bins.offsets[t] = total;
    for (std::size_t c = 0; c < chunks; ++c) {
      cursor[c * tiles + t] = total;
      total += counts[c * tiles + t];
    }
  }
  bins.offsets[tiles] = total;
  bins.ids.resize(total);
  bins.binned.resize(total);

  parallel_for(n, kGrain, threading, [&](std::size_t begin, std::size_t end) {
    std::uint64_t* cur = cursor.data() + (begin / kGrain) * tiles;
    for (std::size_t i = begin; i < end; ++i) {
      int a0, a1, b0, b1;
      tile_range(bins.projected[i], a0, a1, b0, b1);
      for (int b = b0; b <= b1 && a0 <= a1; ++b)
        for (int a = a0; a <= a1; ++a) {
          const std::uint64_t k = cur[b * tx + a]++;
          bins.ids[k] = std::uint32_t(i);
          bins.binned[k] = bins.projected[i];
        }
    }
  });
  return bins;
}

}  // namespace tsubu::detail
