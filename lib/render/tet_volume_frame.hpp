// What both tetrahedra renderers set up per frame (internal): the prepared
// mesh (cached across frames), the pre-integration table (cached per unit
// distance and reference length), the camera's rays in mesh space, the cells
// holding the eye when a perspective camera is inside the mesh, and, only
// when shading is asked and a light exists, the per-cell gradients.
//
// An orthographic camera's rays start on the view plane, a different point
// per pixel. Where that point lies inside the mesh's bounds, the ray is walked
// from behind the mesh (its origin moved back by the bounds' diagonal) and
// the segments before the view plane are cut off: a point location by the
// walk itself, with the same crack-free exit rule, at the cost of the steps
// behind the plane.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>

#include "render/lane_mask8.hpp"
#include "render/pre_integration.hpp"
#include "render/tet_mesh_cache.hpp"
#include "render/tet_packet.hpp"
#include "render/tet_walk.hpp"
#include "tsubu/render/renderer.hpp"
#include "tsubu/render/tetrahedra_renderer.hpp"

namespace tsubu::detail {

// The gradient of the linear field in each tetrahedron (constant per cell),
// in mesh space; zero for cell data and for flat cells.
std::vector<glm::vec3> cell_gradients(const TetMesh& mesh, const Threading& threading);

class TetVolumeCache {
 public:
  TetMeshCache meshes;
  std::shared_ptr<const PreIntegration> table(const TransferFunction& tf, float unit_distance,
                                              float reference_length);
  // The per-cell gradients of `mesh`, built on first use and kept for the
  // most recent mesh.
  std::shared_ptr<const std::vector<glm::vec3>> gradients(
      const std::shared_ptr<const TetMesh>& mesh, const Threading& threading);
  std::size_t gradient_builds() const;  // how many times gradients were built (for tests)

 private:
  mutable std::mutex mutex_;
  std::map<std::pair<float, float>, std::shared_ptr<const PreIntegration>> tables_;
  std::weak_ptr<const TetMesh> gradient_mesh_;
  std::shared_ptr<const std::vector<glm::vec3>> gradients_;
  std::size_t gradient_builds_ = 0;
};

// One pixel of a tile walked in a lane (walk_rays_in_lanes): its rays and
// where its walk starts (TetVolumeFrame::start_lane); the sweeps over the
// lanes' segments are the consumer's (TetZeroRunLanes).
struct TetLanePixel {
  Ray world;
  glm::vec3 o{0.0f}, d{0.0f};  // mesh space
  float back = 0.0f;           // see TetVolumeFrame::ray_start
  bool moved = false;
  int x = 0, y = 0;
};

// The walk in lanes' zero-run batch (walk_rays_in_lanes' on_segment.lanes)
// for a consumer whose segments' effect is nothing where their mean
// extinction is 0: each lane's sweep over raw values (SweepLanes) and the
// bounds its segments must lie in to be taken whole.
struct TetZeroRunLanes {
  static constexpr int kLanes = PreIntegration::SweepLanes::kLanes;
  PreIntegration::SweepLanes sweeps;
  alignas(32) float t_min[kLanes] = {}, t_max[kLanes] = {};
  alignas(32) std::int32_t plain[kLanes] = {};  // all bits: a segment goes to the sweep as it comes
  // A new ray in lane l, walked over [t_min, t_max]; plain: its segments
  // reach the sweep unchanged (a ray not moved back, a mesh with node values).
  void begin(int l, float t0, float t1, bool plain_ray) {
    sweeps.reset(l);
    t_min[l] = t0, t_max[l] = t1;
    plain[l] = plain_ray ? -1 : 0;
  }
#if defined(__SSE2__)
  // Of lanes first .. first + 3 (bits of mask), those whose segments lie in
  // the zero run of their sweep, taken (as bits): a segment the consumer
  // would take whole (within [t_min, t_max], t1 > t0, a plain lane) and
  // find empty.
  int take(int first, int mask, const float* t0, const float* t1, const float* v0,
           const float* v1) {
    const __m128 a = _mm_loadu_ps(t0), b = _mm_loadu_ps(t1);
    const __m128i bits = _mm_setr_epi32(1, 2, 4, 8);
    const __m128i in_mask = _mm_cmpeq_epi32(_mm_and_si128(_mm_set1_epi32(mask), bits), bits);
    const __m128 whole =
        _mm_and_ps(_mm_and_ps(_mm_cmpgt_ps(b, a), _mm_cmpge_ps(a, _mm_load_ps(t_min + first))),
                   _mm_and_ps(_mm_cmple_ps(b, _mm_load_ps(t_max + first)),
                              _mm_load_ps(reinterpret_cast<const float*>(plain + first))));
    return sweeps.take_zero_runs(first, _mm_and_si128(in_mask, _mm_castps_si128(whole)),
                                 _mm_loadu_ps(v0), _mm_loadu_ps(v1));
  }
#endif
#if defined(__x86_64__)
  // The same for all eight lanes in one call (the eight-lane walk's batch,
  // AVX2 only): take on lanes 0-3 and on lanes 4-7, lane l at bit l of mask
  // and of the result (two SSE halves cost ~87 instructions a packet step).
  __attribute__((target("avx2"))) int take8(int mask, const float* t0, const float* t1,
                                            const float* v0, const float* v1) {
    return sweeps.take_zero_runs8(whole8(mask, t0, t1), _mm256_loadu_ps(v0), _mm256_loadu_ps(v1));
  }
  // take8, and in `whole` the lanes whose segment the consumer would take
  // whole (the lanes taken among them).
  __attribute__((target("avx2"))) int take8(int mask, const float* t0, const float* t1,
                                            const float* v0, const float* v1, int& whole) {
    const __m256i w = whole8(mask, t0, t1);
    whole = _mm256_movemask_ps(_mm256_castsi256_ps(w));
    return sweeps.take_zero_runs8(w, _mm256_loadu_ps(v0), _mm256_loadu_ps(v1));
  }
  // take8, and the whole segments it leaves (in AVX2 lanes, where
  // fma_exp(): SweepLanes::segments8): all whole segments are taken (as
  // bits); `drawn` gets those with opacity > 0, c[l] their premultiplied
  // colour and opacity, as SweepLanes::segment with FmaExp.
  __attribute__((target("avx2,fma"))) int take_segments8(int mask, const float* t0, const float* t1,
                                                         const float* v0, const float* v1,
                                                         glm::vec4* c, int& drawn) {
    const __m256i whole = whole8(mask, t0, t1);
    const int empty = sweeps.take_zero_runs8(whole, _mm256_loadu_ps(v0), _mm256_loadu_ps(v1));
    const int rest = _mm256_movemask_ps(_mm256_castsi256_ps(whole)) & ~empty;
    drawn = rest != 0 ? sweeps.segments8(rest, t0, t1, v0, v1, c) : 0;
    return empty | rest;
  }

