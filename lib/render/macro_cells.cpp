#include "render/macro_cells.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <variant>

namespace tsubu::detail {

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

// Node range [first, last] that brick b's cells read along an axis of n
// nodes (see the header).
inline void brick_span(int b, int size, int n, int& first, int& last) {
  first = std::min(b * size, n - 1);
  last = std::min((b + 1) * size, n - 1);
}

template <class T>
void build_typed(const T* v, glm::ivec3 n, MacroCells& mc, const Threading& threading) {
  const glm::ivec3 nb = mc.bricks;
  const int B = mc.size;
  // Separable min/max: along x per row, then along y, then along z. Each pass
  // reads its input about once, so the build costs about one sweep of the data.
  const std::size_t rows = std::size_t(n.y) * n.z;
  std::vector<float> xmin(rows * nb.x), xmax(rows * nb.x);
  parallel_for(rows, 256, threading, [&](std::size_t r0, std::size_t r1) {
    for (std::size_t r = r0; r < r1; ++r) {
      const T* row = v + r * std::size_t(n.x);
      for (int bx = 0; bx < nb.x; ++bx) {
        int first, last;
        brick_span(bx, B, n.x, first, last);
        float lo = kInf, hi = -kInf;
        for (int i = first; i <= last; ++i) {
          const float x = float(row[i]);
          if (x != x) continue;  // NaN: its samples are dropped, not classified
          lo = std::min(lo, x);
          hi = std::max(hi, x);
        }
        xmin[r * nb.x + bx] = lo;
        xmax[r * nb.x + bx] = hi;
      }
    }
  });
  // Along y: ymin[(k * nb.y + by) * nb.x + bx].
  std::vector<float> ymin(std::size_t(n.z) * nb.y * nb.x), ymax(ymin.size());
  parallel_for(std::size_t(n.z), 8, threading, [&](std::size_t k0, std::size_t k1) {
    for (std::size_t k = k0; k < k1; ++k)
      for (int by = 0; by < nb.y; ++by) {
        int first, last;
        brick_span(by, B, n.y, first, last);
        for (int bx = 0; bx < nb.x; ++bx) {
          float lo = kInf, hi = -kInf;
          for (int j = first; j <= last; ++j) {
            const std::size_t at = (k * n.y + std::size_t(j)) * nb.x + bx;
            lo = std::min(lo, xmin[at]);
            hi = std::max(hi, xmax[at]);
          }
          ymin[(k * nb.y + by) * nb.x + bx] = lo;
          ymax[(k * nb.y + by) * nb.x + bx] = hi;
        }
      }
  });
  mc.min.assign(std::size_t(nb.x) * nb.y * nb.z, kInf);
  mc.max.assign(mc.min.size(), -kInf);
  for (int bz = 0; bz < nb.z; ++bz) {
    int first, last;
    brick_span(bz, B, n.z, first, last);
    for (int k = first; k <= last; ++k)
      for (int by = 0; by < nb.y; ++by)
        for (int bx = 0; bx < nb.x; ++bx) {
          const std::size_t src = (std::size_t(k) * nb.y + by) * nb.x + bx;
          const std::size_t dst = mc.index({bx, by, bz});
          mc.min[dst] = std::min(mc.min[dst], ymin[src]);
          mc.max[dst] = std::max(mc.max[dst], ymax[src]);
        }
  }
}

}  // namespace

MacroCells build_macro_cells(const StructuredVolumeObject& volume, int brick_size,
                             const Threading& threading) {
  if (brick_size < 2 || brick_size > 64 || (brick_size & (brick_size - 1)) != 0)
    throw invalid_argument(
        "macro_cell_voxels must be 0 (automatic) or a power of two in [2, 64], got " +
        std::to_string(brick_size));
  MacroCells mc;
  mc.size = brick_size;
  mc.shift = 0;
  while ((1 << mc.shift) < brick_size) ++mc.shift;
  const glm::ivec3 n(volume.dims);
  for (int a = 0; a < 3; ++a) mc.bricks[a] = std::max((n[a] - 1 + brick_size - 1) / brick_size, 1);
  std::visit([&](const auto& arr) { build_typed(arr.data(), n, mc, threading); },
             volume.values.variant());
  return mc;
}

std::vector<std::uint8_t> empty_bricks(const MacroCells& cells, const VolumeClassifier& cls) {
  std::vector<std::uint8_t> e(cells.min.size());
  for (std::size_t i = 0; i < e.size(); ++i) e[i] = cls.transparent(cells.min[i], cells.max[i]);
  return e;
}

