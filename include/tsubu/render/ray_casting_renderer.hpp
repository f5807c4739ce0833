// Draws a StructuredVolumeObject (uniform or rectilinear grid) by exact ray
// casting, as KVS's RayCastingRenderer: rays from the camera through the grid's
// box, samples every step_voxels, trilinear interpolation, the transfer
// function with opacity corrected for the step, front-to-back compositing with
// early ray termination. One pass gives the converged image.
//
// What it writes: premultiplied RGBA (alpha < 1 where the volume is thin;
// nothing where the ray meets no opaque sample), and as depth the view-axis
// depth of the first sample with non-zero opacity (the front of the visible
// matter), so an opaque fragment in front of that hides the volume.
//
// Curvilinear grids are not drawn here: they will go through the unstructured
// path (hexahedra); prepare() throws Error(Unsupported) for them, and for
// vector data (veclen 3). See docs/structured_volumes.md.
#pragma once

#include <memory>

#include "tsubu/render/renderer.hpp"
#include "tsubu/render/volume_render_params.hpp"

namespace tsubu {

namespace detail {
class MacroCellCache;
}

class RayCastingRenderer : public Renderer {
 public:
  using Params = VolumeRenderParams;

  RayCastingRenderer();
  explicit RayCastingRenderer(Params p);

  const Params& params() const { return params_; }
  std::string name() const override { return "RayCastingRenderer"; }
  std::unique_ptr<Drawable> prepare(const Object& object, const FrameContext& frame) const override;
  // How often the macro-cells' min/max were built (the cache is keyed on the
  // values' storage: after editing values in place, assign a new array).
  std::size_t macro_cell_builds() const;

 private:
  Params params_;
  std::shared_ptr<detail::MacroCellCache> cache_;
};

}  // namespace tsubu
