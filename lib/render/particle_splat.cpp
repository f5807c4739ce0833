#include "render/particle_splat.hpp"

#include <array>
#include <bit>
#include <cstring>
#include <utility>

#include "core/lanes8.hpp"

namespace tsubu::detail {

namespace {

// The lanes (core/lanes8.hpp): AVX2 registers when compiled for it, pairs of
// SSE2 registers otherwise. No FMA contraction (the project builds with
// -ffp-contract=off, and neither target enables FMA), so both give the same
// bytes as CameraFrame::project.
constexpr int kLanes = 8;
// The helpers below are always inlined, so how an unsupported target would
// pass a 32-byte vector never matters.
#pragma GCC diagnostic ignored "-Wpsabi"

#define TSUBU_SPLAT_INLINE __attribute__((always_inline)) inline

// a > b ? a : b (Extreme::Max) or a < b ? a : b (Extreme::Min) per lane,
// as written (NaN and signed zeros included): what vmaxps and vminps
// compute. Inline assembly on AVX2: GCC would not inline the intrinsics
// into this template, which has no target attribute (only the AVX2
// functions instantiate that branch), and it keeps the comparison and the
// blend otherwise. Each statement is written for both assembler dialects
// ({AT&T|Intel}), so -masm=intel builds it too.
enum class Extreme { Min, Max };
template <bool kAvx2, Extreme kWhich>
TSUBU_SPLAT_INLINE V8f extreme_lanes(V8f a, V8f b) {
  constexpr bool kMax = kWhich == Extreme::Max;
  if constexpr (kAvx2 && kMax) {
    asm("vmaxps {%2, %1, %0|%0, %1, %2}" : "=x"(a) : "x"(a), "x"(b));
  } else if constexpr (kAvx2) {
    asm("vminps {%2, %1, %0|%0, %1, %2}" : "=x"(a) : "x"(a), "x"(b));
  } else {
    a = (kMax ? a > b : a < b) ? a : b;
  }
  return a;
}
template <bool kAvx2>
TSUBU_SPLAT_INLINE V8f clamp_coord(V8f v) {  // std::max(v, -1), then std::min(., 65537)
  return extreme_lanes<kAvx2, Extreme::Min>(splat_of(65537.0f),
                                            extreme_lanes<kAvx2, Extreme::Max>(splat_of(-1.0f), v));
}

// floor_coord per lane, as a float (exact: an integer of at most 65537 in
// magnitude): std::max then std::min as written there. The baseline then
// truncates and subtracts one where that rounded up; AVX2 rounds down
// (vroundps) first and then clamps, the same for every number (the bounds
// are integers; the lanes it sees are never NaN).
template <bool kAvx2>
TSUBU_SPLAT_INLINE V8f floor_lanes_f(V8f v) {
  if constexpr (kAvx2) {
    // Toward -inf, no precision exception (inline assembly: see extreme_lanes).
    asm("vroundps {$9, %1, %0|%0, %1, 9}" : "=x"(v) : "x"(v));
    return clamp_coord<kAvx2>(v);
  } else {
    v = clamp_coord<kAvx2>(v);
    const V8f t = __builtin_convertvector(__builtin_convertvector(v, V8i), V8f);
    return t > v ? t - splat_of(1.0f) : t;
  }
}

// Whether any lane is not zero.
template <bool kAvx2>
TSUBU_SPLAT_INLINE bool any_lane(V8u v) {
  if constexpr (kAvx2) {
    bool any;
    asm("vptest %1, %1" : "=@ccnz"(any) : "x"(v));  // as in extreme_lanes
    return any;
  } else {
    v |= __builtin_shuffle(v, V8u{4, 5, 6, 7, 0, 1, 2, 3});
    v |= __builtin_shuffle(v, V8u{2, 3, 0, 1, 6, 7, 4, 5});
    v |= __builtin_shuffle(v, V8u{1, 0, 3, 2, 5, 4, 7, 6});
    return v[0] != 0;
  }
}

// For every mask of eight lanes, the lanes it keeps in order, three bits
// each from bit 0, and their count from bit 24: what compact_lanes gathers.
constexpr std::array<std::uint32_t, 256> kLaneLists = [] {
  std::array<std::uint32_t, 256> t{};
  for (std::uint32_t m = 0; m < 256; ++m) {
    std::uint32_t count = 0;
    for (std::uint32_t l = 0; l < kLanes; ++l)
      if (m >> l & 1) t[m] |= l << (3 * count++);
    t[m] |= count << 24;
  }
  return t;
}();

// Stores the lanes of a and b where `keep` is true (a comparison's -1) to
// oa and ob, in lane order, and returns how many; oa and ob have room for
// eight. AVX2: the mask as vmovmskps (inline assembly: see extreme_lanes),
// the lanes gathered by vpermd; the baseline stores every lane and advances
// over the kept ones.
template <bool kAvx2>
TSUBU_SPLAT_INLINE int compact_lanes(V8i keep, V8u a, V8u b, std::uint32_t* oa, std::uint32_t* ob) {
  if constexpr (kAvx2) {
    unsigned m;
    asm("vmovmskps {%1, %0|%0, %1}" : "=r"(m) : "x"(keep));
    const std::uint32_t list = kLaneLists[m & 255u];
    const V8u perm = ((V8u{} + list) >> V8u{0, 3, 6, 9, 12, 15, 18, 21}) & 7u;
    const V8u ca = __builtin_shuffle(a, perm), cb = __builtin_shuffle(b, perm);
    std::memcpy(oa, &ca, sizeof ca);
    std::memcpy(ob, &cb, sizeof cb);
    return int(list >> 24);
  } else {
    int count = 0;
    for (int l = 0; l < kLanes; ++l) {
      oa[count] = a[l];
      ob[count] = b[l];
      count += keep[l] != 0;
    }
    return count;
  }
}

// What the projection of eight particles gives (particle_splat.hpp's
// ProjectedBlock, one lane each).
struct Lanes {
  V8u slot0, slot1, general;
  V8i second;        // slot1 is a pixel (not a pad slot)
  V8u second_pixel;  // slot1 where second is true
  V8f z, x, y, r;
};

// The first half of that: the projected centres.
struct Centres {
  V8f z, x, y, r;  // x, y +0 where not valid
  V8i valid;       // in front of the eye, finite, a lane of a particle
};

// The variants a frame picks from: per-particle sizes or one size,
// perspective or orthographic, an identity model matrix or not.
constexpr int kVarSizes = 1, kVarPerspective = 2, kVarIdentity = 4, kVariants = 8;
// Added to a variant by the AVX2 functions: the few steps that have an AVX2
// instruction of their own (the same results).
constexpr int kVarAvx2 = 8;

// Eight particles from p: every lane computed; lanes past n are not valid.
// The arithmetic is CameraFrame::project's (and glm's mat4 * vec4), in the
// same order.
template <int kVariant>
TSUBU_SPLAT_INLINE Centres centre_lanes(const SplatFrame& f, const glm::vec3* q, const float* sizes,
                                        int p, int n) {
  constexpr bool kSizes = kVariant & kVarSizes, kPerspective = kVariant & kVarPerspective;
  constexpr bool kAvx2 = kVariant & kVarAvx2;
  V8f qx, qy, qz, sz;
  V8i live;
  if (p + kLanes <= n) {
    // Eight packed vec3 as six 16-byte loads, paired into 32-byte vectors
    // (particles 0-1 | 4-5, ...) so that every shuffle stays inside its
    // 128-bit half: m03 = x0 y0 z0 x1 | x4 y4 z4 x5, m14 = y1 z1 x2 y2 | y5
    // z5 x6 y6, m25 = z2 x3 y3 z3 | z6 x7 y7 z7.
    static_assert(sizeof(glm::vec3) == 3 * sizeof(float));
    const auto* fq = reinterpret_cast<const unsigned char*>(q + p);
    auto half = [fq](int k) {  // one load each (an array of six was copied to the stack)
      V4f h;
      std::memcpy(&h, fq + k * sizeof h, sizeof h);
      return h;
    };
    const V8f m03 = __builtin_shufflevector(half(0), half(3), 0, 1, 2, 3, 4, 5, 6, 7);
    const V8f m14 = __builtin_shufflevector(half(1), half(4), 0, 1, 2, 3, 4, 5, 6, 7);
    const V8f m25 = __builtin_shufflevector(half(2), half(5), 0, 1, 2, 3, 4, 5, 6, 7);
    const V8f xy = __builtin_shuffle(m14, m25, V8i{2, 3, 9, 10, 6, 7, 13, 14});  // x2 y2 x3 y3
    const V8f yz = __builtin_shuffle(m03, m14, V8i{1, 2, 8, 9, 5, 6, 12, 13});   // y0 z0 y1 z1
    qx = __builtin_shuffle(m03, xy, V8i{0, 3, 8, 10, 4, 7, 12, 14});
    qy = __builtin_shuffle(yz, xy, V8i{0, 2, 9, 11, 4, 6, 13, 15});
    qz = __builtin_shuffle(yz, m25, V8i{1, 3, 8, 11, 5, 7, 12, 15});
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
  // (a * 0.5) * width as a * (0.5 * width): both halves are exact (a sum
  // with 1 is never subnormal, width is an integer), so both round the same
  // real number once.
  const V8f x = (sx / splat_of(c.half_w) + splat_of(1.0f)) * splat_of(0.5f * float(c.width));
  const V8f y = (splat_of(1.0f) - sy / splat_of(c.half_h)) * splat_of(0.5f * float(c.height));
  const V8u abs_mask = V8u{} + 0x7fffffffu;
  const V8i finite = ((V8f)((V8u)x & abs_mask) < inf) & ((V8f)((V8u)y & abs_mask) < inf);
  const V8i valid = front & finite;
  const V8f xs = (V8f)((V8i)x & valid), ys = (V8f)((V8i)y & valid);  // +0 where not valid
  // The diameter in pixels, at least one (sub-)pixel; NaN becomes one too.
  const V8f world = sz * splat_of(f.scale);
  const V8f d = world / (kPerspective ? splat_of(f.pixel_h) * zs : splat_of(f.pixel_h));
  const V8f dc = extreme_lanes<kAvx2, Extreme::Min>(splat_of(4096.0f), d);  // std::min(d, 4096)
  // 0.5 (d > 1 ? dc : 1), written with dc: the same for every d, NaN
  // included.
  const V8f r = splat_of(0.5f) * extreme_lanes<kAvx2, Extreme::Max>(dc, splat_of(1.0f));
  return Centres{z, xs, ys, r, valid};
}

// The pixels of eight projected centres.
template <int kVariant>
TSUBU_SPLAT_INLINE Lanes slot_lanes(const CameraFrame& c, const Centres& e) {
  constexpr bool kAvx2 = kVariant & kVarAvx2;
  const V8f xs = e.x, ys = e.y, r = e.r;
  const V8i valid = e.valid;
  const V8f r2 = r * r;
  // The 2 x 2 pixels around the centre (kNearRadius): the centre's pixel
  // (cx, cy) and the column cx - 1 when the centre is in the left half of
  // its pixel (a true comparison is -1), else cx + 1; rows alike. The
  // distances are splat_disc's, float(i) + 0.5 - x, from i + 0.5 exactly.
  const V8f half = splat_of(0.5f), one_f = splat_of(1.0f);
  const V8f fcx = floor_lanes_f<kAvx2>(xs), fcy = floor_lanes_f<kAvx2>(ys);
  const V8f hx = fcx + half, hy = fcy + half;
  const V8i left = xs < hx, top = ys < hy;
  const V8f dcx = hx - xs, dcy = hy - ys;               // to the centre's pixel
  const V8f dnx = (hx + (left ? -one_f : one_f)) - xs;  // to the other column
  const V8f dny = (hy + (top ? -one_f : one_f)) - ys;
  const V8f scx = dcx * dcx, scy = dcy * dcy, snx = dnx * dnx, sny = dny * dny;
  // The other column's pixel in the centre's row (h), the other row's in the
  // centre's column (v). |dcx| <= 1/2 <= |dnx| (rounding keeps the order),
  // so the diagonal pixel is covered only if both are: three or more pixels.
  const V8i th = snx + scy <= r2, tv = scx + sny <= r2;
  // Drawn here when the centre's pixel is at most one pixel outside the
  // image (the 2 x 2 then lies in the image and its margin); a centre
  // further out covers no pixel of the image below kNearRadius. A centre
  // left of or above -1 is clamped to -1 by floor_lanes_f: its 2 x 2 lies in
  // the margin, its distances are from the true centre (too far for any
  // pixel of the image), so it writes only margin slots; one clamped to
  // 65537 is never drawn here (images are at most 65536 wide).
  const V8i cx = __builtin_convertvector(fcx, V8i), cy = __builtin_convertvector(fcy, V8i);
  const V8i one = splat_of(1);
  const V8i ring = (fcx <= splat_of(float(c.width))) & (fcy <= splat_of(float(c.height)));
  const V8i near = r < splat_of(kNearRadius);
  const V8i drawn = valid & near & ring;
  // KeyGrid::at(cx, cy), in unsigned arithmetic (it wraps where not drawn).
  const KeyGrid g{c.width, c.height};
  const std::uint32_t stride = std::uint32_t(g.stride());
  const V8u centre = (V8u)cy * stride + ((V8u)cx + std::uint32_t(g.at(0, 0)));
  const V8u ox = (V8u)(left | one);  // -1 or +1
  const V8u oy = top ? V8u{} - stride : V8u{} + stride;
  const V8u pad0 = std::uint32_t(g.pad()) + V8u{0, 1, 2, 3, 4, 5, 6, 7}, pad1 = pad0 + 8u;
  Lanes out;
  out.z = e.z;
  out.x = xs;
  out.y = ys;
  out.r = r;
  out.slot0 = drawn ? centre : pad0;
  out.second = drawn & (th | tv);
  out.second_pixel = th ? centre + ox : centre + oy;
  out.slot1 = out.second ? out.second_pixel : pad1;
  // A larger disc, or three or four pixels: splat_disc (which covers the
  // same pixels as the tests above, so writing two of them again changes
  // nothing).
  out.general = (V8u)(valid & (~near | (th & tv))) & 1u;
  return out;
}

template <int kVariant>
TSUBU_SPLAT_INLINE Lanes project_lanes(const SplatFrame& f, const glm::vec3* q, const float* sizes,
                                       int p, int n) {
  return slot_lanes<kVariant>(f.cam, centre_lanes<kVariant>(f, q, sizes, p, n));
}

template <int kVariant>
TSUBU_SPLAT_INLINE void project_loop(const SplatFrame& f, const glm::vec3* q, const float* sizes,
                                     int n, ProjectedBlock& out) {
  // A local copy: the stores into `out` cannot alias it, so its fields need
  // not be loaded again for every eight particles.
  const SplatFrame local = f;
  for (int p = 0; p < n; p += kLanes) {
    const Lanes l = project_lanes<kVariant>(local, q, sizes, p, n);
    std::memcpy(out.slot0 + p, &l.slot0, sizeof l.slot0);
    std::memcpy(out.slot1 + p, &l.slot1, sizeof l.slot1);
    std::memcpy(out.general + p, &l.general, sizeof l.general);
    std::memcpy(out.zbits + p, &l.z, sizeof l.z);
    std::memcpy(out.x + p, &l.x, sizeof l.x);
    std::memcpy(out.y + p, &l.y, sizeof l.y);
    std::memcpy(out.r + p, &l.r, sizeof l.r);
  }
}

template <int kVariant>
void project_default(const SplatFrame& f, const glm::vec3* q, const float* sizes, int n,
                     ProjectedBlock& out) {
  project_loop<kVariant>(f, q, sizes, n, out);
}

template <int kVariant>
__attribute__((target("avx2"))) void project_avx2(const SplatFrame& f, const glm::vec3* q,
                                                  const float* sizes, int n, ProjectedBlock& out) {
  project_loop<kVariant | kVarAvx2>(f, q, sizes, n, out);
}

// The rare discs of eight particles (splat_loop): projected again, so that
// the common path keeps nothing of them past its branch.
template <int kVariant>
TSUBU_SPLAT_INLINE void splat_rare_lanes(const SplatFrame& f, const glm::vec3* q,
                                         const float* sizes, int p, int n, const std::uint32_t* id,
                                         std::uint64_t* keys) {
  const Lanes l = project_lanes<kVariant>(f, q, sizes, p, n);
  const KeyGrid grid{f.cam.width, f.cam.height};
  for (int i = 0; i < std::min(kLanes, n - p); ++i)
    if (l.general[i]) {
      const std::uint64_t key = std::uint64_t(std::bit_cast<std::uint32_t>(l.z[i])) << 32 | id[i];
      splat_disc(l.x[i], l.y[i], l.r[i], key, grid, keys);
    }
}

template <int kVariant>
__attribute__((noinline)) void splat_rare_default(const SplatFrame& f, const glm::vec3* q,
                                                  const float* sizes, int p, int n,
                                                  const std::uint32_t* id, std::uint64_t* keys) {
  splat_rare_lanes<kVariant>(f, q, sizes, p, n, id, keys);
}

template <int kVariant>
__attribute__((noinline, target("avx2"))) void splat_rare_avx2(const SplatFrame& f,
                                                               const glm::vec3* q,
                                                               const float* sizes, int p, int n,
                                                               const std::uint32_t* id,
                                                               std::uint64_t* keys) {
  splat_rare_lanes<kVariant>(f, q, sizes, p, n, id, keys);
}

// The splat of drawing positions [j0, j1): blocks of 256 particles
// (gathered in drawing order for one big set), each in three passes: the
// centres (the transform and the divisions), the pixels (the candidate
// tests, the slots and the keys), the key writes. One group of eight's work
// is one dependency chain of ~90 cycles and ~280 instructions, so with all
// of it in one loop the processor's reorder window held little more than
// one group at a time: the time per group was its latency. Each pass's
// chains are a third as long, and its groups overlap.
template <int kVariant>
TSUBU_SPLAT_INLINE void splat_loop(const SplatFrame& f, std::uint64_t j0, std::uint64_t j1,
                                   std::uint64_t* keys) {
  constexpr int kBlock = ProjectedBlock::kSize;
  constexpr bool kSizes = kVariant & kVarSizes, kAvx2 = kVariant & kVarAvx2;
  const SplatFrame local = f;  // as in project_loop
  glm::vec3 q[kBlock];
  float sz[kBlock];
  alignas(32) std::uint32_t id[kBlock] = {};
  alignas(32) float cz[kBlock], cx[kBlock], cy[kBlock], cr[kBlock];
  alignas(32) std::int32_t cv[kBlock];
  alignas(32) std::uint32_t s0[kBlock], s1[kBlock + kLanes], k1[kBlock + kLanes];
  alignas(32) std::uint64_t kk[kBlock];
  // Where lane i's key is in kk: the keys of eight are built lanes 0, 1, 4,
  // 5, then 2, 3, 6, 7.
  const V8u kKeyAt = {0, 1, 4, 5, 2, 3, 6, 7};
  for (std::uint64_t j = j0; j < j1; j += kBlock) {
    const int n = int(std::min<std::uint64_t>(kBlock, j1 - j));
    const glm::vec3* qp = local.positions + j;
    const float* sp = kSizes ? local.sizes + j : nullptr;
    if (local.order) {
      // One big set: this pass's particles gathered in drawing order.
      for (int p = 0; p < n; ++p) {
        id[p] = local.order[j + std::uint64_t(p)];
        q[p] = local.positions[id[p]];
        if constexpr (kSizes) sz[p] = local.sizes[id[p]];
      }
      qp = q;
      sp = kSizes ? sz : nullptr;
    } else {
      for (int p = 0; p < n; p += kLanes) {
        const V8u ids = V8u{0, 1, 2, 3, 4, 5, 6, 7} + std::uint32_t(j + std::uint64_t(p));
        std::memcpy(id + p, &ids, sizeof ids);
      }
    }
    auto centres = [&](int p, int end) __attribute__((always_inline)) {
      const Centres e = centre_lanes<kVariant>(local, qp, sp, p, end);
      std::memcpy(cz + p, &e.z, sizeof e.z);
      std::memcpy(cx + p, &e.x, sizeof e.x);
      std::memcpy(cy + p, &e.y, sizeof e.y);
      std::memcpy(cr + p, &e.r, sizeof e.r);
      std::memcpy(cv + p, &e.valid, sizeof e.valid);
    };
    int full = 0;  // whole groups of eight with no test of the lanes past n
    for (; full + kLanes <= n; full += kLanes) centres(full, full + kLanes);
    if (full < n) centres(full, n);
    int seconds = 0;
    for (int p = 0; p < n; p += kLanes) {
      Centres e;
      std::memcpy(&e.z, cz + p, sizeof e.z);
      std::memcpy(&e.x, cx + p, sizeof e.x);
      std::memcpy(&e.y, cy + p, sizeof e.y);
      std::memcpy(&e.r, cr + p, sizeof e.r);
      std::memcpy(&e.valid, cv + p, sizeof e.valid);
      const Lanes l = slot_lanes<kVariant>(local.cam, e);
      std::memcpy(s0 + p, &l.slot0, sizeof l.slot0);
      // The second pixels, of the few discs that have one: a list of slots
      // and key positions.
      seconds += compact_lanes<kAvx2>(l.second, l.second_pixel, kKeyAt + std::uint32_t(p),
                                      s1 + seconds, k1 + seconds);
      // The eight keys (depth bits << 32) | id, built in two vectors by
      // interleaving inside each 128-bit half (kKeyAt).
      V8u iv;
      std::memcpy(&iv, id + p, sizeof iv);  // lanes past n: whatever id holds (never drawn)
      const V8u zv = (V8u)l.z;
      const V8u klo = __builtin_shuffle(iv, zv, V8u{0, 8, 1, 9, 4, 12, 5, 13});
      const V8u khi = __builtin_shuffle(iv, zv, V8u{2, 10, 3, 11, 6, 14, 7, 15});
      std::memcpy(kk + p, &klo, sizeof klo);
      std::memcpy(kk + p + 4, &khi, sizeof khi);
      // A disc of three or four pixels, or a larger one, is rare: one
      // branch for the eight.
      if (any_lane<kAvx2>(l.general)) [[unlikely]]
        (kAvx2 ? splat_rare_avx2<kVariant> : splat_rare_default<kVariant>)(local, qp, sp, p, n,
                                                                           id + p, keys);
    }
    // A key write per particle whatever it covers (a pad slot where none):
    // no branch on the pixel count. Lanes past n write only pad slots.
    for (int p = 0; p < n; p += kLanes) {
#pragma GCC unroll 8
      for (int i = 0; i < kLanes; ++i) {
        const std::uint64_t k = kk[std::uint32_t(p) + kKeyAt[i]];
        std::uint64_t& k0 = keys[s0[p + i]];
        k0 = k < k0 ? k : k0;
      }
    }
    for (int i = 0; i < seconds; ++i) {
      std::uint64_t& k = keys[s1[i]];
      k = kk[k1[i]] < k ? kk[k1[i]] : k;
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
  splat_loop<kVariant | kVarAvx2>(f, j0, j1, keys);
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
