// The Drawable behind RayCastingRenderer and StochasticUniformGridRenderer:
// validates the volume and parameters, builds the per-frame state (classifier
// table, macro-cells from the cache, object-space box) and dispatches once on
// data type and grid type, so render_tile runs a fully typed loop. Internal.
#pragma once

#include <memory>

#include "render/macro_cells.hpp"
#include "tsubu/render/renderer.hpp"
#include "tsubu/render/volume_render_params.hpp"

namespace tsubu::detail {

enum class VolumeMode : std::uint8_t { Exact, Stochastic };

std::unique_ptr<Drawable> make_volume_drawable(const Object& object,
                                               const VolumeRenderParams& params, VolumeMode mode,
                                               const FrameContext& frame, MacroCellCache& cache,
                                               const std::string& renderer_name);

}  // namespace tsubu::detail
