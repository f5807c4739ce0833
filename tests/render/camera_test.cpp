#include "tsubu/render/camera.hpp"

#include <gtest/gtest.h>

namespace tsubu {
namespace {

Camera test_camera(Projection p) {
  Camera c;
  c.projection = p;
  c.eye = {1.0f, 2.0f, 8.0f};
  c.center = {0.0f, 0.5f, 0.0f};
  c.width = 320;
  c.height = 200;
  return c;
}

TEST(Camera, ProjectInvertsRay) {
  for (Projection p : {Projection::Perspective, Projection::Orthographic}) {
    const CameraFrame f(test_camera(p));
    for (float x : {0.5f, 100.25f, 319.5f})
      for (float y : {0.5f, 50.0f, 199.5f}) {
        const Ray r = f.ray(x, y);
        const glm::vec3 s = f.project(r.origin + 3.7f * r.direction);
        EXPECT_NEAR(s.x, x, 1e-3f);
        EXPECT_NEAR(s.y, y, 1e-3f);
        EXPECT_NEAR(s.z, f.depth_along(r, 3.7f), 1e-4f);
      }
  }
}

TEST(Camera, CentreRayLooksAtCentre) {
  const Camera c = test_camera(Projection::Perspective);
  const CameraFrame f(c);
  const Ray r = f.ray(160.0f, 100.0f);
  EXPECT_NEAR(glm::length(glm::cross(r.direction, glm::normalize(c.center - c.eye))), 0.0f, 1e-6f);
  // Depth along the view axis equals distance for the central ray.
  EXPECT_NEAR(f.depth_along(r, 2.0f), 2.0f, 1e-5f);
}

TEST(Camera, LookAtBoundsFitsTheBox) {
  Bounds b;
  b.extend(glm::vec3(-1.0f));
  b.extend(glm::vec3(1.0f, 3.0f, 1.0f));
  const Camera c = Camera::look_at_bounds(b, {0, 0, 1}, 256, 128);
  const CameraFrame f(c);
  for (int i = 0; i < 8; ++i) {
    const glm::vec3 corner((i & 1) ? b.max.x : b.min.x, (i & 2) ? b.max.y : b.min.y,
                           (i & 4) ? b.max.z : b.min.z);
    const glm::vec3 s = f.project(corner);
    EXPECT_GE(s.x, 0.0f);
    EXPECT_LE(s.x, 256.0f);
    EXPECT_GE(s.y, 0.0f);
    EXPECT_LE(s.y, 128.0f);
    EXPECT_GT(s.z, 0.0f);
  }
}

TEST(Camera, ValidateRejectsDegenerateSettings) {
  Camera c;
  c.width = 0;
  EXPECT_TRUE(c.validate().has_value());
  c = Camera();
  c.center = c.eye;
  EXPECT_TRUE(c.validate().has_value());
  c = Camera();
  c.up = c.center - c.eye;
  EXPECT_TRUE(c.validate().has_value());
  c = Camera();
  c.fov_y_degrees = 180.0f;
  EXPECT_TRUE(c.validate().has_value());
  EXPECT_FALSE(Camera().validate().has_value());
}

TEST(Camera, PixelLengthGrowsWithDepth) {
  const CameraFrame f(test_camera(Projection::Perspective));
  EXPECT_NEAR(f.pixel_length_at(2.0f), 2.0f * f.pixel_length_at(1.0f), 1e-7f);
  const CameraFrame o(test_camera(Projection::Orthographic));
  EXPECT_EQ(o.pixel_length_at(1.0f), o.pixel_length_at(5.0f));
}

}  // namespace
}  // namespace tsubu
