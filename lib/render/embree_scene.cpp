#include "render/embree_scene.hpp"

#include <chrono>
#include <cstring>
#include <mutex>
#include <string>

#include "tsubu/core/error.hpp"

namespace tsubu::detail {

// Embree reports errors through a callback that may run on any of its build
// threads; the first message is kept and thrown after the call that failed.
struct EmbreeScene::ErrorSink {
  std::mutex mutex;
  RTCError code = RTC_ERROR_NONE;
  std::string message;

  static void callback(void* user, RTCError code, const char* str) {
    auto* sink = static_cast<ErrorSink*>(user);
    std::lock_guard lock(sink->mutex);
    if (sink->code != RTC_ERROR_NONE) return;
    sink->code = code;
    sink->message = str ? str : "";
  }
  void throw_if_failed(const char* what) {
    std::lock_guard lock(mutex);
    if (code == RTC_ERROR_NONE) return;
    const ErrorKind kind =
        code == RTC_ERROR_INVALID_ARGUMENT ? ErrorKind::InvalidArgument : ErrorKind::Unsupported;
    throw Error(kind, std::string("Embree failed in ") + what + " (error " +
                          std::to_string(int(code)) + "): " + message);
  }
};

void EmbreeScene::begin() {
  errors_ = std::make_unique<ErrorSink>();
  // No config string: Embree builds with oneTBB in the caller's task arena, so
  // a Threading limit set around commit() applies to the build too.
  device_ = rtcNewDevice(nullptr);
  if (!device_) {
    throw Error(ErrorKind::Unsupported, "Embree could not create a device (error " +
                                            std::to_string(int(rtcGetDeviceError(nullptr))) + ")");
  }
  rtcSetDeviceErrorFunction(device_, &ErrorSink::callback, errors_.get());
  scene_ = rtcNewScene(device_);
  errors_->throw_if_failed("rtcNewScene");
  rtcSetSceneFlags(scene_,
                   RTCSceneFlags(RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION | RTC_SCENE_FLAG_ROBUST));
  rtcSetSceneBuildQuality(scene_, RTC_BUILD_QUALITY_MEDIUM);
}

void EmbreeScene::commit(RTCGeometry geometry, const Threading& threading) {
  const auto t0 = std::chrono::steady_clock::now();
  rtcSetGeometryBuildQuality(geometry, RTC_BUILD_QUALITY_MEDIUM);
  rtcCommitGeometry(geometry);
  rtcAttachGeometry(scene_, geometry);
  rtcReleaseGeometry(geometry);  // the scene holds it now
  errors_->throw_if_failed("rtcCommitGeometry");
  // One chunk of a parallel loop: the commit runs inside `threading`'s arena.
  parallel_for(1, 1, threading, [&](std::size_t, std::size_t) { rtcCommitScene(scene_); });
  errors_->throw_if_failed("rtcCommitScene");
  build_ms_ =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

EmbreeScene::~EmbreeScene() {
  if (scene_) rtcReleaseScene(scene_);
  if (device_) rtcReleaseDevice(device_);
}

std::shared_ptr<const EmbreeScene> EmbreeScene::triangles(std::span<const glm::vec3> positions,
                                                          std::span<const glm::uvec3> tris,
                                                          const Threading& threading) {
  std::shared_ptr<EmbreeScene> s(new EmbreeScene());
  s->begin();
  s->primitives_ = tris.size();
  RTCGeometry g = rtcNewGeometry(s->device_, RTC_GEOMETRY_TYPE_TRIANGLE);
  s->errors_->throw_if_failed("rtcNewGeometry");
  auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(
      g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), positions.size()));
  auto* idx = static_cast<std::uint32_t*>(rtcSetNewGeometryBuffer(
      g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(std::uint32_t), tris.size()));
  if (!v || !idx) {
    rtcReleaseGeometry(g);
    s->errors_->throw_if_failed("rtcSetNewGeometryBuffer");
    throw Error(ErrorKind::Unsupported, "Embree gave no geometry buffer");
  }
  if (!positions.empty()) std::memcpy(v, positions.data(), positions.size_bytes());
  if (!tris.empty()) std::memcpy(idx, tris.data(), tris.size_bytes());
  s->commit(g, threading);
  return s;
}

std::shared_ptr<const EmbreeScene> EmbreeScene::curves(std::span<const glm::vec4> vertices,
                                                       std::span<const std::uint32_t> first,
                                                       std::span<const std::uint8_t> flags,
                                                       CurveStyle style,
                                                       const Threading& threading) {
  std::shared_ptr<EmbreeScene> s(new EmbreeScene());
  s->begin();
  s->primitives_ = first.size();
  RTCGeometry g =
      rtcNewGeometry(s->device_, style == CurveStyle::Flat ? RTC_GEOMETRY_TYPE_FLAT_LINEAR_CURVE
                                                           : RTC_GEOMETRY_TYPE_ROUND_LINEAR_CURVE);
  s->errors_->throw_if_failed("rtcNewGeometry");
  auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(
      g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT4, 4 * sizeof(float), vertices.size()));
  auto* idx = static_cast<std::uint32_t*>(rtcSetNewGeometryBuffer(
      g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT, sizeof(std::uint32_t), first.size()));
  std::uint8_t* f = nullptr;
  if (style == CurveStyle::Round && flags.size() == first.size())
    f = static_cast<std::uint8_t*>(
        rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_FLAGS, 0, RTC_FORMAT_UCHAR, 1, flags.size()));
  if (!v || !idx) {
    rtcReleaseGeometry(g);
    s->errors_->throw_if_failed("rtcSetNewGeometryBuffer");
    throw Error(ErrorKind::Unsupported, "Embree gave no geometry buffer");
  }
  if (!vertices.empty()) std::memcpy(v, vertices.data(), vertices.size_bytes());
  if (!first.empty()) std::memcpy(idx, first.data(), first.size_bytes());
  if (f && !flags.empty()) std::memcpy(f, flags.data(), flags.size_bytes());
  s->commit(g, threading);
  return s;
}

}  // namespace tsubu::detail
