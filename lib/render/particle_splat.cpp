#include "render/particle_splat.hpp"

#include <cstring>

namespace tsubu::detail {

namespace {

// Eight lanes in GCC's vector extensions: AVX2 registers when compiled for it,
// pairs of SSE2 registers otherwise. Plain IEEE operations either way, and no
// FMA contraction (neither target has FMA), so both give the same bytes as
// CameraFrame::project.
typedef float V8f __attribute__((vector_size(32)));
typedef std::int32_t V8i __attribute__((vector_size(32)));
typedef std::uint32_t V8u __attribute__((vector_size(32)));
constexpr int kLanes = 8;
// The helpers below are always inlined, so how an unsupported target would
// pass a 32-byte vector never matters.
#pragma GCC diagnostic ignored "-Wpsabi"

#define TSUBU_SPLAT_INLINE __attribute__((always_inline)) inline

TSUBU_SPLAT_INLINE V8f splat_of(float v) {
  return V8f{v, v, v, v, v, v, v, v};
}
TSUBU_SPLAT_INLINE V8i splat_of(std::int32_t v) {
  return V8i{v, v, v, v, v, v, v, v};
}
// floor_coord per lane: std::max then std::min as written there, truncation,
// minus one where that rounded up.
TSUBU_SPLAT_INLINE V8i floor_lanes(V8f v) {
  v = v < splat_of(-1.0f) ? splat_of(-1.0f) : v;
  v = splat_of(65537.0f) < v ? splat_of(65537.0f) : v;
  const V8i i = __builtin_convertvector(v, V8i);
  return i + (__builtin_convertvector(i, V8f) > v);  // a true comparison is -1
}

// Eight particles from p: every lane computed; lanes past n and invalid
// particles get mask 0. The arithmetic is CameraFrame::project's (and glm's
// mat4 * vec4), in the same order.
template <bool kSizes, bool kPerspective>
TSUBU_SPLAT_INLINE void project_lanes(const SplatFrame& f, const glm::vec3* q, const float* sizes,
                                      int p, int n, ProjectedBlock& out) {
  V8f qx, qy, qz, sz;
  V8i live;
  if (p + kLanes <= n) {
    // Eight packed vec3 as three vectors, shuffled to x, y and z lanes.
    static_assert(sizeof(glm::vec3) == 3 * sizeof(float));
    const auto* fq = reinterpret_cast<const unsigned char*>(q + p);
    V8f a, b, c;
    std::memcpy(&a, fq, sizeof a);
    std::memcpy(&b, fq + sizeof a, sizeof b);
    std::memcpy(&c, fq + 2 * sizeof a, sizeof c);
    const V8f xab = __builtin_shuffle(a, b, V8i{0, 3, 6, 9, 12, 15, 0, 0});
    const V8f yab = __builtin_shuffle(a, b, V8i{1, 4, 7, 10, 13, 0, 0, 0});
    const V8f zab = __builtin_shuffle(a, b, V8i{2, 5, 8, 11, 14, 0, 0, 0});
    qx = __builtin_shuffle(xab, c, V8i{0, 1, 2, 3, 4, 5, 10, 13});
    qy = __builtin_shuffle(yab, c, V8i{0, 1, 2, 3, 4, 8, 11, 14});
    qz = __builtin_shuffle(zab, c, V8i{0, 1, 2, 3, 4, 9, 12, 15});
    if constexpr (kSizes) {
      std::memcpy(&sz, sizes + p, sizeof sz);
    } else {
      sz = splat_of(f.size);
    }
    live = splat_of(-1);
  } else {
    for (int l = 0; l < kLanes; ++l) {
      const int k = p + l < n ? p + l : p;  // lanes past n repeat a valid particle
      qx[l] = q[k].x;
      qy[l] = q[k].y;
      qz[l] = q[k].z;
      sz[l] = kSizes ? sizes[k] : f.size;
      live[l] = p + l < n ? -1 : 0;
    }
  }
  const glm::mat4& m = f.model;
  // glm's mat4 * vec4(q, 1): (m0 x + m1 y) + (m2 z + m3).
  const V8f px = (splat_of(m[0][0]) * qx + splat_of(m[1][0]) * qy) +
                 (splat_of(m[2][0]) * qz + splat_of(m[3][0]));
  const V8f py = (splat_of(m[0][1]) * qx + splat_of(m[1][1]) * qy) +
                 (splat_of(m[2][1]) * qz + splat_of(m[3][1]));
  const V8f pz = (splat_of(m[0][2]) * qx + splat_of(m[1][2]) * qy) +
                 (splat_of(m[2][2]) * qz + splat_of(m[3][2]));
  // CameraFrame::project: d = p - eye, dot products summed as glm::dot does.
  const CameraFrame& c = f.cam;
  const V8f dx = px - splat_of(c.eye.x), dy = py - splat_of(c.eye.y), dz = pz - splat_of(c.eye.z);
  const V8f z =
      (dx * splat_of(c.forward.x) + dy * splat_of(c.forward.y)) + dz * splat_of(c.forward.z);
  const V8f inf = splat_of(std::numeric_limits<float>::infinity());
  const V8i front = (z > splat_of(0.0f)) & (z < inf) & live;
  const V8f zs = front ? z : splat_of(1.0f);  // never divide by a depth <= 0
  V8f sx = (dx * splat_of(c.right.x) + dy * splat_of(c.right.y)) + dz * splat_of(c.right.z);
  V8f sy = (dx * splat_of(c.up.x) + dy * splat_of(c.up.y)) + dz * splat_of(c.up.z);
  if constexpr (kPerspective) {
    sx = sx / zs;
    sy = sy / zs;
  }
  const V8f x =
      (sx / splat_of(c.half_w) + splat_of(1.0f)) * splat_of(0.5f) * splat_of(float(c.width));
  const V8f y =
      (splat_of(1.0f) - sy / splat_of(c.half_h)) * splat_of(0.5f) * splat_of(float(c.height));
  const V8u abs_mask = V8u{} + 0x7fffffffu;
  const V8i finite = ((V8f)((V8u)x & abs_mask) < inf) & ((V8f)((V8u)y & abs_mask) < inf);
  const V8i valid = front & finite;
  const V8f xs = valid ? x : splat_of(0.0f), ys = valid ? y : splat_of(0.0f);
  // The diameter in pixels, at least one (sub-)pixel; NaN becomes one too.
  const V8f world = sz * splat_of(f.scale);
  const V8f d = world / (kPerspective ? splat_of(f.pixel_h) * zs : splat_of(f.pixel_h));
  const V8f dc = splat_of(4096.0f) < d ? splat_of(4096.0f) : d;  // std::min(d, 4096)
  const V8f r = splat_of(0.5f) * (d > splat_of(1.0f) ? dc : splat_of(1.0f));
  const V8f r2 = r * r;
  const V8i cx = floor_lanes(xs), cy = floor_lanes(ys);
  const V8i ux0 = floor_lanes(xs - r), ux1 = floor_lanes(xs + r);
  const V8i uy0 = floor_lanes(ys - r), uy1 = floor_lanes(ys + r);
  const V8i one = splat_of(1), zero = splat_of(0);
  const V8i small = (ux1 - ux0 <= one) & (uy1 - uy0 <= one);
  // The 2 x 2 candidates (ux0 + a, uy0 + b), tested as splat_large tests them.
  const V8i ux0p = ux0 + one, uy0p = uy0 + one;
  const V8f half = splat_of(0.5f);
  const V8f ddx0 = __builtin_convertvector(ux0, V8f) + half - xs;
  const V8f ddx1 = __builtin_convertvector(ux0p, V8f) + half - xs;
  const V8f ddy0 = __builtin_convertvector(uy0, V8f) + half - ys;
  const V8f ddy1 = __builtin_convertvector(uy0p, V8f) + half - ys;
  const V8i wm1 = splat_of(c.width - 1), hm1 = splat_of(c.height - 1);
  const V8i inx0 = (ux0 >= zero) & (ux0 <= wm1);
  const V8i inx1 = (ux0p >= zero) & (ux0p <= wm1) & (ux0p <= ux1);
  const V8i iny0 = (uy0 >= zero) & (uy0 <= hm1);
  const V8i iny1 = (uy0p >= zero) & (uy0p <= hm1) & (uy0p <= uy1);
  const V8i cx0 = ux0 == cx, cx1 = ux0p == cx, cy0 = uy0 == cy, cy1 = uy0p == cy;
  const V8i c00 = inx0 & iny0 & ((ddx0 * ddx0 + ddy0 * ddy0 <= r2) | (cx0 & cy0));
  const V8i c10 = inx1 & iny0 & ((ddx1 * ddx1 + ddy0 * ddy0 <= r2) | (cx1 & cy0));
  const V8i c01 = inx0 & iny1 & ((ddx0 * ddx0 + ddy1 * ddy1 <= r2) | (cx0 & cy1));
  const V8i c11 = inx1 & iny1 & ((ddx1 * ddx1 + ddy1 * ddy1 <= r2) | (cx1 & cy1));
  const V8u bits = ((V8u)c00 & 1u) | ((V8u)c10 & 2u) | ((V8u)c01 & 4u) | ((V8u)c11 & 8u);
  const V8u mask = (V8u)valid & (small ? bits : V8u{} + kLargeDisc);
  const V8u base = (V8u)uy0 * std::uint32_t(c.width) + (V8u)ux0;
  std::memcpy(out.mask + p, &mask, sizeof mask);
  std::memcpy(out.base + p, &base, sizeof base);
  std::memcpy(out.zbits + p, &z, sizeof z);
  std::memcpy(out.x + p, &xs, sizeof xs);
  std::memcpy(out.y + p, &ys, sizeof ys);
  std::memcpy(out.r + p, &r, sizeof r);
}

template <bool kSizes, bool kPerspective>
TSUBU_SPLAT_INLINE void project_loop(const SplatFrame& f, const glm::vec3* q, const float* sizes,
                                     int n, ProjectedBlock& out) {
  for (int p = 0; p < n; p += kLanes) project_lanes<kSizes, kPerspective>(f, q, sizes, p, n, out);
}

template <bool kSizes, bool kPerspective>
void project_default(const SplatFrame& f, const glm::vec3* q, const float* sizes, int n,
                     ProjectedBlock& out) {
  project_loop<kSizes, kPerspective>(f, q, sizes, n, out);
}

template <bool kSizes, bool kPerspective>
__attribute__((target("avx2"))) void project_avx2(const SplatFrame& f, const glm::vec3* q,
                                                  const float* sizes, int n, ProjectedBlock& out) {
  project_loop<kSizes, kPerspective>(f, q, sizes, n, out);
}

#undef TSUBU_SPLAT_INLINE

}  // namespace

SplatIsa best_splat_isa() {
  static const SplatIsa isa = __builtin_cpu_supports("avx2") ? SplatIsa::Avx2 : SplatIsa::Scalar;
  return isa;
}

void project_block(const SplatFrame& f, const glm::vec3* q, const float* sizes, int n,
                   ProjectedBlock& out, SplatIsa isa) {
  const bool persp = f.cam.projection == Projection::Perspective;
  using Fn = void (*)(const SplatFrame&, const glm::vec3*, const float*, int, ProjectedBlock&);
  static constexpr Fn kDefault[4] = {project_default<false, false>, project_default<false, true>,
                                     project_default<true, false>, project_default<true, true>};
  static constexpr Fn kAvx2[4] = {project_avx2<false, false>, project_avx2<false, true>,
                                  project_avx2<true, false>, project_avx2<true, true>};
  const int v = (sizes ? 2 : 0) + (persp ? 1 : 0);
  (isa == SplatIsa::Avx2 ? kAvx2 : kDefault)[v](f, q, sizes, n, out);
}

void splat_range(const SplatFrame& f, std::uint64_t j0, std::uint64_t j1, std::uint64_t* keys,
                 SplatIsa isa) {
  constexpr int kBlock = ProjectedBlock::kSize;
  ProjectedBlock b;
  glm::vec3 q[kBlock];
  float sz[kBlock];
  std::uint32_t id[kBlock];
  const std::uint32_t w = std::uint32_t(f.cam.width);
  const std::uint32_t off[4] = {0, 1, w, w + 1};
  for (std::uint64_t j = j0; j < j1; j += kBlock) {
    const int n = int(std::min<std::uint64_t>(kBlock, j1 - j));
    const glm::vec3* qp = f.positions + j;
    const float* sp = f.sizes ? f.sizes + j : nullptr;
    for (int p = 0; p < n; ++p) id[p] = std::uint32_t(j) + std::uint32_t(p);
    if (f.order) {
      // One big set: this pass's particles gathered in drawing order.
      for (int p = 0; p < n; ++p) {
        id[p] = f.order[j + std::uint64_t(p)];
        q[p] = f.positions[id[p]];
        if (f.sizes) sz[p] = f.sizes[id[p]];
      }
      qp = q;
      sp = f.sizes ? sz : nullptr;
    }
    project_block(f, qp, sp, n, b, isa);
    for (int p = 0; p < n; ++p) {
      std::uint32_t m = b.mask[p];
      if (m == 0) continue;
      const std::uint64_t key = std::uint64_t(b.zbits[p]) << 32 | id[p];
      if (m == kLargeDisc) {
        splat_large(b.x[p], b.y[p], b.r[p], key, f.cam.width, f.cam.height, keys);
        continue;
      }
      const std::uint32_t base = b.base[p];
      do {
        std::uint64_t& k = keys[base + off[std::countr_zero(m)]];
        k = key < k ? key : k;
        m &= m - 1;
      } while (m);
    }
  }
}

}  // namespace tsubu::detail
