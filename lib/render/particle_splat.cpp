#include "render/particle_splat.hpp"

#include <array>
#include <bit>
#include <cstring>
#include <utility>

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

// Broadcasts as integer additions to zero (exact: the bits of v in every
// lane). GCC 12 builds V8f{v, v, ...} from eight lane inserts inside the AVX2
// function; this is one vpbroadcastd (pshufd on the baseline).
TSUBU_SPLAT_INLINE V8f splat_of(float v) {
  return (V8f)(V8u{} + std::bit_cast<std::uint32_t>(v));
}
TSUBU_SPLAT_INLINE V8i splat_of(std::int32_t v) {
  return V8i{} + v;
}
// floor_coord per lane: std::max then std::min as written there, truncation,
// minus one where that rounded up.
TSUBU_SPLAT_INLINE V8i floor_lanes(V8f v) {
  v = v < splat_of(-1.0f) ? splat_of(-1.0f) : v;
  v = splat_of(65537.0f) < v ? splat_of(65537.0f) : v;
  const V8i i = __builtin_convertvector(v, V8i);
  return i + (__builtin_convertvector(i, V8f) > v);  // a true comparison is -1
}

// Eight particles from p: every lane computed; lanes past n and particles not
// drawn get the pad slots only. The arithmetic is CameraFrame::project's (and glm's
// mat4 * vec4), in the same order.
// The variants a frame picks from: per-particle sizes or one size,
// perspective or orthographic, an identity model matrix or not.
constexpr int kVarSizes = 1, kVarPerspective = 2, kVarIdentity = 4, kVariants = 8;

template <int kVariant>
TSUBU_SPLAT_INLINE void project_lanes(const SplatFrame& f, const glm::vec3* q, const float* sizes,
                                      int p, int n, ProjectedBlock& out) {
  constexpr bool kSizes = kVariant & kVarSizes, kPerspective = kVariant & kVarPerspective;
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
  // glm's mat4 * vec4(q, 1): (m0 x + m1 y) + (m2 z + m3). With the identity
  // that is q itself except that a -0 coordinate becomes +0 and a
  // coordinate beside an infinite one becomes NaN (0 * inf): neither
  // changes what is drawn (a zero's sign only shows in a sum that is zero,
  // and then the depth is 0 or the +1 of the pixel mapping absorbs it; a
  // non-finite coordinate makes the depth non-finite either way).
  V8f px = qx, py = qy, pz = qz;
  if constexpr (!(kVariant & kVarIdentity)) {
    px = (splat_of(m[0][0]) * qx + splat_of(m[1][0]) * qy) +
         (splat_of(m[2][0]) * qz + splat_of(m[3][0]));
    py = (splat_of(m[0][1]) * qx + splat_of(m[1][1]) * qy) +
         (splat_of(m[2][1]) * qz + splat_of(m[3][1]));
    pz = (splat_of(m[0][2]) * qx + splat_of(m[1][2]) * qy) +
         (splat_of(m[2][2]) * qz + splat_of(m[3][2]));
  }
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
  const V8f half = splat_of(0.5f);
  // The 2 x 2 pixels around the centre (kNearRadius): from column cx - 1
  // when the centre is in the left half of its pixel (a true comparison is
  // -1), else from cx; rows alike.
  const V8i left = xs < __builtin_convertvector(cx, V8f) + half;
  const V8i top = ys < __builtin_convertvector(cy, V8f) + half;
  const V8i one = splat_of(1), zero = splat_of(0);
  const V8i ux0 = cx + left, uy0 = cy + top;
  const V8i ux0p = ux0 + one, uy0p = uy0 + one;
  // The four candidates (ux0 + a, uy0 + b), tested as splat_disc tests them.
  const V8f ddx0 = __builtin_convertvector(ux0, V8f) + half - xs;
  const V8f ddx1 = __builtin_convertvector(ux0p, V8f) + half - xs;
  const V8f ddy0 = __builtin_convertvector(uy0, V8f) + half - ys;
  const V8f ddy1 = __builtin_convertvector(uy0p, V8f) + half - ys;
  const V8i wm1 = splat_of(c.width - 1), hm1 = splat_of(c.height - 1);
  const V8i inx0 = (ux0 >= zero) & (ux0 <= wm1);
  const V8i inx1 = (ux0p >= zero) & (ux0p <= wm1);
  const V8i iny0 = (uy0 >= zero) & (uy0 <= hm1);
  const V8i iny1 = (uy0p >= zero) & (uy0p <= hm1);
  // Which candidate holds the centre: (ux0, .) unless the centre is in the
  // left half, (ux0 + 1, .) if it is.
  const V8i cx0 = ~left, cx1 = left, cy0 = ~top, cy1 = top;
  const V8i c00 = inx0 & iny0 & ((ddx0 * ddx0 + ddy0 * ddy0 <= r2) | (cx0 & cy0));
  const V8i c10 = inx1 & iny0 & ((ddx1 * ddx1 + ddy0 * ddy0 <= r2) | (cx1 & cy0));
  const V8i c01 = inx0 & iny1 & ((ddx0 * ddx0 + ddy1 * ddy1 <= r2) | (cx0 & cy1));
  const V8i c11 = inx1 & iny1 & ((ddx1 * ddx1 + ddy1 * ddy1 <= r2) | (cx1 & cy1));
  // The first two covered pixels of the box as slots, the pad slots where
  // there are fewer (splat_range writes both slots of every particle).
  const V8i covered = -(c00 + c10 + c01 + c11);  // a true comparison is -1
  const V8i near = r < splat_of(kNearRadius);
  const V8i drawn = valid & near;
  const V8u w = V8u{} + std::uint32_t(c.width), w1 = w + 1u;
  const V8u one_u = V8u{} + 1u, zero_u = V8u{};
  const V8u first = c00 ? zero_u : c10 ? one_u : c01 ? w : w1;
  const V8u second = c00 ? (c10 ? one_u : c01 ? w : w1) : c10 ? (c01 ? w : w1) : w1;
  const V8u base = (V8u)uy0 * std::uint32_t(c.width) + (V8u)ux0;
  const std::uint32_t pixels = std::uint32_t(c.width) * std::uint32_t(c.height);
  const V8u pad0 = pixels + V8u{0, 1, 2, 3, 4, 5, 6, 7}, pad1 = pad0 + 8u;
  const V8u slot0 = (drawn & (covered >= one)) ? base + first : pad0;
  const V8u slot1 = (drawn & (covered >= splat_of(2))) ? base + second : pad1;
  // A larger disc, or three or four pixels: splat_disc (which covers the
  // same pixels as the tests above, so writing the first two again changes
  // nothing).
  const V8u general = (V8u)(valid & ~(near & (covered <= splat_of(2)))) & 1u;
  std::memcpy(out.slot0 + p, &slot0, sizeof slot0);
  std::memcpy(out.slot1 + p, &slot1, sizeof slot1);
  std::memcpy(out.general + p, &general, sizeof general);
  std::memcpy(out.zbits + p, &z, sizeof z);
  std::memcpy(out.x + p, &xs, sizeof xs);
  std::memcpy(out.y + p, &ys, sizeof ys);
  std::memcpy(out.r + p, &r, sizeof r);
}

