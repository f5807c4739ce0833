// Draws an UnstructuredVolumeObject (any cell type) by walking each pixel's
// ray from cell to cell through its tetrahedra, exactly: every segment's
// colour and opacity come from a pre-integration table for the linear value
// along it, composited front to back (docs/unstructured_volumes.md).
//
// Writes premultiplied RGBA (alpha < 1 where the volume is thin; traits
// translucent) with, as its depth, the view-axis depth of the entry into the
// first segment of non-zero opacity. Deterministic: one pass, no randomness.
#pragma once

#include <memory>

#include "tsubu/render/renderer.hpp"
#include "tsubu/render/transfer_function.hpp"

namespace tsubu {

namespace detail {
class TetVolumeCache;
}

// What both tetrahedra renderers take.
struct TetrahedraParams {
  TransferFunction transfer_function;
  // The distance over which the transfer function's opacity applies (as VTK's
  // ScalarOpacityUnitDistance), in world units; 0 picks the longest side of
  // the object's world bounds / 255.
  float opacity_unit_distance = 0.0f;
  // Reorder nodes and cells along a Morton curve when preparing the mesh. Off
  // by default: on a mesh already in grid order it measured slightly slower
  // (docs/unstructured_volumes.md); it may help meshes stored in random order.
  bool morton_order = false;
  // Shading with the gradient of the linear field in each tetrahedron
  // (constant per cell; the normal is the negated gradient, none where it is
  // zero, e.g. cell data). Only when a model is set here AND the scene has a
  // light; otherwise no gradient is computed.
  Shading shading;
};

class TetrahedraRenderer : public Renderer {
 public:
  struct Params : TetrahedraParams {
    // Stop a ray once its accumulated opacity reaches this (1 = never early).
    float early_termination = 0.99f;
  };

  TetrahedraRenderer();
  explicit TetrahedraRenderer(Params p);

  const Params& params() const { return params_; }
  std::string name() const override { return "TetrahedraRenderer"; }
  std::unique_ptr<Drawable> prepare(const Object& object, const FrameContext& frame) const override;

 private:
  Params params_;
  std::shared_ptr<detail::TetVolumeCache> cache_;  // prepared meshes and tables, across frames
};

}  // namespace tsubu
