// Analytic test volumes made in code: benchmarks and accuracy tests need data
// whose exact values are known everywhere, not only at the nodes.
#pragma once

#include "tsubu/object/structured_volume_object.hpp"

namespace tsubu {

// The Marschner-Lobb signal (Marschner & Lobb, "An evaluation of reconstruction
// filters for volume rendering", IEEE Visualization 1994) at a point of
// [-1, 1]^3; values in [0, 1].
float marschner_lobb_value(const glm::vec3& p, float f_m = 6.0f, float alpha = 0.25f);

// The signal sampled at n^3 nodes spanning [-1, 1]^3 (origin -1, spacing
// 2/(n-1)), float values, value range [0, 1].
StructuredVolumeObject marschner_lobb(unsigned n = 256, float f_m = 6.0f, float alpha = 0.25f);

}  // namespace tsubu
