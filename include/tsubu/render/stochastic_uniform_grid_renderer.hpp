// Draws a StructuredVolumeObject stochastically, as KVS's
// StochasticUniformGridRenderer: the same march as RayCastingRenderer (same
// samples, same corrected opacities), but each sample is accepted with
// probability α', drawn from RandomStream(seed, pass, pixel, object).uniform(k)
// for sample k; the first accepted sample writes its colour opaque (alpha 1)
// at its view-axis depth. The mean over passes converges to the exact image
// (as 1/√passes; tests/render/stochastic_uniform_grid_renderer_test.cpp), and
// fuses with other stochastic objects by depth test alone.
//
// Uniform and rectilinear grids; curvilinear and vector data throw
// Error(Unsupported), as for RayCastingRenderer.
#pragma once

#include <memory>

#include "tsubu/render/renderer.hpp"
#include "tsubu/render/volume_render_params.hpp"

namespace tsubu {

namespace detail {
class MacroCellCache;
}

class StochasticUniformGridRenderer : public Renderer {
 public:
  using Params = VolumeRenderParams;

  StochasticUniformGridRenderer();
  explicit StochasticUniformGridRenderer(Params p);

  const Params& params() const { return params_; }
  std::string name() const override { return "StochasticUniformGridRenderer"; }
  std::unique_ptr<Drawable> prepare(const Object& object, const FrameContext& frame) const override;
  std::size_t macro_cell_builds() const;

 private:
  Params params_;
  std::shared_ptr<detail::MacroCellCache> cache_;
};

}  // namespace tsubu
