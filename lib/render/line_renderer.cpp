#include "tsubu/render/line_renderer.hpp"

#include "render/surface_drawable.hpp"

namespace tsubu {

namespace {

const LineObject& line_of(const Object& object, const char* renderer) {
  const auto* l = std::get_if<LineObject>(&object);
  if (!l)
    throw Error(ErrorKind::InvalidArgument, std::string(renderer) + " draws a LineObject, not a " +
                                                std::string(type_name(object)));
  return *l;
}

detail::CurveStyle curve_style(LineStyle s) {
  return s == LineStyle::Round ? detail::CurveStyle::Round : detail::CurveStyle::Flat;
}

}  // namespace

LineRenderer::LineRenderer() : LineRenderer(Params{}) {}
LineRenderer::LineRenderer(Params p)
    : params_(p), cache_(std::make_shared<detail::SurfaceCacheHolder>()) {}

std::unique_ptr<Drawable> LineRenderer::prepare(const Object& object,
                                                const FrameContext& frame) const {
  const LineObject& o = line_of(object, "LineRenderer");
  detail::check_model_matrix(frame.model, "LineRenderer");
  if (!(params_.termination >= 0.0f && params_.termination < 1.0f))
    throw invalid_argument("LineRenderer termination must be in [0, 1)");
  auto g = detail::line_geometry(o, curve_style(params_.style), cache_->cache, frame.threading);
  const detail::SurfaceMaterial m = detail::SurfaceMaterial::of(o, *g, frame.model);
  detail::SurfaceOptions opt;
  opt.mode = detail::SurfaceMode::Exact;
  opt.opaque = o.opacity >= 1.0f;
  opt.shading = params_.shading;
  opt.termination = params_.termination;
  return detail::make_surface_drawable(std::move(g), m, opt, frame);
}

StochasticLineRenderer::StochasticLineRenderer() : StochasticLineRenderer(Params{}) {}
StochasticLineRenderer::StochasticLineRenderer(Params p)
    : params_(p), cache_(std::make_shared<detail::SurfaceCacheHolder>()) {}

std::unique_ptr<Drawable> StochasticLineRenderer::prepare(const Object& object,
                                                          const FrameContext& frame) const {
  const LineObject& o = line_of(object, "StochasticLineRenderer");
  detail::check_model_matrix(frame.model, "StochasticLineRenderer");
  if (!std::isfinite(params_.depth_offset))
    throw invalid_argument("StochasticLineRenderer depth offset must be finite");
  auto g = detail::line_geometry(o, curve_style(params_.style), cache_->cache, frame.threading);
  const detail::SurfaceMaterial m = detail::SurfaceMaterial::of(o, *g, frame.model);
  detail::SurfaceOptions opt;
  opt.mode = detail::SurfaceMode::Stochastic;
  opt.opaque = o.opacity >= 1.0f;
  opt.shading = params_.shading;
  opt.depth_offset = params_.depth_offset;
  opt.reuse_layers = params_.reuse_layers;
  return detail::make_surface_drawable(std::move(g), m, opt, frame);
}

}  // namespace tsubu