std::vector<std::uint8_t> brick_radii(const MacroCells& cells,
                                      const std::vector<std::uint8_t>& empty) {
  // The chessboard distance transform by two raster passes over the
  // 26-neighbourhood (each pass takes the 13 neighbours it has already
  // visited): r = 0 on a brick that is not transparent, else 1 + the least r
  // of its neighbours; outside the grid r is the cap.
  const glm::ivec3 nb = cells.bricks;
  std::vector<std::uint8_t> r(empty.size());
  for (std::size_t i = 0; i < r.size(); ++i) r[i] = empty[i] ? std::uint8_t(kMaxBrickRadius) : 0;
  const auto at = [&](int x, int y, int z) -> int {
    if (x < 0 || y < 0 || z < 0 || x >= nb.x || y >= nb.y || z >= nb.z) return kMaxBrickRadius;
    return r[cells.index({x, y, z})];
  };
  const auto relax = [&](int x, int y, int z, int dir) {
    std::uint8_t& c = r[cells.index({x, y, z})];
    if (c == 0) return;
    int m = c;
    // The 13 neighbours before (dir 1) or after (dir -1) in raster order.
    for (int dz = -1; dz <= 0; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          if (dz == 0 && (dy > 0 || (dy == 0 && dx >= 0))) continue;
          m = std::min(m, at(x + dir * dx, y + dir * dy, z + dir * dz) + 1);
        }
    c = std::uint8_t(m);
  };
  for (int z = 0; z < nb.z; ++z)
    for (int y = 0; y < nb.y; ++y)
      for (int x = 0; x < nb.x; ++x) relax(x, y, z, 1);
  for (int z = nb.z - 1; z >= 0; --z)
    for (int y = nb.y - 1; y >= 0; --y)
      for (int x = nb.x - 1; x >= 0; --x) relax(x, y, z, -1);
  return r;
}

double modelled_brick_cost(double empty_share, int brick_size) {
  return (1.0 - empty_share) * (1.0 + kBrickCrossingCost / double(brick_size));
}

int choose_brick_size(const double (&empty_share)[3]) {
  int best = 0;
  for (int i = 1; i < 3; ++i)
    if (modelled_brick_cost(empty_share[i], kAutoBrickSizes[i]) <
        modelled_brick_cost(empty_share[best], kAutoBrickSizes[best]))
      best = i;
  return kAutoBrickSizes[best];
}

MacroCellCache::Result MacroCellCache::get(const StructuredVolumeObject& volume, int brick_size,
                                           const VolumeClassifier& cls,
                                           const Threading& threading) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (brick_size != 0) return get_locked(volume, brick_size, cls, threading);
  Result r[3];
  double share[3];
  for (int i = 0; i < 3; ++i) {
    r[i] = get_locked(volume, kAutoBrickSizes[i], cls, threading);
    const std::size_t n = r[i].cells->min.size();  // the flags hold 3 bytes of padding past n
    const auto empty = std::count_if(r[i].empty->begin(), r[i].empty->begin() + std::ptrdiff_t(n),
                                     [](std::uint8_t x) { return x != 0; });
    share[i] = n ? double(empty) / double(n) : 0.0;
  }
  const int chosen = choose_brick_size(share);
  for (const Result& x : r)
    if (x.cells->size == chosen) return x;
  return r[0];
}

MacroCellCache::Result MacroCellCache::get_locked(const StructuredVolumeObject& volume,
                                                  int brick_size, const VolumeClassifier& cls,
                                                  const Threading& threading) {
  auto it = std::find_if(entries_.begin(), entries_.end(), [&](const std::unique_ptr<Entry>& e) {
    return e->pin.identity() == volume.values.identity() && e->dims == volume.dims &&
           e->brick_size == brick_size && e->pin.type() == volume.values.type();
  });
  if (it == entries_.end()) {
    auto e = std::make_unique<Entry>();
    e->pin = volume.values;
    e->dims = volume.dims;
    e->brick_size = brick_size;
    e->cells = std::make_shared<const MacroCells>(build_macro_cells(volume, brick_size, threading));
    ++cell_builds_;
    // A few volumes per renderer at most (three brick sizes each when the size
    // is automatic): drop the least recently used.
    if (entries_.size() >= 12) entries_.erase(entries_.begin());
    entries_.push_back(std::move(e));
  } else {
    std::rotate(it, it + 1, entries_.end());
  }
  Entry& e = *entries_.back();
  if (!e.empty || e.flags_alpha != cls.alpha_table() || e.flags_lo != cls.lo() ||
      e.flags_hi != cls.hi()) {
    // Three bytes of padding past the last radius: the SIMD march reads one
    // with a 32-bit gather (lib/render/volume_simd_march.hpp).
    std::vector<std::uint8_t> flags = brick_radii(*e.cells, empty_bricks(*e.cells, cls));
    flags.resize(flags.size() + 3, 0);
    e.empty = std::make_shared<const std::vector<std::uint8_t>>(std::move(flags));
    e.flags_alpha = cls.alpha_table();
    e.flags_lo = cls.lo();
    e.flags_hi = cls.hi();
    ++flag_builds_;
  }
  return {e.cells, e.empty};
}

