// The VTK peer's structured-volume scene (bench/peers/vtk_volume.py), shared by
// the volume benchmark (volume_bench.cpp) and the image-error study
// (volume_error_bench.cpp): Marschner-Lobb 256³ float, 512x512, the peer's
// transfer function, the oblique view (1, -1.6, 0.9) with +z up at VTK's 30°
// view angle framing the bounding sphere; frame f is that view turned f * 36°
// about +z through the centre (VTK's Azimuth(36) per frame). Shaded: Blinn-Phong
// 0.3/0.7/0.2, shininess 20, one directional light at the eye (the peer sets
// SpecularPower 20 and a headlight of ambient colour 1 to match).
#pragma once

#include <memory>

#include "tsubu/filter/analytic_volumes.hpp"
#include "tsubu/render/ray_casting_renderer.hpp"
#include "tsubu/scene/stochastic_rendering_compositor.hpp"

namespace tsubu::bench {

inline constexpr int kVolumeImageSize = 512;
inline constexpr float kVolumeAzimuthDeg = 36.0f;

inline const StructuredVolumeObject& ml256() {
  static const StructuredVolumeObject v = marschner_lobb(256);
  return v;
}
inline std::shared_ptr<const Object> ml256_object() {
  static const auto o = make_object(ml256());
  return o;
}

// vtk_common.volume_property(): a faint shell at mid value, a dense top.
inline TransferFunction peer_tf() {
  return TransferFunction(
      {{0.0f, {0.0f, 0.0f, 0.6f}}, {0.5f, {0.1f, 0.9f, 0.2f}}, {1.0f, {1.0f, 0.1f, 0.0f}}},
      {{0.0f, 0.0f}, {0.4f, 0.0f}, {0.5f, 0.08f}, {0.6f, 0.0f}, {0.8f, 0.0f}, {1.0f, 0.5f}});
}

// The camera of frame f: the oblique start view turned f * 36° about +z.
inline Camera frame_camera(const Bounds& box, int f) {
  Camera c = Camera::look_at_bounds(box, {1.0f, -1.6f, 0.9f}, kVolumeImageSize, kVolumeImageSize,
                                    30.0f);
  c.up = {0, 0, 1};
  const glm::mat4 rot = glm::rotate(glm::mat4(1.0f), glm::radians(kVolumeAzimuthDeg * float(f)),
                                    glm::vec3(0, 0, 1));
  c.eye = c.center + glm::vec3(rot * glm::vec4(c.eye - c.center, 0.0f));
  return c;
}

inline Scene make_volume_scene(std::shared_ptr<const Object> obj,
                               std::shared_ptr<const Renderer> r) {
  Scene s;
  s.add(std::move(obj), std::move(r));
  s.background = {0.1f, 0.1f, 0.15f, 1.0f};
  s.lights.push_back(Light{});  // a headlight, set per frame
  return s;
}

inline void set_frame(Scene& s, int f) {
  s.camera = frame_camera(s.bounds(), f);
  s.lights[0].direction = glm::normalize(s.camera.center - s.camera.eye);
}

inline VolumeRenderParams ml_params(bool shaded, float step) {
  VolumeRenderParams p;
  p.transfer_function = peer_tf();
  p.step_voxels = step;
  if (shaded) {
    p.shading.model = ShadingModel::BlinnPhong;
    p.shading.ambient = 0.3f;
    p.shading.diffuse = 0.7f;
    p.shading.specular = 0.2f;
    p.shading.shininess = 20.0f;
  }
  return p;
}

}  // namespace tsubu::bench