 private:
  // Of the lanes in mask, those whose segment the consumer would take whole
  // (within [t_min, t_max], t1 > t0, a plain lane), as a lane mask.
  [[gnu::always_inline]] __attribute__((target("avx2"))) __m256i whole8(int mask, const float* t0,
                                                                        const float* t1) const {
    const __m256 a = _mm256_loadu_ps(t0), b = _mm256_loadu_ps(t1);
    const __m256i in_mask = lane_mask8(mask);
    const __m256 whole =
        _mm256_and_ps(_mm256_and_ps(_mm256_cmp_ps(b, a, _CMP_GT_OQ),
                                    _mm256_cmp_ps(a, _mm256_load_ps(t_min), _CMP_GE_OQ)),
                      _mm256_and_ps(_mm256_cmp_ps(b, _mm256_load_ps(t_max), _CMP_LE_OQ),
                                    _mm256_load_ps(reinterpret_cast<const float*>(plain))));
    return _mm256_and_si256(in_mask, _mm256_castps_si256(whole));
  }
#endif
};

// The walk's optional zero-run batch hooks (on_segment.lanes and .lanes8, see
// walk_rays_in_lanes) for a segment consumer that keeps its TetZeroRunLanes
// as `runs`: a base of the consumer, which names itself (struct Segments :
// TetZeroRunBatch<Segments>).
template <class Consumer>
struct TetZeroRunBatch {
#if defined(__SSE2__)
  int lanes(int first, int mask, const float* t0, const float* t1, const float* v0,
            const float* v1) {
    return static_cast<Consumer*>(this)->runs.take(first, mask, t0, t1, v0, v1);
  }
#endif
#if defined(__x86_64__)
  int lanes8(int mask, const float* t0, const float* t1, const float* v0, const float* v1) {
    return static_cast<Consumer*>(this)->runs.take8(mask, t0, t1, v0, v1);
  }
#endif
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
  PreIntegration::ValueRuns value_runs;  // the table's zero runs in raw values (normalize's)
  bool empty = false;
  // Orthographic: the parameter distance a ray starting inside the bounds is
  // moved back by (the bounds' diagonal over |d|; d is the same for every pixel).
  float ortho_back = 0.0f;
  // Shading: only when the renderer's model is set and the frame has a light;
  // then the per-cell gradients (else null) and the normal matrix mesh -> world.
  bool shaded = false;
  Shading shading;
  std::vector<Light> lights;
  std::shared_ptr<const std::vector<glm::vec3>> gradients;
  glm::mat3 normal_matrix{1.0f};