template <int kVariant>
TSUBU_SPLAT_INLINE void project_loop(const SplatFrame& f, const glm::vec3* q, const float* sizes,
                                     int n, ProjectedBlock& out) {
  // A local copy: the stores into `out` cannot alias it, so its fields need
  // not be loaded again for every eight particles.
  const SplatFrame local = f;
  for (int p = 0; p < n; p += kLanes) project_lanes<kVariant>(local, q, sizes, p, n, out);
}

template <int kVariant>
void project_default(const SplatFrame& f, const glm::vec3* q, const float* sizes, int n,
                     ProjectedBlock& out) {
  project_loop<kVariant>(f, q, sizes, n, out);
}

template <int kVariant>
__attribute__((target("avx2"))) void project_avx2(const SplatFrame& f, const glm::vec3* q,
                                                  const float* sizes, int n, ProjectedBlock& out) {
  project_loop<kVariant>(f, q, sizes, n, out);
}

// The splat of drawing positions [j0, j1): blocks of particles (gathered in
// drawing order for one big set), each eight projected and then written at
// once, so that the vector arithmetic of the next eight and the key writes
// of these overlap in the processor (projecting a whole block first left
// each phase waiting on its own kind of execution unit).
template <int kVariant>
TSUBU_SPLAT_INLINE void splat_loop(const SplatFrame& f, std::uint64_t j0, std::uint64_t j1,
                                   std::uint64_t* keys) {
  constexpr int kBlock = ProjectedBlock::kSize;
  constexpr bool kSizes = kVariant & kVarSizes;
  const SplatFrame local = f;  // as in project_loop
  ProjectedBlock b;
  glm::vec3 q[kBlock];
  float sz[kBlock];
  alignas(32) std::uint32_t id[kBlock] = {};
  for (std::uint64_t j = j0; j < j1; j += kBlock) {
    const int n = int(std::min<std::uint64_t>(kBlock, j1 - j));
    const glm::vec3* qp = local.positions + j;
    const float* sp = kSizes ? local.sizes + j : nullptr;
    for (int p = 0; p < n; ++p) id[p] = std::uint32_t(j) + std::uint32_t(p);
    if (local.order) {
      // One big set: this pass's particles gathered in drawing order.
      for (int p = 0; p < n; ++p) {
        id[p] = local.order[j + std::uint64_t(p)];
        q[p] = local.positions[id[p]];
        if constexpr (kSizes) sz[p] = local.sizes[id[p]];
      }
      qp = q;
      sp = kSizes ? sz : nullptr;
    }
    for (int p = 0; p < n; p += kLanes) {
      project_lanes<kVariant>(local, qp, sp, p, n, b);
      // The eight keys (depth bits << 32) | id, built in two vectors.
      V8u zv, iv, gv;
      std::memcpy(&zv, b.zbits + p, sizeof zv);
      std::memcpy(&iv, id + p, sizeof iv);  // lanes past n: whatever id holds (never drawn)
      const V8u klo = __builtin_shuffle(iv, zv, V8u{0, 8, 1, 9, 2, 10, 3, 11});
      const V8u khi = __builtin_shuffle(iv, zv, V8u{4, 12, 5, 13, 6, 14, 7, 15});
      std::uint64_t key[kLanes];
      std::memcpy(key, &klo, sizeof klo);
      std::memcpy(key + 4, &khi, sizeof khi);
      // Two key writes per particle whatever it covers (the pad slots take
      // what is missing): no branch on the pixel count. Lanes past n write
      // only pad slots.
#pragma GCC unroll 8
      for (int l = 0; l < kLanes; ++l) {
        std::uint64_t& k0 = keys[b.slot0[p + l]];
        k0 = key[l] < k0 ? key[l] : k0;
        std::uint64_t& k1 = keys[b.slot1[p + l]];
        k1 = key[l] < k1 ? key[l] : k1;
      }
      // A disc of three or four pixels, or a larger one, is rare: one
      // branch for the eight.
      std::memcpy(&gv, b.general + p, sizeof gv);
      gv |= __builtin_shuffle(gv, V8u{4, 5, 6, 7, 0, 1, 2, 3});
      gv |= __builtin_shuffle(gv, V8u{2, 3, 0, 1, 6, 7, 4, 5});
      gv |= __builtin_shuffle(gv, V8u{1, 0, 3, 2, 5, 4, 7, 6});
      if (gv[0]) [[unlikely]]
        for (int l = p; l < std::min(p + kLanes, n); ++l)
          if (b.general[l])
            splat_disc(b.x[l], b.y[l], b.r[l], key[l - p], local.cam.width, local.cam.height, keys);
    }
  }
}

