// Draws a PolygonObject by ray casting through an Embree BVH (KVS's
// PolygonRenderer, without the GPU).
//
// An opaque object (every opacity 1) gives the nearest hit per pixel, shaded
// with the object's normals (interpolated vertex normals, face normals, or
// normals of the counter-clockwise faces when it has none) and its per-vertex,
// per-face or object colour. A semi-transparent object is drawn exactly: every
// hit along the ray composited front to back in depth order, with early ray
// termination; the pixel gets premultiplied RGBA (alpha < 1) and the depth of
// the nearest hit, and the drawable is translucent. This is the noise-free
// limit that StochasticPolygonRenderer's ensemble average converges to.
//
// The BVH is built once per object (keyed on its arrays and their content) and
// reused across passes, frames and scenes drawn with this renderer.
#pragma once

#include <memory>

#include "tsubu/render/renderer.hpp"

namespace tsubu {

namespace detail {
class SurfaceCacheHolder;
}

class PolygonRenderer : public Renderer {
 public:
  struct Params {
    Shading shading{ShadingModel::Lambert};
    // Exact path: stop once the light still reaching the eye is below this
    // (1/1024: below half an 8-bit step; 0 composites every layer).
    float termination = 1.0f / 1024.0f;
    // Opacity raised where the surface is seen edge-on (see
    // StochasticPolygonRenderer::Params::edge_factor); 0 leaves it alone.
    float edge_factor = 0.0f;
  };

  PolygonRenderer();
  explicit PolygonRenderer(Params p);

  const Params& params() const { return params_; }
  std::string name() const override { return "PolygonRenderer"; }
  std::unique_ptr<Drawable> prepare(const Object& object, const FrameContext& frame) const override;

 private:
  Params params_;
  std::shared_ptr<detail::SurfaceCacheHolder> cache_;
};

}  // namespace tsubu
