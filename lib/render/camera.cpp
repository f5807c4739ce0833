#include "tsubu/render/camera.hpp"

#include <cmath>

namespace tsubu {

namespace {
constexpr float kPi = 3.14159265358979323846f;
}

Camera Camera::look_at_bounds(const Bounds& box, glm::vec3 direction, int width, int height,
                              float fov_y_degrees) {
  Camera c;
  c.width = width;
  c.height = height;
  c.fov_y_degrees = fov_y_degrees;
  const float radius = box.empty() ? 1.0f : std::max(0.5f * box.diagonal(), 1e-6f);
  const float dl = glm::length(direction);
  const glm::vec3 dir = dl > 0.0f ? direction / dl : glm::vec3(0.0f, 0.0f, 1.0f);
  const float aspect = height > 0 ? float(width) / float(height) : 1.0f;
  // The half-angle of the narrower side decides how far away the sphere fits.
  float half = 0.5f * fov_y_degrees * kPi / 180.0f;
  if (aspect < 1.0f) half = std::atan(std::tan(half) * aspect);
  const float distance = radius / std::sin(half);
  c.center = box.empty() ? glm::vec3(0.0f) : box.center();
  c.eye = c.center + dir * distance;
  // Keep `up` off the viewing axis.
  c.up = std::abs(dir.y) > 0.99f ? glm::vec3(0.0f, 0.0f, -1.0f) : glm::vec3(0.0f, 1.0f, 0.0f);
  c.ortho_height = 2.0f * radius / std::min(aspect, 1.0f);
  return c;
}

Validation Camera::validate() const {
  if (width <= 0 || height <= 0)
    return invalid_argument("image size must be positive, got " + std::to_string(width) + "x" +
                            std::to_string(height));
  if (width > 32768 || height > 32768)
    return invalid_argument("image size must not exceed 32768 in either axis");
  const glm::vec3 f = center - eye;
  if (!(glm::length(f) > 0.0f)) return invalid_argument("camera eye and center coincide");
  if (!(glm::length(glm::cross(f, up)) > 0.0f))
    return invalid_argument("camera up is parallel to the viewing direction");
  if (projection == Projection::Perspective && !(fov_y_degrees > 0.0f && fov_y_degrees < 180.0f))
    return invalid_argument("field of view must be in (0, 180) degrees");
  if (projection == Projection::Orthographic && !(ortho_height > 0.0f))
    return invalid_argument("orthographic height must be positive");
  return std::nullopt;
}

CameraFrame::CameraFrame(const Camera& c)
    : projection(c.projection), eye(c.eye), width(c.width), height(c.height) {
  forward = glm::normalize(c.center - c.eye);
  right = glm::normalize(glm::cross(forward, c.up));
  up = glm::cross(right, forward);
  const float aspect = float(c.width) / float(c.height);
  half_h = c.projection == Projection::Perspective ? std::tan(0.5f * c.fov_y_degrees * kPi / 180.0f)
                                                   : 0.5f * c.ortho_height;
  half_w = half_h * aspect;
}

Ray CameraFrame::ray(float x, float y) const {
  const float sx = (2.0f * x / float(width) - 1.0f) * half_w;
  const float sy = (1.0f - 2.0f * y / float(height)) * half_h;
  Ray r;
  if (projection == Projection::Perspective) {
    r.origin = eye;
    r.direction = glm::normalize(forward + sx * right + sy * up);
  } else {
    r.origin = eye + sx * right + sy * up;
    r.direction = forward;
  }
  return r;
}

glm::vec3 CameraFrame::project(const glm::vec3& p) const {
  const glm::vec3 d = p - eye;
  const float z = glm::dot(d, forward);
  float sx = glm::dot(d, right), sy = glm::dot(d, up);
  if (projection == Projection::Perspective) {
    if (!(z > 0.0f)) return {0.0f, 0.0f, z};
    sx /= z;
    sy /= z;
  }
  return {(sx / half_w + 1.0f) * 0.5f * float(width), (1.0f - sy / half_h) * 0.5f * float(height),
          z};
}

float CameraFrame::pixel_length_at(float z) const {
  const float h = 2.0f * half_h / float(height);
  return projection == Projection::Perspective ? h * z : h;
}

}  // namespace tsubu
