// tsubu's one door to Embree (internal: Embree never appears in include/tsubu).
//
// An EmbreeScene owns an RTCDevice and one committed RTCScene holding a single
// geometry: a triangle mesh, or linear curves (flat ribbons or round tubes).
// It is built once per object and read concurrently by every tile of every
// pass of every frame that uses it: Embree's rtcIntersect* are thread-safe on a
// committed scene. Errors reported by Embree become tsubu::Error.
//
// Scenes are created with RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION so that each
// query can carry its own intersection filter (surface_hits.hpp), and with
// RTC_SCENE_FLAG_ROBUST so that a ray through a shared edge or vertex never
// slips between two triangles. Build quality is MEDIUM: no spatial splits, so
// each primitive sits in exactly one leaf and a filter sees a primitive once
// per ray (HIGH may report one primitive several times).
#pragma once

#include <cstdint>
#include <memory>
#include <span>

#include <embree3/rtcore.h>

#include "tsubu/core/math.hpp"
#include "tsubu/core/parallel.hpp"

namespace tsubu::detail {

enum class CurveStyle : std::uint8_t { Flat, Round };

class EmbreeScene {
 public:
  // A triangle mesh; vertex and index data are copied into Embree's own
  // buffers (a shared vertex buffer would need 16-byte readable padding past
  // its last vertex, which a std::vector does not promise).
  static std::shared_ptr<const EmbreeScene> triangles(std::span<const glm::vec3> positions,
                                                      std::span<const glm::uvec3> triangles,
                                                      const Threading& threading);
  // Linear curve segments: vertex i is (x, y, z, radius); segment s joins
  // vertices first[s] and first[s] + 1. `flags` (round curves only, may be
  // empty) holds RTC_CURVE_FLAG_NEIGHBOR_LEFT/RIGHT per segment so that a
  // joint between two segments of one line is one surface, not two caps.
  static std::shared_ptr<const EmbreeScene> curves(std::span<const glm::vec4> vertices,
                                                   std::span<const std::uint32_t> first,
                                                   std::span<const std::uint8_t> flags,
                                                   CurveStyle style, const Threading& threading);

  ~EmbreeScene();
  EmbreeScene(const EmbreeScene&) = delete;
  EmbreeScene& operator=(const EmbreeScene&) = delete;

  RTCScene handle() const { return scene_; }
  std::size_t primitive_count() const { return primitives_; }
  double build_ms() const { return build_ms_; }

 private:
  EmbreeScene() = default;
  void begin();
  void commit(RTCGeometry geometry, const Threading& threading);

  RTCDevice device_ = nullptr;
  RTCScene scene_ = nullptr;
  std::size_t primitives_ = 0;
  double build_ms_ = 0.0;
  struct ErrorSink;
  std::unique_ptr<ErrorSink> errors_;
};

}  // namespace tsubu::detail
