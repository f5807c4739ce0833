// Draws a PointObject as opaque, depth-tested disc splats.
//
// An opacity below 1 becomes a probability: in each pass a point is drawn with
// probability `opacity`, decided by a random number keyed by (seed, pass,
// object, point id), so the average over passes shows it that transparent.
// When the object has several particle sets, pass k draws set k mod sets.
// Shading (Lambert by default) happens only when the object has normals, a
// shading model is set and the scene has a light.
#pragma once

#include "tsubu/render/renderer.hpp"

namespace tsubu {

class StochasticPointRenderer : public Renderer {
 public:
  struct Params {
    float point_size_px = 2.0f;  // disc diameter in pixels
    float opacity = 1.0f;        // probability that a point is drawn in a pass
    Shading shading;
  };

  StochasticPointRenderer() = default;
  explicit StochasticPointRenderer(Params p) : params_(p) {}

  const Params& params() const { return params_; }
  std::string name() const override { return "StochasticPointRenderer"; }
  std::unique_ptr<Drawable> prepare(const Object& object, const FrameContext& frame) const override;

 private:
  Params params_;
};

}  // namespace tsubu
