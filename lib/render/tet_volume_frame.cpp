#include "render/tet_volume_frame.hpp"

#include <atomic>
#include <cmath>

namespace tsubu::detail {

#if defined(__SSE2__)
namespace {
std::atomic<bool> g_lanes_avx2_off{false};
}  // namespace

bool tet_lanes_avx2() {
  static const bool cpu = __builtin_cpu_supports("avx2");
  return cpu && !g_lanes_avx2_off.load(std::memory_order_relaxed);
}

void set_tet_lanes_avx2(bool on) {
  g_lanes_avx2_off.store(!on, std::memory_order_relaxed);
}
#endif

std::vector<glm::vec3> cell_gradients(const TetMesh& mesh, const Threading& threading) {
  std::vector<glm::vec3> g(mesh.tets.size(), glm::vec3(0.0f));
  if (!mesh.cell_values.empty()) return g;  // constant per cell
  parallel_for(g.size(), 16384, threading, [&](std::size_t begin, std::size_t end) {
    for (std::size_t c = begin; c < end; ++c) {
      const glm::uvec4 t = mesh.tets[c];
      const glm::vec4 n0 = mesh.nodes[t[0]], n1 = mesh.nodes[t[1]], n2 = mesh.nodes[t[2]],
                      n3 = mesh.nodes[t[3]];
      // The linear field's gradient solves g . e_i = v_i - v_0 for the edges
      // e_i = p_i - p_0: g = sum_i (v_i - v_0) (e_j x e_k) / (e_1 . (e_2 x e_3))
      // (Cramer's rule), in double so that a sliver keeps its direction.
      const glm::dvec3 e1(glm::vec3(n1 - n0)), e2(glm::vec3(n2 - n0)), e3(glm::vec3(n3 - n0));
      const glm::dvec3 c23 = glm::cross(e2, e3), c31 = glm::cross(e3, e1), c12 = glm::cross(e1, e2);
      const double det = glm::dot(e1, c23);
      if (!(std::abs(det) > 0.0)) continue;
      const glm::dvec3 v =
          (double(n1.w - n0.w) * c23 + double(n2.w - n0.w) * c31 + double(n3.w - n0.w) * c12) / det;
      if (std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z)) g[c] = glm::vec3(v);
    }
  });
  return g;
}

std::shared_ptr<const std::vector<glm::vec3>> TetVolumeCache::gradients(
    const std::shared_ptr<const TetMesh>& mesh, const Threading& threading) {
  {
    std::lock_guard lock(mutex_);
    if (gradients_ && gradient_mesh_.lock() == mesh) return gradients_;
  }
  // Built outside the lock: the parallel loop may run other tasks on this
  // thread, which could ask this cache again.
  auto g = std::make_shared<const std::vector<glm::vec3>>(cell_gradients(*mesh, threading));
  std::lock_guard lock(mutex_);
  gradients_ = g;
  gradient_mesh_ = mesh;
  ++gradient_builds_;
  return g;
}

std::size_t TetVolumeCache::gradient_builds() const {
  std::lock_guard lock(mutex_);
  return gradient_builds_;
}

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
  f.value_runs = f.table->value_runs(f.value_min, f.inv_span);
  f.empty = f.mesh->tets.empty();
  if (!f.perspective) {
    const float dl = glm::length(f.inv_linear * f.cam.forward);
    if (dl > 0.0f && std::isfinite(dl)) f.ortho_back = 1.01f * f.mesh->bounds.diagonal() / dl;
  }
  if (params.shading.enabled() && !frame.lights.empty() && !f.empty) {
    f.shaded = true;
    f.shading = params.shading;
    f.lights.assign(frame.lights.begin(), frame.lights.end());
    f.gradients = cache.gradients(f.mesh, frame.threading);
    // Gradients are covectors: mesh -> world by the inverse transpose of the
    // model's linear part (the translation to the mesh origin does not matter).
    f.normal_matrix = glm::transpose(f.inv_linear);
  }
  return f;
}

}  // namespace tsubu::detail
