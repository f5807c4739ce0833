// The per-ray kernel of the structured-volume renderers: march one ray interval
// through a grid, and either composite it exactly (emission-absorption, front
// to back) or pick the first stochastically accepted sample. Internal to the
// library; kept out of the renderers so that an exact multi-object compositor
// can integrate a volume over any [s0, s1] of a ray it walks.
//
// Sampling. The interval [s0, s1] (object-space distances along the ray) is cut
// into steps of Δs; sample k sits at the middle of step k, s0 + (k + ½)Δs
// (midpoint rule), and the last, partial step of length rΔs (0 < r < 1) gets a
// sample at its middle with opacity 1 - (1 - α)^(rΔs/Δt₀), so a homogeneous interval
// has the exact transmittance for any step. A sample's index k is its random key.
//
// Empty space: when the sample falls in a transparent macro-cell, the march
// jumps to the first sample past the far face of the transparent cube of
// bricks about it (its Chebyshev radius, MacroCells). Samples are computed
// from k alone (never by accumulating positions), so skipping visits exactly the
// samples it would otherwise have visited with non-zero opacity.
//
// NaN: a sample whose interpolated value is NaN (it reads a NaN node) is
// transparent. Values beyond the range (±inf included) clamp to its ends.
#pragma once

#include <cmath>
#include <cstdint>
#include <type_traits>

#include "render/macro_cells.hpp"
#include "render/node_gradients.hpp"
#include "render/volume_classifier.hpp"
#include "render/volume_sampler.hpp"
#include "tsubu/core/math.hpp"
#include "tsubu/core/random.hpp"
#include "tsubu/render/camera.hpp"
#include "tsubu/render/light.hpp"

namespace tsubu::detail {

// A grid ready to be marched: everything here is read-only during rendering.
template <class T, class Map>
struct VolumeView {
  GridSampler<T> grid;
  Map map;
  const VolumeClassifier* cls = nullptr;
  const MacroCells* cells = nullptr;    // null: no empty-space skipping
  const std::uint8_t* empty = nullptr;  // per brick, with `cells`
  float ds = 1.0f;                      // step in object units
  // Shading (read only by the Shaded instantiations).
  const Shading* shading = nullptr;
  const Light* lights = nullptr;
  std::size_t light_count = 0;
  glm::mat4 model{1.0f};          // object to world
  glm::mat3 normal_matrix{1.0f};  // inverse transpose of the model's linear part
  // VolumeGradient::NodeDifferences: the cached node gradients; null: the
  // central differences of the field at the sample (cell_gradient).
  const NodeGradients* node_gradients = nullptr;
  // VolumeLayout::Bricked (MarchBricks): the copy the exact, unshaded SIMD
  // march fetches its cells from (`grid` holds the same values strided, for
  // everything else); null: the march reads `grid`.
  const float* bricks = nullptr;
  glm::ivec3 brick_count{0};
};

// One ray interval in object space.
struct VolumeRay {
  glm::vec3 origin{0.0f}, direction{0.0f, 0.0f, 1.0f};  // direction: unit length
  float s0 = 0.0f, s1 = 0.0f;                           // the interval, object distances
  glm::vec3 view_dir{0.0f, 0.0f, -1.0f};                // world, unit: for shading
};

struct VolumeSample {
  std::int64_t index;  // k: the sample's number along the interval
  float s;             // object distance
  float alpha;         // corrected opacity, > 0
  glm::vec3 p;         // index-space position
  GridCell cell;
  VolumeClassifier::Lookup look;
};

// Whether the sample at distance s of a uniform grid's ray lies in the node
// box [lo, hi], at GridSampler::locate's clamp to [0, grid_hi]: its cell then
// reads only nodes of the box (or the one past it with weight 0, which
// leaves the value, or makes it NaN: transparent).
inline bool sample_within(const UniformMap::Ray& r, float s, const glm::ivec3& lo,
                          const glm::ivec3& hi, const glm::vec3& grid_hi) {
  const glm::vec3 p = r.index_at(s);
  for (int a = 0; a < 3; ++a) {
    const float x = std::min(std::max(p[a], 0.0f), grid_hi[a]);
    if (x < float(lo[a]) || x > float(hi[a])) return false;
  }
  return true;
}
// The same for a rectilinear grid's ray, in object space: the position
// clamped to the grid as index_at and locate clamp it, node lo at c[lo] and
// hi at c[hi] (the index is monotone in the position).
inline bool sample_within(const RectilinearMap::Ray& r, float s, const glm::ivec3& lo,
                          const glm::ivec3& hi, const glm::vec3&) {
  const glm::vec3 p = r.o + s * r.d;
  for (int a = 0; a < 3; ++a) {
    if (r.n[a] < 2) continue;
    const float x = std::min(std::max(p[a], r.c[a][0]), r.c[a][r.n[a] - 1]);
    if (x < r.c[a][lo[a]] || x > r.c[a][hi[a]]) return false;
  }
  return true;
}

// One ray's march as a resumable state: each step() visits one sample (or
// skips one empty macro-cell), so a renderer can advance a packet of
// neighbouring rays in lockstep and have them read the same cache lines at
// about the same time. The samples and their order do not depend on how the
// steps of different rays interleave.
template <class T, class Map>
class RayMarch {
 public:
  enum Step : int { End = -1, Empty = 0, Hit = 1 };

