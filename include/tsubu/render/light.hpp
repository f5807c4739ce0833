// Lights and the reflection models renderers shade with.
#pragma once

#include <cstdint>

#include "tsubu/core/math.hpp"

namespace tsubu {

enum class LightType : std::uint8_t { Directional, Point };

struct Light {
  LightType type = LightType::Directional;
  glm::vec3 position{0.0f, 0.0f, 10.0f};   // Point
  glm::vec3 direction{0.0f, 0.0f, -1.0f};  // Directional: the way the light travels
  glm::vec3 color{1.0f};
  float intensity = 1.0f;

  // The unit vector from p towards the light.
  glm::vec3 to_light(const glm::vec3& p) const {
    const glm::vec3 v = type == LightType::Point ? position - p : -direction;
    const float len = glm::length(v);
    return len > 0.0f ? v / len : glm::vec3(0.0f, 0.0f, 1.0f);
  }
};

enum class ShadingModel : std::uint8_t { None, Lambert, Phong, BlinnPhong };

struct Shading {
  ShadingModel model = ShadingModel::None;
  float ambient = 0.3f;
  float diffuse = 0.7f;
  float specular = 0.0f;
  float shininess = 20.0f;
  bool two_sided = true;  // light the back of a surface as its front

  bool enabled() const { return model != ShadingModel::None; }
};

// Shades a base colour at a point with unit normal n seen along view direction
// v (unit, from the eye towards the point). With no light or no model the
// colour comes back unchanged.
glm::vec3 shade(const Shading& s, const glm::vec3& color, const glm::vec3& n, const glm::vec3& p,
                const glm::vec3& v, const Light* lights, std::size_t light_count);

}  // namespace tsubu
