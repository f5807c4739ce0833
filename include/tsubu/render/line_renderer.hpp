// Draws a LineObject (strip, uniline, polyline or segments) as Embree linear
// curves of the object's widths (object space): flat ribbons facing the ray,
// or round tubes. Colours per vertex (interpolated along each segment), per
// line or per object.
//
// LineRenderer draws an opaque object as the nearest hit and a
// semi-transparent one (opacity < 1) exactly, every segment along the ray
// composited front to back (translucent). StochasticLineRenderer accepts each
// hit with probability `opacity`, keyed by (seed, pass, pixel, object,
// segment id), and writes it opaque: its average converges to LineRenderer's
// image. Lines are unshaded unless a shading model is set (then round tubes
// use their surface normal, flat ribbons face the viewer).
#pragma once

#include <cstdint>
#include <memory>

#include "tsubu/render/polygon_renderer.hpp"

namespace tsubu {

enum class LineStyle : std::uint8_t { Flat, Round };

class LineRenderer : public Renderer {
 public:
  struct Params {
    LineStyle style = LineStyle::Flat;
    Shading shading;                     // none by default, as KVS draws lines
    float termination = 1.0f / 1024.0f;  // as PolygonRenderer::Params
  };

  LineRenderer();
  explicit LineRenderer(Params p);

  const Params& params() const { return params_; }
  std::string name() const override { return "LineRenderer"; }
  std::unique_ptr<Drawable> prepare(const Object& object, const FrameContext& frame) const override;

 private:
  Params params_;
  std::shared_ptr<detail::SurfaceCacheHolder> cache_;
};

class StochasticLineRenderer : public Renderer {
 public:
  struct Params {
    LineStyle style = LineStyle::Flat;
    Shading shading;
    float depth_offset = 0.0f;  // as StochasticPolygonRenderer::Params
    bool reuse_layers = true;   // as StochasticPolygonRenderer::Params
  };

  StochasticLineRenderer();
  explicit StochasticLineRenderer(Params p);

  const Params& params() const { return params_; }
  std::string name() const override { return "StochasticLineRenderer"; }
  std::unique_ptr<Drawable> prepare(const Object& object, const FrameContext& frame) const override;

 private:
  Params params_;
  std::shared_ptr<detail::SurfaceCacheHolder> cache_;
};

}  // namespace tsubu