ValueRange MacroCellCache::range(const StructuredVolumeObject& volume) {
  if (volume.value_range || volume.veclen != 1) return volume.range();
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = std::find_if(ranges_.begin(), ranges_.end(), [&](const std::unique_ptr<RangeEntry>& e) {
    return e->pin.identity() == volume.values.identity() && e->pin.size() == volume.values.size() &&
           e->pin.type() == volume.values.type();
  });
  if (it == ranges_.end()) {
    if (ranges_.size() >= 4) ranges_.erase(ranges_.begin());
    ranges_.push_back(std::make_unique<RangeEntry>(RangeEntry{volume.values, volume.range()}));
    ++range_builds_;
  } else {
    std::rotate(it, it + 1, ranges_.end());
  }
  return ranges_.back()->range;
}

template <class Built, class Build>
std::shared_ptr<const Built> MacroCellCache::per_data(
    std::vector<std::unique_ptr<DataEntry<Built>>>& entries, const StructuredVolumeObject& volume,
    NodeStrides strides, std::size_t& builds, Build&& build) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = std::find_if(entries.begin(), entries.end(), [&](const auto& e) {
    return e->pin.identity() == volume.values.identity() && e->dims == volume.dims &&
           e->pin.type() == volume.values.type() && e->strides == strides;
  });
  if (it == entries.end()) {
    // Drop the least recently used first: it may be hundreds of megabytes.
    if (entries.size() >= 2) entries.erase(entries.begin());
    entries.push_back(std::make_unique<DataEntry<Built>>(DataEntry<Built>{
        volume.values, volume.dims, strides, std::make_shared<const Built>(build())}));
    ++builds;
  } else {
    std::rotate(it, it + 1, entries.end());
  }
  return entries.back()->built;
}

std::shared_ptr<const NodeGradients> MacroCellCache::node_gradients(
    const StructuredVolumeObject& volume, const Threading& threading) {
  return per_data(gradients_, volume, NodeStrides{}, gradient_builds_,
                  [&] { return build_node_gradients(volume, threading); });
}

std::shared_ptr<const MarchValues> MacroCellCache::march_values(
    const StructuredVolumeObject& volume, NodeStrides strides, const Threading& threading) {
  return per_data(march_values_, volume, strides, march_value_builds_,
                  [&] { return MarchValues(volume, strides, threading); });
}

std::shared_ptr<const MarchBricks> MacroCellCache::march_bricks(
    const StructuredVolumeObject& volume, const Threading& threading) {
  return per_data(march_bricks_, volume, NodeStrides{}, march_brick_builds_,
                  [&] { return MarchBricks(volume, threading); });
}

std::size_t MacroCellCache::march_brick_builds() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return march_brick_builds_;
}

std::size_t MacroCellCache::march_value_builds() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return march_value_builds_;
}

std::size_t MacroCellCache::gradient_builds() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return gradient_builds_;
}

MacroCellCache::Store MacroCellCache::take_store(std::size_t n) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (spare_.data && spare_.size >= n && spare_.size / 2 <= n) return std::move(spare_);
  }
  return Store{std::unique_ptr<glm::vec4[]>(new glm::vec4[n]), n};
}

void MacroCellCache::give_back(Store s) {
  std::lock_guard<std::mutex> lock(mutex_);
  spare_ = std::move(s);
}

std::size_t MacroCellCache::range_builds() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return range_builds_;
}

std::size_t MacroCellCache::cell_builds() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return cell_builds_;
}
std::size_t MacroCellCache::flag_builds() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return flag_builds_;
}

}  // namespace tsubu::detail