  float normalize(float v) const { return (v - value_min) * inv_span; }

  // A colour (not premultiplied) shaded at world point p of `cell`, seen
  // along the unit world direction v; unchanged where the gradient is zero.
  glm::vec3 shade_cell(const glm::vec3& color, std::uint32_t cell, const glm::vec3& p,
                       const glm::vec3& v) const {
    const glm::vec3 n = normal_matrix * -(*gradients)[cell];
    const float nl = glm::length(n);
    if (!(nl > 0.0f) || !std::isfinite(nl)) return color;
    return shade(shading, color, n / nl, p, v, lights.data(), lights.size());
  }

  // Walks the ray of one pixel (from pixel_ray) over [0, t_max]: the
  // segments in world t, front to back, as TetWalker::walk. A perspective ray
  // starts in the eye's cells; an orthographic ray whose origin lies inside
  // the mesh's bounds starts behind the mesh and is cut at the view plane.
  // hint: the entry face of the caller's previous pixel (see EntryHint).
  template <class OnSegment>
  void walk_pixel(const glm::vec3& o, const glm::vec3& d, float t_max, OnSegment&& on_segment,
                  WalkCounters* counters = nullptr, EntryHint* hint = nullptr) const {
    TetRayStart r;
    float back = 0.0f;
    if (!ray_start(o, d, t_max, r, back)) {
      TetWalker(*mesh, r.o, r.d).walk(r.t_min, r.t_max, r.start_cells, on_segment, counters, hint);
      return;
    }
    TetWalker(*mesh, r.o, r.d)
        .walk(
            r.t_min, r.t_max, r.start_cells,
            [&](const TetSegment& s) {
              TetSegment c = s;
              return !from_back(back, c) || on_segment(c);
            },
            counters, hint);
  }
  // Where walk_pixel's walk of the ray (o, d) over [0, t_max] starts (for
  // walk_rays_in_lanes); true when the origin was moved back by `back`, and
  // then the walk's segments go through from_back.
  bool ray_start(const glm::vec3& o, const glm::vec3& d, float t_max, TetRayStart& r,
                 float& back) const {
    r.d = d;
    r.t_min = 0.0f;
    if (perspective || !inside_bounds(o)) {
      r.o = o, r.t_max = t_max, r.start_cells = start_cells();
      return false;
    }
    back = ortho_back;
    r.o = o - back * d, r.t_max = t_max + back, r.start_cells = {};
    return true;
  }
  // Pixel i of the tile (row by row) in lane pixel p: its rays.
  void start_lane(const Tile& tile, int i, TetLanePixel& p) const {
    const int width = tile.x1 - tile.x0;
    p.x = tile.x0 + i % width, p.y = tile.y0 + i / width;
    pixel_ray(p.x, p.y, p.world, p.o, p.d);
  }
  // A segment of lane pixel p's walk in the ray's own t; false when it is to
  // be skipped (before an orthographic ray's origin).
  static bool lane_segment(const TetLanePixel& p, TetSegment& s) {
    return !p.moved || from_back(p.back, s);
  }
  // A segment of a walk started `back` behind the ray's origin, in the ray's
  // own t; false when nothing of it lies beyond the origin.
  static bool from_back(float back, TetSegment& c) {
    if (c.t1 <= back) return false;
    if (c.t0 < back) {  // t1 > back > t0: no division by 0
      c.v0 += (c.v1 - c.v0) * ((back - c.t0) / (c.t1 - c.t0));
      c.t0 = back;
    }
    c.t0 -= back, c.t1 -= back;
    return c.t1 > c.t0;
  }
  bool inside_bounds(const glm::vec3& p) const {
    const Bounds& b = mesh->bounds;
    const glm::vec3 pad(1e-6f * std::max(b.diagonal(), 1e-30f));
    return !b.empty() && glm::all(glm::greaterThanEqual(p, b.min - pad)) &&
           glm::all(glm::lessThanEqual(p, b.max + pad));
  }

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
