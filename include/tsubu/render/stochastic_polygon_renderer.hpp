// Draws a PolygonObject stochastically (KVS's StochasticPolygonRenderer): in
// each pass a ray takes the nearest hit that it accepts, and it accepts a hit
// on a triangle with probability α, the opacity there (object, per-face or
// per-vertex). The acceptance is decided inside Embree's intersection filter by
// a random number keyed by (seed, pass, pixel, object, triangle id), so the
// order in which Embree visits triangles cannot change the image. The accepted
// hit is written opaque with its depth; the compositor's ensemble average over
// passes converges to front-to-back compositing of all layers, as
// PolygonRenderer draws it exactly.
#pragma once

#include <memory>

#include "tsubu/render/polygon_renderer.hpp"

namespace tsubu {

class StochasticPolygonRenderer : public Renderer {
 public:
  struct Params {
    Shading shading{ShadingModel::Lambert};
    // Added to the depth written (world units along the view axis): a positive
    // offset lets lines or points on the surface win the depth test (KVS's
    // polygon offset).
    float depth_offset = 0.0f;
    // Edge enhancement, in [0, 16]: opacity α seen at angle θ to the normal
    // becomes 1 − (1 − α)^(1/|cos θ|^k) (lib/render/surface_material.hpp).
    float edge_factor = 0.0f;
    // With several passes, gather each pixel's ordered layers once per frame
    // (through Embree's filter, as PolygonRenderer's exact path) and make only
    // the acceptance test per pass, keyed exactly as the filter keys it. Same
    // distribution, a fraction of the time; false traces every pass through
    // the filter.
    bool reuse_layers = true;
  };

  StochasticPolygonRenderer();
  explicit StochasticPolygonRenderer(Params p);

  const Params& params() const { return params_; }
  std::string name() const override { return "StochasticPolygonRenderer"; }
  std::unique_ptr<Drawable> prepare(const Object& object, const FrameContext& frame) const override;

 private:
  Params params_;
  std::shared_ptr<detail::SurfaceCacheHolder> cache_;
};

}  // namespace tsubu
