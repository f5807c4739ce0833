// A pinhole or orthographic camera looking at a point, and the image it makes.
//
// Depth convention, shared by every renderer so that fragments compose by depth
// test alone: a fragment's depth is its distance along the camera's view axis,
// z_view = dot(p - eye, forward), in world units. It is positive in front of the
// camera and independent of the pixel.
#pragma once

#include <cstdint>

#include "tsubu/core/error.hpp"
#include "tsubu/core/math.hpp"

namespace tsubu {

enum class Projection : std::uint8_t { Perspective, Orthographic };

struct Camera {
  Projection projection = Projection::Perspective;
  glm::vec3 eye{0.0f, 0.0f, 5.0f};
  glm::vec3 center{0.0f};
  glm::vec3 up{0.0f, 1.0f, 0.0f};
  float fov_y_degrees = 30.0f;  // perspective: vertical field of view
  float ortho_height = 2.0f;    // orthographic: height of the view in world units
  int width = 512;
  int height = 512;

  // Frames a box: looks at its centre from `direction` (towards the camera), far
  // enough for the whole box to fit the field of view.
  static Camera look_at_bounds(const Bounds& box, glm::vec3 direction, int width, int height,
                               float fov_y_degrees = 30.0f);

  Validation validate() const;
};

// The camera's frame, computed once per frame: everything a kernel needs to
// make rays and project points without re-deriving it per pixel.
struct CameraFrame {
  Projection projection = Projection::Perspective;
  glm::vec3 eye{0.0f};
  glm::vec3 forward{0.0f, 0.0f, -1.0f}, right{1.0f, 0.0f, 0.0f}, up{0.0f, 1.0f, 0.0f};
  int width = 0, height = 0;
  // Half the view's extent at distance 1 (perspective) or in world units
  // (orthographic), horizontally and vertically.
  float half_w = 0.0f, half_h = 0.0f;

  explicit CameraFrame(const Camera& c);
  CameraFrame() = default;

  // The ray through image position (x, y) in pixels, (0, 0) the top-left corner
  // of the top-left pixel; a pixel's centre is at (i + 0.5, j + 0.5). The
  // direction is unit length, so t along it is a Euclidean distance.
  Ray ray(float x, float y) const;
  // The view-axis depth of t along a ray from this camera.
  float depth_along(const Ray& r, float t) const {
    return dot(r.origin + t * r.direction - eye, forward);
  }
  // Projects a world point: x, y in pixels (as for ray()), z the view-axis depth.
  // Points at or behind the eye (perspective) get z <= 0: callers cull them.
  glm::vec3 project(const glm::vec3& p) const;
  // The world-space length of one pixel at view depth z (for splat sizes and
  // particle density).
  float pixel_length_at(float z) const;
};

}  // namespace tsubu
