// The drawable shared by the polygon and line renderers (internal): one ray
// per pixel centre through the object's Embree scene, in one of three ways —
// nearest hit (opaque), nearest accepted hit (stochastic), or all hits
// composited front to back (exact transparent).
#pragma once

#include <memory>

#include "render/surface_geometry.hpp"
#include "render/surface_material.hpp"
#include "tsubu/render/renderer.hpp"

namespace tsubu::detail {

// A renderer's BVH cache; the renderer holds it through a shared_ptr so that
// public headers need not know what it is.
class SurfaceCacheHolder {
 public:
  SurfaceCache cache;
};

enum class SurfaceMode : std::uint8_t {
  Exact,       // opaque object: nearest hit; otherwise every layer composited
  Stochastic,  // nearest hit accepted with probability α, written opaque
};

struct SurfaceOptions {
  SurfaceMode mode = SurfaceMode::Exact;
  bool opaque = true;  // every opacity of the object is 1
  Shading shading;
  float termination = 1.0f / 1024.0f;
  float depth_offset = 0.0f;
  // Stochastic with several passes: gather each pixel's layers once per frame
  // and run only the acceptance test per pass (the same keys as the filter).
  bool reuse_layers = true;
};

std::unique_ptr<Drawable> make_surface_drawable(std::shared_ptr<const SurfaceGeometry> geometry,
                                                const SurfaceMaterial& material,
                                                const SurfaceOptions& options,
                                                const FrameContext& frame);

// Throws unless `model` is affine and invertible (rays are mapped into object
// space with its inverse).
void check_model_matrix(const glm::mat4& model, const char* renderer);

}  // namespace tsubu::detail
