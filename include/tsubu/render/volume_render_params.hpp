// Parameters shared by the structured-volume renderers (RayCastingRenderer and
// StochasticUniformGridRenderer): both march the same samples along a ray, so
// their images agree (the stochastic mean converges to the exact image).
//
// Units. A "voxel" is the smallest node spacing of the grid in object space
// (uniform: min(spacing); rectilinear: the smallest mean cell width
// (last - first) / (n - 1) over the axes). The transfer function's opacity is
// the opacity of one voxel of matter (the unit distance Δt₀ = 1 voxel), so a
// step of Δt voxels uses α' = 1 - (1 - α)^(Δt/Δt₀) = 1 - (1 - α)^step_voxels.
// See docs/structured_volumes.md.
#pragma once

#include <cstdint>

#include "tsubu/render/light.hpp"
#include "tsubu/render/transfer_function.hpp"

namespace tsubu {

// Where a shaded sample's gradient comes from (docs/structured_volumes.md,
// "Shading", for the error and the time each costs).
enum class VolumeGradient : std::uint8_t {
  // NodeDifferences for volumes of at most 2^26 nodes (a cache of 1 GiB at
  // most), else SampleDifferences: about the same image error, a shaded frame
  // ~1.4x faster, memory bounded.
  Auto,
  // Central differences of the trilinear field one voxel either side of the
  // sample (one-sided at the faces): six more interpolations, 24 more node
  // reads per shaded sample, no memory.
  SampleDifferences,
  // Central differences at the nodes (one-sided at the faces), computed once
  // per data and cached with the renderer (16 bytes per node: 268 MB for a
  // 256³ grid), trilinearly interpolated at the sample: 8 reads of 16 bytes.
  NodeDifferences,
};

// How the marches read a volume's values. Never changes the image, only the
// time and memory (docs/structured_volumes.md, "Layout").
enum class VolumeLayout : std::uint8_t {
  // Bricked where it applies (the exact, unshaded SIMD march of float values
  // on a uniform grid) and its copy takes at most 512 MiB; else Padded where
  // the object's array would put consecutive slices (or rows) in the same few
  // cache sets and the copy takes at most 512 MiB; else AsGiven.
  Auto,
  // The object's own array: no memory (and no copy per frame for data that
  // gets a new array every frame).
  AsGiven,
  // A copy, made once per data and cached with the renderer, whose slices
  // (and rows that are whole multiples of 4 KiB) are one 64-byte cache line
  // longer: about the volume's size once more. The 256³ float benchmark
  // frame was 6-14% faster (docs). Where no stride needs it, AsGiven.
  Padded,
  // For the exact, unshaded SIMD march of float values on a uniform grid
  // with two nodes or more on every axis: a copy, made once per data and
  // cached with the renderer, in bricks of 16³ cells, each holding its 17³
  // nodes (the far faces repeated), so that a cell's 8 corners lie within
  // about 1.2 KiB: about 1.2 times the volume's size. The 256³ float
  // benchmark frame was ~10% faster than Padded (docs). The copy is made when
  // the volume's tiles are first drawn; an exact composite (RenderMode::Exact,
  // Hybrid) traces the object's array instead. Anything else (shaded,
  // stochastic, other value types or grids) marches as Padded.
  Bricked,
};

struct VolumeRenderParams {
  // Distance between samples along a ray, in voxels (see above); in [1e-3, 1e4].
  float step_voxels = 0.5f;
  // The colour and opacity map. Its range (set_range) is honoured when set;
  // otherwise the volume's range() (its value_range, else the data's range).
  TransferFunction transfer_function;
  // Exact renderer: a ray stops once its accumulated opacity reaches this
  // (1 disables early termination except for fully opaque samples).
  float termination_alpha = 0.99f;
  // Shading happens only when a model is set here AND the scene has a light;
  // otherwise no gradient is computed.
  Shading shading;
  // The gradient of shaded samples (unused unshaded).
  VolumeGradient gradient = VolumeGradient::Auto;
  // Skip macro-cells (bricks of macro_cell_voxels³ cells) whose value range
  // maps to zero opacity. Never changes the image, only the time.
  bool empty_space_skipping = true;
  // The brick edge in cells: a power of two in [2, 64], or 0 for the automatic
  // size, chosen per volume and transfer function among 8, 16 and 32 by a cost
  // model of the share of bricks each leaves to march (docs/structured_volumes.md).
  int macro_cell_voxels = 0;
  // Stochastic renderer with several passes: one march per pixel answers all
  // the passes of a frame (the same fragments as marching every pass; stored
  // per pass and pixel, so only for images up to 4096² and at most 2^25
  // fragments). Never changes the image, only the time and memory.
  bool share_march = true;
  // The values' layout in memory (see VolumeLayout).
  VolumeLayout layout = VolumeLayout::Auto;
};

}  // namespace tsubu
