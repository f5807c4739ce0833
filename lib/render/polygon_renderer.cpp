#include "tsubu/render/polygon_renderer.hpp"

#include "render/surface_drawable.hpp"
#include "tsubu/render/stochastic_polygon_renderer.hpp"

namespace tsubu {

namespace {

const PolygonObject& polygon_of(const Object& object, const char* renderer) {
  const auto* p = std::get_if<PolygonObject>(&object);
  if (!p)
    throw Error(
        ErrorKind::InvalidArgument,
        std::string(renderer) + " draws a PolygonObject, not a " + std::string(type_name(object)));
  return *p;
}

void check_edge_factor(float k, const char* renderer) {
  if (!(k >= 0.0f && k <= 16.0f))
    throw invalid_argument(std::string(renderer) + " edge factor must be in [0, 16]");
}

}  // namespace

PolygonRenderer::PolygonRenderer() : PolygonRenderer(Params{}) {}
PolygonRenderer::PolygonRenderer(Params p)
    : params_(p), cache_(std::make_shared<detail::SurfaceCacheHolder>()) {}

std::unique_ptr<Drawable> PolygonRenderer::prepare(const Object& object,
                                                   const FrameContext& frame) const {
  const PolygonObject& o = polygon_of(object, "PolygonRenderer");
  detail::check_model_matrix(frame.model, "PolygonRenderer");
  check_edge_factor(params_.edge_factor, "PolygonRenderer");
  if (!(params_.termination >= 0.0f && params_.termination < 1.0f))
    throw invalid_argument("PolygonRenderer termination must be in [0, 1)");
  auto g = detail::polygon_geometry(o, cache_->cache, frame.threading);
  detail::SurfaceMaterial m = detail::SurfaceMaterial::of(o, frame.model);
  m.edge_factor = params_.edge_factor;
  detail::SurfaceOptions opt;
  opt.mode = detail::SurfaceMode::Exact;
  // Edge enhancement can only raise opacity: an opaque object stays opaque.
  opt.opaque = o.is_opaque();
  opt.shading = params_.shading;
  opt.termination = params_.termination;
  return detail::make_surface_drawable(std::move(g), m, opt, frame);
}

StochasticPolygonRenderer::StochasticPolygonRenderer() : StochasticPolygonRenderer(Params{}) {}
StochasticPolygonRenderer::StochasticPolygonRenderer(Params p)
    : params_(p), cache_(std::make_shared<detail::SurfaceCacheHolder>()) {}

std::unique_ptr<Drawable> StochasticPolygonRenderer::prepare(const Object& object,
                                                             const FrameContext& frame) const {
  const PolygonObject& o = polygon_of(object, "StochasticPolygonRenderer");
  detail::check_model_matrix(frame.model, "StochasticPolygonRenderer");
  check_edge_factor(params_.edge_factor, "StochasticPolygonRenderer");
  if (!std::isfinite(params_.depth_offset))
    throw invalid_argument("StochasticPolygonRenderer depth offset must be finite");
  auto g = detail::polygon_geometry(o, cache_->cache, frame.threading);
  detail::SurfaceMaterial m = detail::SurfaceMaterial::of(o, frame.model);
  m.edge_factor = params_.edge_factor;
  detail::SurfaceOptions opt;
  opt.mode = detail::SurfaceMode::Stochastic;
  opt.opaque = o.is_opaque();
  opt.shading = params_.shading;
  opt.depth_offset = params_.depth_offset;
  opt.reuse_layers = params_.reuse_layers;
  return detail::make_surface_drawable(std::move(g), m, opt, frame);
}

}  // namespace tsubu
