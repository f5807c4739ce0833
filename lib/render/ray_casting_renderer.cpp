#include "tsubu/render/ray_casting_renderer.hpp"

#include "render/volume_drawable.hpp"

namespace tsubu {

RayCastingRenderer::RayCastingRenderer() : RayCastingRenderer(Params{}) {}
RayCastingRenderer::RayCastingRenderer(Params p)
    : params_(std::move(p)), cache_(std::make_shared<detail::MacroCellCache>()) {}

std::unique_ptr<Drawable> RayCastingRenderer::prepare(const Object& object,
                                                      const FrameContext& frame) const {
  return detail::make_volume_drawable(object, params_, detail::VolumeMode::Exact, frame, *cache_,
                                      name());
}

std::size_t RayCastingRenderer::macro_cell_builds() const {
  return cache_->cell_builds();
}

}  // namespace tsubu
