#include "tsubu/render/light.hpp"

#include <algorithm>

#include "render/specular_power.hpp"

namespace tsubu {

glm::vec3 shade(const Shading& s, const glm::vec3& color, const glm::vec3& n_in, const glm::vec3& p,
                const glm::vec3& v, const Light* lights, std::size_t light_count) {
  if (!s.enabled() || light_count == 0) return color;
  glm::vec3 n = n_in;
  // Face the normal towards the viewer for two-sided lighting.
  if (s.two_sided && glm::dot(n, v) > 0.0f) n = -n;
  glm::vec3 out = s.ambient * color;
  for (std::size_t i = 0; i < light_count; ++i) {
    const Light& l = lights[i];
    const glm::vec3 L = l.to_light(p);
    const float ndl = glm::dot(n, L);
    if (!(ndl > 0.0f)) continue;
    const glm::vec3 lc = l.color * l.intensity;
    out += s.diffuse * ndl * color * lc;
    if (s.model == ShadingModel::Lambert || s.specular <= 0.0f) continue;
    float spec = 0.0f;
    if (s.model == ShadingModel::Phong) {
      const glm::vec3 R = 2.0f * ndl * n - L;
      spec = glm::dot(R, -v);
    } else {
      const glm::vec3 h = L - v;
      const float hl = glm::length(h);
      spec = hl > 0.0f ? glm::dot(n, h / hl) : 0.0f;
    }
    // The power of a clamped base in [0, 1]: no NaN for any shininess >= 0;
    // an integer shininess by squaring (detail::specular_power).
    if (spec > 0.0f)
      out += s.specular * detail::specular_power(std::min(spec, 1.0f), s.shininess) * lc;
  }
  return glm::clamp(out, glm::vec3(0.0f), glm::vec3(1.0f));
}

}  // namespace tsubu
