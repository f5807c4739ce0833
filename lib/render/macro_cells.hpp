// Macro-cells for empty-space skipping: the grid's cells grouped into bricks of
// B^3, each holding the min and max of the node values its samples can read.
// A brick whose [min, max] maps to zero opacity is transparent, and each
// transparent brick holds its Chebyshev radius r: the cube of (2r - 1)^3
// bricks centred on it is transparent (the nearest brick that is not lies r
// bricks away in the max norm). The integrator leaps past that whole cube.
//
// A brick covers cells [bB, (b+1)B) per axis, so its samples read nodes
// [bB, (b+1)B], the range it holds (since 2026-12-17 without a margin: the
// one-node margin each side, which covered a sample whose position rounds
// across the face, made a brick of 4 cells 7 nodes wide). Instead the march
// checks that the last sample a leap skips lies in the skipped box
// (RayMarch::past_brick), so skipping can never change a sample's opacity.
// NaN nodes are left out (a NaN sample is transparent); infinities are kept.
//
// Min/max depend on the data only and are cached across frames, keyed on the
// values' storage identity (the cache keeps a reference, so the identity stays
// unique); the empty flags depend on the transfer function too and are cached
// with its opacity table and range. Internal to the library.
#pragma once

#include <cstdint>
#include <memory>
#include <mutex>
#include <vector>

#include "render/march_values.hpp"
#include "render/node_gradients.hpp"
#include "render/volume_classifier.hpp"
#include "tsubu/core/parallel.hpp"
#include "tsubu/object/structured_volume_object.hpp"

namespace tsubu::detail {

struct MacroCells {
  int size = 8;                 // B: cells per brick edge
  int shift = 3;                // log2(B)
  glm::ivec3 bricks{0};         // bricks per axis
  std::vector<float> min, max;  // per brick, x fastest

  std::size_t index(const glm::ivec3& b) const {
    return (std::size_t(b.z) * bricks.y + b.y) * bricks.x + b.x;
  }
  // The node range (inclusive) of the cube of
  // bricks of Chebyshev radius r >= 1 about brick b, clipped to the grid; r =
  // 1 is brick b alone.
  void node_range(const glm::ivec3& b, int r, const glm::ivec3& dims, glm::ivec3& lo,
                  glm::ivec3& hi) const {
    lo = glm::max((b - (r - 1)) * size, glm::ivec3(0));
    hi = glm::min((b + r) * size, glm::max(dims - 1, glm::ivec3(0)));
  }
};

// Builds the min/max of every brick (B must be a power of two in [2, 64]).
MacroCells build_macro_cells(const StructuredVolumeObject& volume, int brick_size,
                             const Threading& threading);

// One flag per brick: 1 when the brick is transparent under `cls`.
std::vector<std::uint8_t> empty_bricks(const MacroCells& cells, const VolumeClassifier& cls);

// The largest Chebyshev radius a brick's leap may take (one byte).
inline constexpr int kMaxBrickRadius = 255;
// Per brick, from the flags of empty_bricks: 0 where the brick is not
// transparent, else its Chebyshev radius r, capped at kMaxBrickRadius: every
// brick within r - 1 of it along each axis (the cube of (2r - 1)^3 bricks
// about it, as far as it lies in the grid) is transparent. Bricks outside the
// grid count as transparent (a ray never samples there).
std::vector<std::uint8_t> brick_radii(const MacroCells& cells,
                                      const std::vector<std::uint8_t>& empty);

// The automatic brick size (macro_cell_voxels = 0): one of kAutoBrickSizes,
// the one of least modelled frame cost (1 - e)(1 + kBrickCrossingCost / B),
// where e is the share of the bricks of size B that are transparent (the
// samples left to march) and kBrickCrossingCost / B what a ray's crossing of a
// brick every B samples costs, in samples. kBrickCrossingCost was fitted to
// the frames measured on this machine (docs/structured_volumes.md: ML 256³
// under the peer's transfer function takes 16, the MRI volume 8). Ties take
// the smaller size. Only the time depends on it, never the image.
inline constexpr int kAutoBrickSizes[3] = {8, 16, 32};
inline constexpr double kBrickCrossingCost = 1.2;
double modelled_brick_cost(double empty_share, int brick_size);
// The size among kAutoBrickSizes of least cost, from the empty share of each.
int choose_brick_size(const double (&empty_share)[3]);

// Thread-safe cache of macro-cells and their empty flags across frames (and
// of the renderer's other per-data state: the data range, and the fragment
// store of the shared stochastic march, recycled so that a frame does not
// page-fault 64 MB of fresh memory).
class MacroCellCache : public std::enable_shared_from_this<MacroCellCache> {
 public:
  struct Store {
    std::unique_ptr<glm::vec4[]> data;
    std::size_t size = 0;
  };
  // A store of at least n entries: the one kept from an earlier frame when it
  // fits (and is not over twice as large), else a new one. Uninitialised.
  Store take_store(std::size_t n);
  // Keeps `s` for the next frame (one store at most).
  void give_back(Store s);

