#include "tsubu/render/stochastic_uniform_grid_renderer.hpp"

#include "render/volume_drawable.hpp"

namespace tsubu {

StochasticUniformGridRenderer::StochasticUniformGridRenderer()
    : StochasticUniformGridRenderer(Params{}) {}
StochasticUniformGridRenderer::StochasticUniformGridRenderer(Params p)
    : params_(std::move(p)), cache_(std::make_shared<detail::MacroCellCache>()) {}

std::unique_ptr<Drawable> StochasticUniformGridRenderer::prepare(const Object& object,
                                                                 const FrameContext& frame) const {
  return detail::make_volume_drawable(object, params_, detail::VolumeMode::Stochastic, frame,
                                      *cache_, name());
}

std::size_t StochasticUniformGridRenderer::macro_cell_builds() const {
  return cache_->cell_builds();
}

}  // namespace tsubu