  void begin(const VolumeView<T, Map>& vol, const VolumeRay& ray) {
    s0_ = ray.s0;
    ds_ = vol.ds;
    k_ = 0;
    n_ = 0;
    const float len = ray.s1 - ray.s0;
    if (!(len > 0.0f)) return;
    const double steps = double(len) / double(vol.ds);
    const std::int64_t n_full = std::int64_t(steps);
    // The partial step's share; below 1e-6 of a step it is rounding, not length.
    begin_with(ray.s0, vol.ds, n_full, float(steps - double(n_full)),
               vol.map.start(ray.origin, ray.direction));
  }
  // The state begin() leaves for an interval of positive length, from its
  // values: the SIMD set-up (simd_start_rays) computes them for 8 rays at once.
  void begin_with(float s0, float ds, std::int64_t n_full, float rem, const typename Map::Ray& r) {
    s0_ = s0;
    ds_ = ds;
    k_ = 0;
    n_full_ = n_full;
    rem_ = rem;
    n_ = n_full_ + (rem_ > 1e-6f ? 1 : 0);
    r_ = r;
  }

  // Hit: `out` holds a sample with non-zero opacity. Empty: a sample with
  // zero opacity (or a skipped macro-cell). End: the interval is done.
  TSUBU_HOT_INLINE Step step(const VolumeView<T, Map>& vol, VolumeSample& out) {
    if (k_ >= n_) return End;
    const bool tail = k_ == n_full_;
    const float s = s0_ + (tail ? float(n_full_) + 0.5f * rem_ : float(k_) + 0.5f) * ds_;
    const glm::vec3 p = r_.index_at(s);
    const GridCell c = vol.grid.locate(p);
    if (vol.empty) {
      const int sh = vol.cells->shift;
      const glm::ivec3 b(c.i.x >> sh, c.i.y >> sh, c.i.z >> sh);
      if (const int r = vol.empty[vol.cells->index(b)]) {
        k_ = past_brick(vol, b, r);
        return Empty;
      }
    }
    const std::int64_t k = k_++;
    const float v = vol.grid.value(c);
    if constexpr (std::is_floating_point_v<T>) {
      if (v != v) return Empty;
    }
    const VolumeClassifier::Lookup look = vol.cls->locate(v);
    float a = vol.cls->opacity(look);
    if (!(a > 0.0f)) return Empty;
    if (tail) a = vol.cls->partial_opacity(look, rem_);
    out = VolumeSample{k, s, a, p, c, look};
    return Hit;
  }

  // The index of the first sample past the far face of the transparent cube
  // of Chebyshev radius r about brick b (which holds the current sample k), at
  // least k + 1: where the march goes on after skipping the cube. The bricks'
  // ranges hold only their own nodes, so every sample skipped must lie in the
  // cube's node box [lo, hi]: the last one is checked at its position (the
  // positions are monotone along the ray, and sample k is in the box), and
  // the leap shortened while rounding of the exit puts it outside.
  std::int64_t past_brick(const VolumeView<T, Map>& vol, const glm::ivec3& b, int r) const {
    glm::ivec3 lo, hi;
    vol.cells->node_range(b, r, vol.grid.dims, lo, hi);
    const float exit = r_.exit(lo, hi);
    // The first sample past the far face (no NaN: exit is finite or +inf).
    const double next = std::floor(double(exit - s0_) / double(ds_) - 0.5) + 1.0;
    std::int64_t kn = next < double(n_full_) ? std::int64_t(next) : n_full_;
    kn = std::max(k_ + 1, kn);
    // kn - 1 < n_full: step()'s position of a full step.
    while (kn - 1 > k_ &&
           !sample_within(r_, s0_ + (float(kn - 1) + 0.5f) * ds_, lo, hi, vol.grid.hi))
      --kn;
    return kn;
  }

