// Small scenes and helpers shared by several tests.
#pragma once

#include <cstdint>
#include <vector>

#include "tsubu/scene/stochastic_rendering_compositor.hpp"

namespace tsubu::test {

// Renders and returns the 8-bit RGBA bytes: what determinism tests compare.
inline std::vector<std::uint8_t> render_bytes(const Scene& scene, RenderOptions options) {
  return render(scene, options).image.to_rgba8();
}

}  // namespace tsubu::test