template <int kVariant>
void splat_default(const SplatFrame& f, std::uint64_t j0, std::uint64_t j1, std::uint64_t* keys) {
  splat_loop<kVariant>(f, j0, j1, keys);
}

template <int kVariant>
__attribute__((target("avx2"))) void splat_avx2(const SplatFrame& f, std::uint64_t j0,
                                                std::uint64_t j1, std::uint64_t* keys) {
  splat_loop<kVariant>(f, j0, j1, keys);
}

#undef TSUBU_SPLAT_INLINE

}  // namespace

SplatIsa best_splat_isa() {
  static const SplatIsa isa = __builtin_cpu_supports("avx2") ? SplatIsa::Avx2 : SplatIsa::Scalar;
  return isa;
}

namespace {

int variant_of(const SplatFrame& f, bool sizes) {
  return (sizes ? kVarSizes : 0) |
         (f.cam.projection == Projection::Perspective ? kVarPerspective : 0) |
         (f.model == glm::mat4(1.0f) ? kVarIdentity : 0);
}

using ProjectFn = void (*)(const SplatFrame&, const glm::vec3*, const float*, int, ProjectedBlock&);
using SplatFn = void (*)(const SplatFrame&, std::uint64_t, std::uint64_t, std::uint64_t*);

// Every variant's kernels for one instruction set, indexed by variant.
template <int... v>
constexpr std::array<ProjectFn, kVariants> project_table(bool avx2,
                                                         std::integer_sequence<int, v...>) {
  return {(avx2 ? project_avx2<v> : project_default<v>)...};
}
template <int... v>
constexpr std::array<SplatFn, kVariants> splat_table(bool avx2, std::integer_sequence<int, v...>) {
  return {(avx2 ? splat_avx2<v> : splat_default<v>)...};
}
constexpr auto kEveryVariant = std::make_integer_sequence<int, kVariants>{};

}  // namespace

void project_block(const SplatFrame& f, const glm::vec3* q, const float* sizes, int n,
                   ProjectedBlock& out, SplatIsa isa) {
  static constexpr auto kDefault = project_table(false, kEveryVariant);
  static constexpr auto kAvx2 = project_table(true, kEveryVariant);
  const auto& fns = isa == SplatIsa::Avx2 ? kAvx2 : kDefault;
  fns[std::size_t(variant_of(f, sizes != nullptr))](f, q, sizes, n, out);
}

void splat_range(const SplatFrame& f, std::uint64_t j0, std::uint64_t j1, std::uint64_t* keys,
                 SplatIsa isa) {
  static constexpr auto kDefault = splat_table(false, kEveryVariant);
  static constexpr auto kAvx2 = splat_table(true, kEveryVariant);
  const auto& fns = isa == SplatIsa::Avx2 ? kAvx2 : kDefault;
  fns[std::size_t(variant_of(f, f.sizes != nullptr))](f, j0, j1, keys);
}

}  // namespace tsubu::detail