  struct Result {
    std::shared_ptr<const MacroCells> cells;
    // Per brick its Chebyshev radius (brick_radii: 0 where not transparent),
    // then three zero bytes (for 32-bit gathers).
    std::shared_ptr<const std::vector<std::uint8_t>> empty;
  };
  // brick_size 0: the automatic size (choose_brick_size), from the flags of
  // every size in kAutoBrickSizes under `cls` (each built once and cached).
  Result get(const StructuredVolumeObject& volume, int brick_size, const VolumeClassifier& cls,
             const Threading& threading);
  // The volume's range(): its value_range, else the finite range of its
  // data, computed once per data (a sweep of the whole volume, 100 ms for the
  // 35 MB MRI volume, was a quarter of a 16-pass frame when done per frame).
  ValueRange range(const StructuredVolumeObject& volume);
  // The volume's per-node gradients (VolumeGradient::NodeDifferences), built
  // once per data (same key and rule as the macro-cells); the two most
  // recently used volumes are kept (16 bytes per node each).
  std::shared_ptr<const NodeGradients> node_gradients(const StructuredVolumeObject& volume,
                                                      const Threading& threading);
  // The volume's values in the layout `strides` (VolumeLayout::Padded), copied
  // once per data and layout; the two most recently used are kept.
  std::shared_ptr<const MarchValues> march_values(const StructuredVolumeObject& volume,
                                                  NodeStrides strides, const Threading& threading);
  // The volume's bricked copy (VolumeLayout::Bricked; float values,
  // MarchBricks::applies), made once per data; the two most recently used
  // are kept.
  std::shared_ptr<const MarchBricks> march_bricks(const StructuredVolumeObject& volume,
                                                  const Threading& threading);
  // How many times min/max and flags were built (for tests of the cache).
  std::size_t cell_builds() const;
  std::size_t flag_builds() const;
  std::size_t range_builds() const;
  std::size_t gradient_builds() const;
  std::size_t march_value_builds() const;
  std::size_t march_brick_builds() const;

 private:
  struct Entry {
    ValueArray pin;  // keeps the storage alive, so its identity is not reused
    glm::uvec3 dims{0};
    int brick_size = 0;
    std::shared_ptr<const MacroCells> cells;
    std::vector<float> flags_alpha;  // the opacity table the flags were made for
    float flags_lo = 0.0f, flags_hi = 0.0f;
    std::shared_ptr<const std::vector<std::uint8_t>> empty;
  };
  Result get_locked(const StructuredVolumeObject& volume, int brick_size,
                    const VolumeClassifier& cls, const Threading& threading);
  mutable std::mutex mutex_;
  // Most recently used last; a few at most. Held by pointer so that reordering
  // never moves an Entry.
  std::vector<std::unique_ptr<Entry>> entries_;
  struct RangeEntry {
    ValueArray pin;
    ValueRange range;
  };
  std::vector<std::unique_ptr<RangeEntry>> ranges_;
  // Per-data state of up to two volumes, most recently used last: the node
  // gradients, the padded values (`strides` set), the bricked values.
  template <class Built>
  struct DataEntry {
    ValueArray pin;
    glm::uvec3 dims{0};
    NodeStrides strides;
    std::shared_ptr<const Built> built;
  };
  template <class Built, class Build>
  std::shared_ptr<const Built> per_data(std::vector<std::unique_ptr<DataEntry<Built>>>& entries,
                                        const StructuredVolumeObject& volume, NodeStrides strides,
                                        std::size_t& builds, Build&& build);
  std::vector<std::unique_ptr<DataEntry<NodeGradients>>> gradients_;
  std::vector<std::unique_ptr<DataEntry<MarchValues>>> march_values_;
  std::vector<std::unique_ptr<DataEntry<MarchBricks>>> march_bricks_;
  Store spare_;
  std::size_t cell_builds_ = 0, flag_builds_ = 0, range_builds_ = 0, gradient_builds_ = 0,
              march_value_builds_ = 0, march_brick_builds_ = 0;
};

}  // namespace tsubu::detail
