#include "render/tet_volume_frame.hpp"

#include <cmath>

namespace tsubu::detail {

std::shared_ptr<const PreIntegration> TetVolumeCache::table(const TransferFunction& tf,
                                                            float unit_distance,
                                                            float reference_length) {
  std::lock_guard lock(mutex_);
  const auto key = std::make_pair(unit_distance, reference_length);
  auto it = tables_.find(key);
  if (it != tables_.end()) return it->second;
  if (tables_.size() >= 8) tables_.clear();  // a bound, not a policy: tables rebuild in ~10 ms
  auto t = std::make_shared<const PreIntegration>(tf, unit_distance, reference_length);
  tables_.emplace(key, t);
  return t;
}

TetVolumeFrame make_tet_volume_frame(const Object& object, const FrameContext& frame,
                                     const TetrahedraParams& params, TetVolumeCache& cache,
                                     const char* renderer_name) {
  const auto* volume = std::get_if<UnstructuredVolumeObject>(&object);
  if (!volume)
    throw Error(ErrorKind::InvalidArgument, std::string(renderer_name) +
                                                " draws an UnstructuredVolumeObject, not a " +
                                                std::string(type_name(object)));
  if (volume->values.empty() && volume->cell_values.empty())
    throw invalid_argument(std::string(renderer_name) + " needs node values or cell values");
  if (auto e = params.transfer_function.validate()) throw *e;
  if (!(params.opacity_unit_distance >= 0.0f) || !std::isfinite(params.opacity_unit_distance))
    throw invalid_argument("opacity unit distance must be 0 (automatic) or positive");
  TetVolumeFrame f;
  f.mesh = cache.meshes.get(*volume, TetMeshOptions{params.morton_order});
  f.tf = &params.transfer_function;
  f.cam = *frame.camera;
  f.perspective = f.cam.projection == Projection::Perspective;
  const glm::dmat4 model(frame.model);
  const glm::dmat4 to_mesh = glm::translate(glm::dmat4(1.0), -f.mesh->origin);
  f.inv_model = to_mesh * glm::inverse(model);
  f.inv_linear = glm::mat3(glm::inverse(glm::dmat3(model)));
  f.eye_mesh = glm::vec3(f.inv_model * glm::dvec4(glm::dvec3(f.cam.eye), 1.0));
  if (f.perspective) {
    Bounds b = f.mesh->bounds;
    const glm::vec3 pad(1e-6f * std::max(b.diagonal(), 1e-30f));
    if (!b.empty() && glm::all(glm::greaterThanEqual(f.eye_mesh, b.min - pad)) &&
        glm::all(glm::lessThanEqual(f.eye_mesh, b.max + pad)))
      f.eye_cells = f.mesh->locate_all(f.eye_mesh);
  }
  // World lengths: model scale times the mesh's typical edge.
  const double scale = std::cbrt(std::abs(glm::determinant(glm::dmat3(model))));
  const Bounds world = volume->bounds().transformed(frame.model);
  const glm::vec3 ext = world.extent();
  float unit = params.opacity_unit_distance;
  if (unit == 0.0f) unit = std::max({ext.x, ext.y, ext.z, 1e-30f}) / 255.0f;
  const float reference = float(0.5 * f.mesh->mean_edge_length * scale);
  f.table = cache.table(params.transfer_function, unit, reference);
  double lo = f.mesh->value_min, hi = f.mesh->value_max;
  if (params.transfer_function.has_range()) {
    lo = params.transfer_function.min_value(), hi = params.transfer_function.max_value();
  } else if (volume->veclen == 1) {
    const ValueRange r = volume->range();
    lo = r.min, hi = r.max;
  }
  f.value_min = float(lo);
  f.inv_span = hi > lo ? float(1.0 / (hi - lo)) : 0.0f;
  f.empty = f.mesh->tets.empty();
  return f;
}

}  // namespace tsubu::detail
