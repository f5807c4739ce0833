// Per-ray surface kernels on an EmbreeScene (internal): the nearest hit, the
// nearest stochastically accepted hit, and every hit in depth order.
//
// All three run through one intersection filter carried by the query's
// context (RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION), and all three order hits
// by the key (t, primitive id). Embree's traversal order depends on the BVH
// and on which leaf it opens first; with the key, two hits at the same t (two
// coplanar triangles) are decided by primitive id, so the image does not
// depend on traversal order, thread count or tile size.
//
// for_each_surface_layer() is the building block of exact compositing: the
// fused multi-object compositor calls it for "what surfaces lie along this ray
// in [t0, t1)", with colour and opacity per layer.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include <embree3/rtcore.h>

#include "render/surface_material.hpp"
#include "tsubu/core/random.hpp"

namespace tsubu::detail {

// A ray hit in object space: Embree's t (the same t as along the world ray,
// since the object-space ray is the world ray mapped by the inverse model
// matrix), primitive, barycentrics and unnormalised geometric normal.
struct SurfaceHit {
  float t = 0.0f;
  std::uint32_t prim = 0;
  float u = 0.0f, v = 0.0f;
  glm::vec3 ng{0.0f};
};

inline bool key_less(float ta, std::uint32_t pa, float tb, std::uint32_t pb) {
  return ta < tb || (ta == tb && pa < pb);
}

enum class QueryMode : std::uint8_t { Nearest, Stochastic, Collect };

// Hits gathered per traversal when collecting (more hits take more rounds).
inline constexpr int kCollectBatch = 32;

// The intersection context of one query. Embree passes our context pointer
// back to the filter, so the filter reads its state from here; the base must
// be the first member.
struct SurfaceQuery {
  RTCIntersectContext base;
  const SurfaceMaterial* material = nullptr;
  QueryMode mode = QueryMode::Nearest;
  // Nearest / Stochastic, per ray of a packet (lane = the ray's id; a single
  // ray is lane 0): the key of the hit accepted so far, the pixel's random
  // stream and the world direction (for edge enhancement).
  struct Lane {
    float best_t = 0.0f;
    std::uint32_t best_prim = 0;
    RandomStream rng{0, 0, 0, 0};
    glm::vec3 world_dir{0.0f};
  };
  static constexpr int kLanes = 16;
  Lane lanes[kLanes];
  // Collect: keys in (lo, hi) — or [lo, hi) when lo_inclusive — kept sorted,
  // the kCollectBatch nearest.
  float lo_t = 0.0f, hi_t = 0.0f;
  std::uint32_t lo_prim = 0;
  bool lo_inclusive = true;
  bool overflow = false;
  int count = 0;
  SurfaceHit hits[kCollectBatch];
};

inline void surface_filter(const RTCFilterFunctionNArguments* args) {
  auto* q = reinterpret_cast<SurfaceQuery*>(args->context);
  const unsigned n = args->N;
  for (unsigned i = 0; i < n; ++i) {
    if (args->valid[i] == 0) continue;
    // Embree has set tfar to the candidate's distance.
    const float t = RTCRayN_tfar(args->ray, n, i);
    const std::uint32_t prim = RTCHitN_primID(args->hit, n, i);
    if (q->mode == QueryMode::Collect) {
      args->valid[i] = 0;  // never commit: traversal must go on past every hit
      const bool above = q->lo_inclusive ? !(t < q->lo_t) : key_less(q->lo_t, q->lo_prim, t, prim);
      if (!above || !(t < q->hi_t)) continue;
      int k = q->count;
      if (k == kCollectBatch) {
        q->overflow = true;
        const SurfaceHit& last = q->hits[k - 1];
        if (!key_less(t, prim, last.t, last.prim)) continue;
        --k;  // the farthest kept hit makes room
      } else {
        ++q->count;
      }
      while (k > 0 && key_less(t, prim, q->hits[k - 1].t, q->hits[k - 1].prim)) {
        q->hits[k] = q->hits[k - 1];
        --k;
      }
      SurfaceHit& h = q->hits[k];
      h.t = t;
      h.prim = prim;
      h.u = RTCHitN_u(args->hit, n, i);
      h.v = RTCHitN_v(args->hit, n, i);
      h.ng = {RTCHitN_Ng_x(args->hit, n, i), RTCHitN_Ng_y(args->hit, n, i),
              RTCHitN_Ng_z(args->hit, n, i)};
      continue;
    }
    SurfaceQuery::Lane& lane = q->lanes[RTCRayN_id(args->ray, n, i) % SurfaceQuery::kLanes];
    if (!key_less(t, prim, lane.best_t, lane.best_prim)) {
      args->valid[i] = 0;
      continue;
    }
    if (q->mode == QueryMode::Stochastic) {
      const float u = RTCHitN_u(args->hit, n, i), v = RTCHitN_v(args->hit, n, i);
      const glm::vec3 ng{RTCHitN_Ng_x(args->hit, n, i), RTCHitN_Ng_y(args->hit, n, i),
                         RTCHitN_Ng_z(args->hit, n, i)};
      // One number per (seed, pass, pixel, object, primitive): a primitive met
      // twice on one ray (a tube's front and back) gets the same answer; a
      // shared edge or vertex is keyed by its vertex ids (random_key()).
      const float alpha = q->material->alpha(prim, u, v, ng, lane.world_dir);
      std::uint32_t dim = 0;
      const std::uint64_t key = q->material->random_key(prim, u, v, dim);
      if (!(lane.rng.uniform(key, dim) < alpha)) {
        args->valid[i] = 0;
        continue;
      }
    }
    lane.best_t = t;
    lane.best_prim = prim;
  }
}

inline void init_query(SurfaceQuery& q, const SurfaceMaterial& m, QueryMode mode) {
  rtcInitIntersectContext(&q.base);
  q.base.filter = &surface_filter;
  q.material = &m;
  q.mode = mode;
}

inline RTCRayHit make_rayhit(const Ray& r, float t0, float t1) {
  RTCRayHit rh;
  rh.ray.org_x = r.origin.x;
  rh.ray.org_y = r.origin.y;
  rh.ray.org_z = r.origin.z;
  rh.ray.dir_x = r.direction.x;
  rh.ray.dir_y = r.direction.y;
  rh.ray.dir_z = r.direction.z;
  rh.ray.tnear = t0;
  rh.ray.tfar = t1;
  rh.ray.time = 0.0f;
  rh.ray.mask = 0xFFFFFFFFu;
  rh.ray.id = 0;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  return rh;
}

// The nearest hit in [t0, t1] of `obj_ray` (object space); in Stochastic mode
// the nearest hit accepted with probability α (q.lanes[0].rng must be set
// for the pixel and pass). Returns false when there is none.
inline bool nearest_hit(RTCScene scene, SurfaceQuery& q, const Ray& obj_ray, float t0, float t1,
                        SurfaceHit& out) {
  q.lanes[0].best_t = t1;
  q.lanes[0].best_prim = std::numeric_limits<std::uint32_t>::max();
  RTCRayHit rh = make_rayhit(obj_ray, t0, t1);
  rtcIntersect1(scene, &q.base, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return false;
  out.t = rh.ray.tfar;
  out.prim = rh.hit.primID;
  out.u = rh.hit.u;
  out.v = rh.hit.v;
  out.ng = {rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z};
  return true;
}

// Up to 16 rays at once (a 4x4 pixel block): the nearest (accepted) hit of
// each lane with valid[lane] = -1. Each lane's q.lanes[lane] must be set (rng
// for Stochastic). hit_ok[lane] tells whether out[lane] holds a hit.
inline void nearest_hits16(RTCScene scene, SurfaceQuery& q, const int* valid, const Ray* obj_rays,
                           const float* t0, const float* t1, SurfaceHit* out, bool* hit_ok) {
  RTCRayHit16 rh;
  for (int i = 0; i < 16; ++i) {
    const Ray& r = obj_rays[i];
    rh.ray.org_x[i] = r.origin.x;
    rh.ray.org_y[i] = r.origin.y;
    rh.ray.org_z[i] = r.origin.z;
    rh.ray.dir_x[i] = r.direction.x;
    rh.ray.dir_y[i] = r.direction.y;
    rh.ray.dir_z[i] = r.direction.z;
    rh.ray.tnear[i] = t0[i];
    rh.ray.tfar[i] = t1[i];
    rh.ray.time[i] = 0.0f;
    rh.ray.mask[i] = 0xFFFFFFFFu;
    rh.ray.id[i] = unsigned(i);
    rh.ray.flags[i] = 0;
    rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
    rh.hit.primID[i] = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
    q.lanes[i].best_t = t1[i];
    q.lanes[i].best_prim = std::numeric_limits<std::uint32_t>::max();
  }
  // A 4x4 block of primary rays is coherent: the hint measured 18% less CPU
  // on the opaque dragon (447-470 vs 366-415 ms per 10 frames, interleaved).
  q.base.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  rtcIntersect16(valid, scene, &q.base, &rh);
  for (int i = 0; i < 16; ++i) {
    hit_ok[i] = valid[i] != 0 && rh.hit.geomID[i] != RTC_INVALID_GEOMETRY_ID;
    if (!hit_ok[i]) continue;
    out[i].t = rh.ray.tfar[i];
    out[i].prim = rh.hit.primID[i];
    out[i].u = rh.hit.u[i];
    out[i].v = rh.hit.v[i];
    out[i].ng = {rh.hit.Ng_x[i], rh.hit.Ng_y[i], rh.hit.Ng_z[i]};
  }
}

// One layer of surface along a ray, for compositing.
struct SurfaceLayer {
  float t = 0.0f;
  std::uint32_t prim = 0;
  float u = 0.0f, v = 0.0f;  // Embree's barycentrics (for random_key())
  glm::vec3 color{0.0f};     // shaded, not premultiplied
  float alpha = 0.0f;
};

// Calls visit(const SurfaceLayer&) for every surface hit of the world ray
// `world_ray` (unit direction; `obj_ray` is the same ray in object space) with
// t in [t0, t1), nearest first, equal t in primitive id order, each primitive
// once (a round tube's back wall is the same primitive as its front). Stops
// when visit returns false (early ray termination). Hits are gathered
// kCollectBatch at a time by a filter that rejects every hit; a ray with more
// hits traverses again from the last key it composited.
template <class Visit>
void for_each_surface_layer(RTCScene scene, SurfaceQuery& q, const SurfaceShader& shader,
                            const Ray& world_ray, const Ray& obj_ray, float t0, float t1,
                            Visit&& visit) {
  const SurfaceMaterial& m = *q.material;
  q.lo_t = t0;
  q.lo_prim = 0;
  q.lo_inclusive = true;
  q.hi_t = t1;
  // Round curves can report a primitive twice (entry and exit): remember the
  // primitives already composited on this ray (few, since layers terminate).
  std::uint32_t seen[64];
  int seen_count = 0;
  // A ray through an edge or vertex shared by several triangles hits each of
  // them at (nearly) the same t, on their borders: count that surface once.
  float edge_t = -std::numeric_limits<float>::infinity();
  for (;;) {
    q.count = 0;
    q.overflow = false;
    // Start a little before lo so that a hit at exactly lo with a larger
    // primitive id is not culled by Embree's own tnear test; the filter
    // applies the exact key test.
    const float slack = 1e-5f * std::max(1.0f, std::abs(q.lo_t));
    float tnear = q.lo_inclusive ? q.lo_t : q.lo_t - slack;
    tnear = std::max(tnear, t0);
    RTCRayHit rh = make_rayhit(obj_ray, tnear, t1);
    rtcIntersect1(scene, &q.base, &rh);
    for (int k = 0; k < q.count; ++k) {
      const SurfaceHit& h = q.hits[k];
      if (m.curves) {
        bool dup = false;
        for (int s = 0; s < seen_count; ++s) dup = dup || seen[s] == h.prim;
        if (dup) continue;
        if (seen_count < 64) seen[seen_count++] = h.prim;
      }
      if (!m.curves) {
        constexpr float kEdge = 1e-6f;
        const bool on_edge = h.u <= kEdge || h.v <= kEdge || 1.0f - h.u - h.v <= kEdge;
        if (on_edge && std::abs(h.t - edge_t) <= 1e-6f * std::max(1.0f, std::abs(h.t))) continue;
        if (on_edge) edge_t = h.t;
      }
      SurfaceLayer layer;
      layer.t = h.t;
      layer.prim = h.prim;
      layer.u = h.u;
      layer.v = h.v;
      layer.alpha = m.alpha(h.prim, h.u, h.v, h.ng, world_ray.direction);
      if (!(layer.alpha > 0.0f)) continue;
      const glm::vec3 p = world_ray.origin + h.t * world_ray.direction;
      layer.color = shader.color(m, h.prim, h.u, h.v, h.ng, p, world_ray.direction);
      if (!visit(layer)) return;
    }
    if (!q.overflow) return;
    const SurfaceHit& last = q.hits[kCollectBatch - 1];
    q.lo_t = last.t;
    q.lo_prim = last.prim;
    q.lo_inclusive = false;
  }
}

}  // namespace tsubu::detail
