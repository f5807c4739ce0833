#include "tsubu/filter/analytic_volumes.hpp"

#include <cmath>

namespace tsubu {

namespace {
constexpr double kPi = 3.14159265358979323846;
}

float marschner_lobb_value(const glm::vec3& p, float f_m, float alpha) {
  // Evaluated in double so that the sampled grid matches the peer's float32
  // numpy version to the last bit or two.
  const double r = std::sqrt(double(p.x) * p.x + double(p.y) * p.y);
  const double rho = std::cos(2.0 * kPi * f_m * std::cos(kPi * r / 2.0));
  return float((1.0 - std::sin(kPi * p.z / 2.0) + alpha * (1.0 + rho)) / (2.0 * (1.0 + alpha)));
}

StructuredVolumeObject marschner_lobb(unsigned n, float f_m, float alpha) {
  StructuredVolumeObject v;
  v.grid = GridType::Uniform;
  v.dims = glm::uvec3(n);
  v.origin = glm::vec3(-1.0f);
  v.spacing = glm::vec3(n > 1 ? 2.0f / float(n - 1) : 1.0f);
  Array<float> values(v.node_count());
  for (unsigned k = 0; k < n; ++k)
    for (unsigned j = 0; j < n; ++j)
      for (unsigned i = 0; i < n; ++i)
        values[v.index(i, j, k)] = marschner_lobb_value(
            v.origin + v.spacing * glm::vec3(float(i), float(j), float(k)), f_m, alpha);
  v.values = values;
  v.value_range = ValueRange{0.0, 1.0};
  return v;
}

}  // namespace tsubu
