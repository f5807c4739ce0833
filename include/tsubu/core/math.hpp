// GLM is tsubu's math vocabulary; this header adds bounds and the few helpers
// every role needs.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>

namespace tsubu {

// An axis-aligned box. A default-constructed box is empty (min > max).
struct Bounds {
  glm::vec3 min{std::numeric_limits<float>::max()};
  glm::vec3 max{std::numeric_limits<float>::lowest()};

  bool empty() const { return min.x > max.x || min.y > max.y || min.z > max.z; }
  void extend(const glm::vec3& p) {
    min = glm::min(min, p);
    max = glm::max(max, p);
  }
  void extend(const Bounds& b) {
    if (b.empty()) return;
    extend(b.min);
    extend(b.max);
  }
  glm::vec3 center() const { return 0.5f * (min + max); }
  glm::vec3 extent() const { return empty() ? glm::vec3(0.0f) : max - min; }
  float diagonal() const { return glm::length(extent()); }
  Bounds transformed(const glm::mat4& m) const;
};

inline Bounds Bounds::transformed(const glm::mat4& m) const {
  Bounds out;
  if (empty()) return out;
  for (int i = 0; i < 8; ++i) {
    glm::vec3 corner((i & 1) ? max.x : min.x, (i & 2) ? max.y : min.y, (i & 4) ? max.z : min.z);
    out.extend(glm::vec3(m * glm::vec4(corner, 1.0f)));
  }
  return out;
}

// A ray o + t d, with t in [t_min, t_max).
struct Ray {
  glm::vec3 origin{0.0f};
  glm::vec3 direction{0.0f, 0.0f, -1.0f};
  float t_min = 0.0f;
  float t_max = std::numeric_limits<float>::infinity();
};

// Clips a ray to a box (the slab method). Returns false when they do not meet.
// Robust to zero direction components: 1/0 = ±inf makes the slab either all or
// nothing, and the NaN of 0·inf (origin on a slab plane) is discarded by the
// min/max ordering below.
inline bool clip_ray_to_box(const Ray& ray, const Bounds& box, float& t0, float& t1) {
  t0 = ray.t_min;
  t1 = ray.t_max;
  for (int a = 0; a < 3; ++a) {
    const float inv = 1.0f / ray.direction[a];
    float tn = (box.min[a] - ray.origin[a]) * inv;
    float tf = (box.max[a] - ray.origin[a]) * inv;
    if (tn > tf) std::swap(tn, tf);
    // (x > t0) is false for NaN, so a NaN bound leaves t0/t1 unchanged.
    if (tn > t0) t0 = tn;
    if (tf < t1) t1 = tf;
    if (t0 > t1) return false;
  }
  return true;
}

// Rounds a colour channel in [0, 1] to 8 bits, to nearest (ties away from zero);
// NaN maps to 0 so that it never reaches an image.
inline std::uint8_t to_unorm8(float v) {
  if (!(v > 0.0f)) return 0;
  if (v >= 1.0f) return 255;
  return static_cast<std::uint8_t>(v * 255.0f + 0.5f);
}

}  // namespace tsubu
