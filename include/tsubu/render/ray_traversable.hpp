// What lies along one pixel's ray: the query that exact and hybrid
// compositing (docs/fused.md) put to every ray-traversable drawable (grids,
// tetrahedral meshes, triangles, lines; not particles or points).
//
// An object answers with two ordered lists along the pixel's ray (the
// camera's ray through the pixel centre, t its world distance):
//  * layers: thin surfaces (a triangle or line hit, or a grid sample, which a
//    stochastic renderer draws as a fragment at the sample point), each with
//    premultiplied colour and opacity;
//  * segments: pieces [t0, t1) of a continuous emission-absorption medium
//    (a tetrahedral cell), whose extinction and colour come from a RayMedium
//    as functions of a value u that is linear in t along the segment.
// The compositor merges the lists of every object by t and composites them
// front to back once; where segments of several objects overlap their
// extinctions add and their colours are weighted by extinction.
#pragma once

#include <vector>

#include "tsubu/core/math.hpp"

namespace tsubu {

// A continuous medium, parametrised by u (for a volume: the normalised
// scalar value).
class RayMedium {
 public:
  virtual ~RayMedium() = default;
  // The mean extinction (per world unit) of a piece along which u goes
  // linearly from u0 to u1.
  virtual float mean_extinction(float u0, float u1) const = 0;
  // The emitted colour at u (not premultiplied).
  virtual glm::vec3 color(float u) const = 0;
  // The longest piece (world units) over which the colour may be taken as
  // constant: the sub-step of overlapped pieces and of the default piece().
  virtual float max_step() const = 0;
  // Premultiplied colour (rgb) and opacity (a) of a piece of `length` along
  // which u goes linearly from u0 to u1, when no other medium overlaps it.
  // The default integrates sub-steps of at most max_step(), each with its
  // exact opacity and the colour at its middle.
  virtual glm::vec4 piece(float u0, float u1, float length) const;
};

// A thin layer at t: premultiplied colour (rgb = alpha * colour) and opacity.
struct RayLayer {
  float t = 0.0f;
  glm::vec4 rgba{0.0f};
};

// A piece of medium along [t0, t1) (t1 > t0), u linear from u0 to u1.
struct RaySegment {
  float t0 = 0.0f, t1 = 0.0f;
  float u0 = 0.0f, u1 = 0.0f;
  const RayMedium* medium = nullptr;
};

struct RayContent {
  std::vector<RayLayer> layers;      // increasing t
  std::vector<RaySegment> segments;  // increasing t, not overlapping one another
  void clear() {
    layers.clear();
    segments.clear();
  }
};

class RayTraversable {
 public:
  virtual ~RayTraversable() = default;
  // Appends what lies along the ray of pixel (x, y) with t in [t0, t1).
  // The object may stop once its own opacity along the ray reaches
  // stop_alpha: the light of anything behind is then at most 1 - stop_alpha
  // of what it would be, whatever the other objects hold. Must be callable
  // from many threads at once (const, no shared scratch).
  virtual void trace(int x, int y, float t0, float t1, float stop_alpha, RayContent& out) const = 0;
};

}  // namespace tsubu