  // The state, for the SIMD march (volume_simd_march.hpp), which runs the
  // same arithmetic in lanes and comes back here for the rare cases.
  std::int64_t k() const { return k_; }
  void set_k(std::int64_t k) { k_ = k; }
  std::int64_t count() const { return n_; }
  std::int64_t full_steps() const { return n_full_; }
  float s0() const { return s0_; }
  float remainder() const { return rem_; }
  const typename Map::Ray& map_ray() const { return r_; }

 private:
  typename Map::Ray r_{};
  float s0_ = 0.0f, ds_ = 1.0f, rem_ = 0.0f;
  std::int64_t k_ = 0, n_ = 0, n_full_ = 0;
};

// The ray through the centre of pixel (x, y) in object space (inv_model the
// node's inverse transform, inv_lin its linear part), its direction unit
// length, clipped to the box: `world` the camera's ray, `scale` the object
// distance per world distance. False when it misses the box.
inline bool start_volume_ray(const CameraFrame& cam, const glm::mat4& inv_model,
                             const glm::mat3& inv_lin, const Bounds& box, int x, int y, Ray& world,
                             VolumeRay& ray, float& scale) {
  world = cam.ray(float(x) + 0.5f, float(y) + 0.5f);
  ray.origin = glm::vec3(inv_model * glm::vec4(world.origin, 1.0f));
  const glm::vec3 d = inv_lin * world.direction;
  scale = glm::length(d);
  if (!(scale > 0.0f) || !std::isfinite(scale)) return false;
  ray.direction = d / scale;
  ray.view_dir = world.direction;
  Ray orr;
  orr.origin = ray.origin;
  orr.direction = ray.direction;
  return clip_ray_to_box(orr, box, ray.s0, ray.s1);
}

// Calls visit(sample) for every sample with non-zero opacity, in order, until
// visit returns true.
template <class T, class Map, class Visit>
inline void march(const VolumeView<T, Map>& vol, const VolumeRay& ray, Visit&& visit) {
  RayMarch<T, Map> m;
  m.begin(vol, ray);
  VolumeSample smp;
  for (;;) {
    const auto st = m.step(vol, smp);
    if (st == RayMarch<T, Map>::End) return;
    if (st == RayMarch<T, Map>::Hit && visit(smp)) return;
  }
}

template <class T, class Map>
glm::vec3 shade_sample(const VolumeView<T, Map>& vol, const VolumeRay& ray, float s,
                       const glm::vec3& c, const glm::vec3& g_index, const glm::ivec3& cell);

// The sample's colour (not premultiplied), shaded when Shaded: the normal is
// the negated gradient (interpolated from the nodes' with node_gradients, else
// the central differences at the sample); where the gradient is zero there is
// no normal and the colour stays unshaded.
template <bool Shaded, class T, class Map>
inline glm::vec3 sample_color(const VolumeView<T, Map>& vol, const VolumeRay& ray,
                              const VolumeSample& smp) {
  const glm::vec3 c = vol.cls->color(smp.look);
  if constexpr (!Shaded) {
    return c;
  } else {
    const glm::vec3 g = vol.node_gradients ? interpolate_gradient(*vol.node_gradients, smp.cell)
                                           : cell_gradient(vol.grid, smp.cell, smp.p);
    return shade_sample(vol, ray, smp.s, c, g, smp.cell.i);
  }
}

// The shaded colour of a sample at distance s of colour c, from its gradient
// g in index units (cell_gradient) in cell `cell`.
template <class T, class Map>
inline glm::vec3 shade_sample(const VolumeView<T, Map>& vol, const VolumeRay& ray, float s,
                              const glm::vec3& c, const glm::vec3& g_index,
                              const glm::ivec3& cell) {
  const glm::vec3 g = g_index * vol.map.inv_width(cell);
  const glm::vec3 n = vol.normal_matrix * -g;
  const float nl = glm::length(n);
  if (!(nl > 0.0f) || !std::isfinite(nl)) return c;
  const glm::vec3 pw = glm::vec3(vol.model * glm::vec4(ray.origin + s * ray.direction, 1.0f));
  return shade(*vol.shading, c, n / nl, pw, ray.view_dir, vol.lights, vol.light_count);
}

// Emission-absorption, front to back: C += (1 - A) α' c, A += (1 - A) α'
// (Levoy, "Display of surfaces from volume data", IEEE CG&A 8(3), 1988; the
// "over" operator of Porter & Duff 1984). Stops once A >= termination_alpha.
struct Composite {
  glm::vec4 rgba{0.0f};   // premultiplied
  float first_s = -1.0f;  // object distance of the first sample with α' > 0; < 0: none
};

template <bool Shaded, class T, class Map>
inline Composite integrate_exact(const VolumeView<T, Map>& vol, const VolumeRay& ray,
                                 float termination_alpha) {
  Composite out;
  march(vol, ray, [&](const VolumeSample& smp) {
    if (out.first_s < 0.0f) out.first_s = smp.s;
    const glm::vec3 c = sample_color<Shaded>(vol, ray, smp);
    const float w = (1.0f - out.rgba.a) * smp.alpha;
    out.rgba += glm::vec4(w * c, w);
    return out.rgba.a >= termination_alpha;
  });
  return out;
}

// The stochastic path: sample k is accepted with probability α'_k, drawing
// rng.uniform(k); the first accepted sample is the fragment. Its expectation is
// the exact composite: P(first = k) = α'_k Π_{j<k} (1 - α'_j).
struct Fragment {
  glm::vec3 color{0.0f};
  float s = 0.0f;
  bool hit = false;
};

template <bool Shaded, class T, class Map>
inline Fragment first_accepted(const VolumeView<T, Map>& vol, const VolumeRay& ray,
                               const RandomStream& rng) {
  Fragment f;
  march(vol, ray, [&](const VolumeSample& smp) {
    if (!(rng.uniform(std::uint64_t(smp.index)) < smp.alpha)) return false;
    f = {sample_color<Shaded>(vol, ray, smp), smp.s, true};
    return true;
  });
  return f;
}

// The renderers' stochastic keying: inverse transform on the transmittance.
// Pass p of a pixel draws one uniform u_p = RandomStream(seed, p, pixel,
// object).uniform(0) and accepts the first sample k after which the
// transmittance T_{k+1} = Π_{j<=k} (1 - α'_j) is below 1 - u_p. Then
// P(first <= k) = P(u_p < 1 - T_{k+1}) = 1 - T_{k+1}, so P(first = k) =
// α'_k Π_{j<k} (1 - α'_j): the distribution of the per-sample Bernoulli test
// above, with one random number per pass instead of one per sample, and all
// passes of a pixel can be answered by one march (the transmittance falls
// through their thresholds in decreasing order). 1 - u is exact in float (u has
// 24 bits) and in (0, 1], so an opaque sample (T = 0) is always accepted and
// the first sample (T = 1 before it) never is without opacity.
inline float acceptance_threshold(const RandomStream& rng) {
  return 1.0f - rng.uniform(0);
}

// The transmittance after each sample, and the thresholds it has fallen
// through; the thresholds are sorted in decreasing order.
struct TransmittanceCrossing {
  float transmittance = 1.0f;
  int crossed = 0;
  // After a sample of opacity `alpha`: how many more thresholds are crossed.
  TSUBU_HOT_INLINE int add(float alpha, const float* thresholds, int count) {
    transmittance *= 1.0f - alpha;
    const int before = crossed;
    while (crossed < count && transmittance < thresholds[crossed]) ++crossed;
    return crossed - before;
  }
};

// The first sample of [s0, s1] after which the transmittance of the interval
// is below `threshold` (in (0, 1]; acceptance_threshold gives one pass's).
template <bool Shaded, class T, class Map>
inline Fragment first_below_transmittance(const VolumeView<T, Map>& vol, const VolumeRay& ray,
                                          float threshold) {
  Fragment f;
  TransmittanceCrossing tc;
  march(vol, ray, [&](const VolumeSample& smp) {
    if (tc.add(smp.alpha, &threshold, 1) == 0) return false;
    f = {sample_color<Shaded>(vol, ray, smp), smp.s, true};
    return true;
  });
  return f;
}

}  // namespace tsubu::detail
