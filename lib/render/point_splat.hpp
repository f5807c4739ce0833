// Projecting points and binning them to tiles: shared by the point and particle
// renderers. Internal to the library.
#pragma once

#include <cstdint>
#include <vector>

#include "core/raw_buffer.hpp"
#include "tsubu/core/parallel.hpp"
#include "tsubu/render/camera.hpp"

namespace tsubu::detail {

struct ProjectedPoint {
  float x, y;    // pixel position of the centre
  float z;       // view-axis depth
  float radius;  // disc radius in pixels
};

// Points projected once per frame and sorted into the tiles their discs touch.
// Within a tile, point ids are in increasing order: splatting them in that order
// with a strict depth test makes ties deterministic.
struct TileBins {
  TileGrid grid;
  RawBuffer<ProjectedPoint> projected;  // by point id
  std::vector<std::uint64_t> offsets;     // tile t's ids: ids[offsets[t] .. offsets[t+1])
  RawBuffer<std::uint32_t> ids;
  // projected[ids[k]] for every k: the same data in bin order, so that splatting
  // a tile streams through memory instead of gathering.
  RawBuffer<ProjectedPoint> binned;
};

// Projects n points (world position from `position(i)`, disc diameter in pixels
// from `diameter_px(i)`) and bins them. Points behind the camera or entirely off
// the image are dropped. Deterministic for any thread count.
template <class PositionFn, class DiameterFn>
TileBins bin_points(std::size_t n, const CameraFrame& cam, const TileGrid& grid,
                    const Threading& threading, PositionFn position, DiameterFn diameter_px);

// Pixels a disc covers: pixel centres within `radius` of the disc's centre, and
// always the pixel that holds the centre (so a sub-pixel point is never lost).
template <class Fn>
inline void for_each_covered_pixel(const ProjectedPoint& p, const Tile& t, Fn&& fn) {
  const int cx = int(std::floor(p.x)), cy = int(std::floor(p.y));
  const int x0 = std::max(t.x0, int(std::floor(p.x - p.radius)));
  const int x1 = std::min(t.x1 - 1, int(std::floor(p.x + p.radius)));
  const int y0 = std::max(t.y0, int(std::floor(p.y - p.radius)));
  const int y1 = std::min(t.y1 - 1, int(std::floor(p.y + p.radius)));
  const float r2 = p.radius * p.radius;
  for (int y = y0; y <= y1; ++y) {
    const float dy = float(y) + 0.5f - p.y;
    for (int x = x0; x <= x1; ++x) {
      const float dx = float(x) + 0.5f - p.x;
      if (dx * dx + dy * dy <= r2 || (x == cx && y == cy)) fn(x, y);
    }
  }
}

}  // namespace tsubu::detail

#include "render/point_splat_impl.hpp"
