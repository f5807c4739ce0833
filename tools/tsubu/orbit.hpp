// Mouse navigation for the viewer: the camera orbits its centre.
#pragma once

#include <cmath>

#include "tsubu/render/camera.hpp"

namespace tsubu::cli {

struct Orbit {
  glm::vec3 center{0.0f};
  float distance = 1.0f;
  float yaw = 0.0f, pitch = 0.0f;  // radians, about the camera's initial up and right
  glm::vec3 up{0, 1, 0}, right{1, 0, 0}, back{0, 0, 1};

  static Orbit from_camera(const Camera& c) {
    Orbit o;
    o.center = c.center;
    const glm::vec3 d = c.eye - c.center;
    o.distance = glm::length(d);
    o.back = d / o.distance;
    o.right = glm::normalize(glm::cross(c.up, o.back));
    o.up = glm::cross(o.back, o.right);
    return o;
  }
  void rotate(float dyaw, float dpitch) {
    yaw -= dyaw;
    // Stop short of the poles, where up and the view direction would meet.
    pitch = std::clamp(pitch + dpitch, -1.5f, 1.5f);
  }
  void zoom(float factor) { distance = std::max(distance * factor, 1e-6f); }
  void pan(float dx_px, float dy_px, const Camera& base) {
    const Camera c = camera(base);
    const CameraFrame f(c);
    const float l = f.pixel_length_at(distance);
    center += (-dx_px * f.right + dy_px * f.up) * l;
  }
  Camera camera(const Camera& base) const {
    Camera c = base;
    const glm::vec3 dir = std::cos(pitch) * (std::cos(yaw) * back + std::sin(yaw) * right) +
                          std::sin(pitch) * up;
    c.center = center;
    c.eye = center + distance * dir;
    c.up = up;
    return c;
  }
};

}  // namespace tsubu::cli
