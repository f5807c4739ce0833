// Exact compositing of many ray-traversable objects along one ray (internal;
// the model is in docs/fused.md). Each object's layers and segments along the
// pixel's ray are merged by t and composited front to back once:
//  * a layer: C += T a c, T *= 1 - a;
//  * a piece of segments between two consecutive events (a layer, a segment's
//    start or end): one medium alone by its own piece(); several overlapping
//    by sub-steps in which the optical depths D_i add, opacity 1 - exp(-ΣD_i),
//    colour Σ D_i c_i / Σ D_i.
// Layers at equal t keep the objects' order: the earlier object is in front,
// as the depth test (z < z_there) keeps the fragment written first.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "tsubu/render/ray_traversable.hpp"

namespace tsubu::detail {

struct FusedPixel {
  glm::vec3 color{0.0f};       // premultiplied
  float transmittance = 1.0f;  // 1 - alpha
  float t_first = 0.0f;        // t of the first contribution, when `any`
  // Nothing past t_end changes the result: the ray terminated there or its
  // content ended there (t1 when it was cut at t1).
  float t_end = 0.0f;
  bool any = false;
};

// Per-thread scratch, reused from pixel to pixel (no allocation once warm).
class RayMerger {
 public:
  // Composites what `objects` hold along pixel (x, y)'s ray in [0, t1);
  // stops once the opacity reaches stop_alpha.
  FusedPixel composite(std::span<const RayTraversable* const> objects, int x, int y, float t1,
                       float stop_alpha);

 private:
  struct LayerRef {
    float t;
    std::uint32_t object, index;
  };
  std::vector<RayContent> content_;
  std::vector<LayerRef> layers_;
  std::vector<std::size_t> cursor_;
  std::vector<const RaySegment*> active_;
};

}  // namespace tsubu::detail
