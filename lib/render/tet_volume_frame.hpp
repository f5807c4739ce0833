// What both tetrahedra renderers set up per frame (internal): the prepared
// mesh (cached across frames), the pre-integration table (cached per unit
// distance and reference length), the camera's rays in mesh space, and the
// cell holding the eye when the camera is inside the mesh.
#pragma once

#include <map>
#include <memory>
#include <mutex>

#include "render/pre_integration.hpp"
#include "render/tet_mesh_cache.hpp"
#include "render/tet_walk.hpp"
#include "tsubu/render/renderer.hpp"
#include "tsubu/render/tetrahedra_renderer.hpp"

namespace tsubu::detail {

class TetVolumeCache {
 public:
  TetMeshCache meshes;
  std::shared_ptr<const PreIntegration> table(const TransferFunction& tf, float unit_distance,
                                              float reference_length);

 private:
  std::mutex mutex_;
  std::map<std::pair<float, float>, std::shared_ptr<const PreIntegration>> tables_;
};

struct TetVolumeFrame {
  std::shared_ptr<const TetMesh> mesh;
  std::shared_ptr<const PreIntegration> table;
  const TransferFunction* tf = nullptr;
  CameraFrame cam;
  glm::dmat4 inv_model{1.0};  // world to mesh space (object space minus the mesh origin)
  glm::mat3 inv_linear{1.0f};
  bool perspective = true;
  glm::vec3 eye_mesh{0.0f};
  std::vector<std::uint32_t> eye_cells;  // the cells holding the eye, if any
  std::span<const std::uint32_t> start_cells() const {
    return perspective ? std::span<const std::uint32_t>(eye_cells)
                       : std::span<const std::uint32_t>();
  }
  float value_min = 0.0f, inv_span = 0.0f;
  bool empty = false;

  float normalize(float v) const { return (v - value_min) * inv_span; }

  // The world ray of pixel (x, y), its mesh-space origin and direction (t is
  // shared: world distance along the unit world direction).
  void pixel_ray(int x, int y, Ray& world, glm::vec3& o, glm::vec3& d) const {
    world = cam.ray(float(x) + 0.5f, float(y) + 0.5f);
    d = inv_linear * world.direction;
    o = perspective ? eye_mesh
                    : glm::vec3(glm::dvec3(inv_model * glm::dvec4(glm::dvec3(world.origin), 1.0)));
  }
  // View-axis depth of t along a world ray: computed as offset + t cos, not
  // from a difference of far-away points.
  float depth(const Ray& world, float t) const {
    return glm::dot(world.origin - cam.eye, cam.forward) +
           t * glm::dot(world.direction, cam.forward);
  }
};

TetVolumeFrame make_tet_volume_frame(const Object& object, const FrameContext& frame,
                                     const TetrahedraParams& params, TetVolumeCache& cache,
                                     const char* renderer_name);

}  // namespace tsubu::detail
