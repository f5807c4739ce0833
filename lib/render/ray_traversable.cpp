#include "tsubu/render/ray_traversable.hpp"

#include <algorithm>
#include <cmath>

namespace tsubu {

glm::vec4 RayMedium::piece(float u0, float u1, float length) const {
  if (!(length > 0.0f)) return glm::vec4(0.0f);
  const float h = max_step();
  // At most 64 sub-steps: a piece longer than 64 max_step() gets longer ones.
  const int n =
      h > 0.0f && std::isfinite(h) ? int(std::clamp(std::ceil(length / h), 1.0f, 64.0f)) : 1;
  const float dl = length / float(n), du = (u1 - u0) / float(n);
  glm::vec3 c(0.0f);
  float transmittance = 1.0f;
  for (int k = 0; k < n; ++k) {
    const float a = u0 + float(k) * du, b = a + du;
    // Optical depth >= 0 and finite: exp(-depth) in (0, 1].
    const float depth = dl * mean_extinction(a, b);
    if (!(depth > 0.0f)) continue;
    const float alpha = -std::expm1(-depth);
    c += transmittance * alpha * color(0.5f * (a + b));
    transmittance *= 1.0f - alpha;
  }
  return glm::vec4(c, 1.0f - transmittance);
}

}  // namespace tsubu
