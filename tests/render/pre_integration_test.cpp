// PreIntegration's forms for the exact frame's four lanes: the zero runs in
// raw values, the sweeps in lanes, the branch-free clamp and colour index,
// each against the form it replaces, bit for bit; and the walk in lanes'
// optional batch of segments.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <type_traits>
#include <utility>
#include <vector>

#include "render/pre_integration.hpp"
#include "render/tet_packet.hpp"
#include "render/tet_volume_frame.hpp"
#include "tet_test_meshes.hpp"
#include "tsubu/core/random.hpp"

namespace tsubu {
namespace {

TransferFunction plateau_tf() {
  return TransferFunction(
      {{0.0f, {0.0f, 0.0f, 0.6f}}, {0.5f, {0.1f, 0.9f, 0.2f}}, {1.0f, {1.0f, 0.1f, 0.0f}}},
      {{0.0f, 0.0f}, {0.4f, 0.0f}, {0.5f, 0.08f}, {0.6f, 0.0f}, {0.8f, 0.0f}, {1.0f, 0.5f}});
}

std::uint32_t bits(float x) {
  return std::bit_cast<std::uint32_t>(x);
}

// Values a frame's segments take: the raw values of the table's nodes and
// their neighbours, the bounds of the runs in raw values and theirs, values
// beyond the range, zeros, infinities and a NaN.
std::vector<float> probe_values(const detail::PreIntegration::ValueRuns& runs, int n) {
  std::vector<float> v = {0.0f, -0.0f, INFINITY, -INFINITY, NAN, 1e30f, -1e30f};
  const auto near = [&](float x) {
    if (!std::isfinite(x)) return;
    v.push_back(x);
    v.push_back(std::nextafter(x, -INFINITY));
    v.push_back(std::nextafter(x, INFINITY));
  };
  for (int k = 0; k < n; ++k) near(runs.offset + (float(k) / float(n - 1)) / runs.scale);
  for (std::size_t i = 0; i < runs.lo.size(); ++i) near(runs.lo[i]), near(runs.hi[i]);
  return v;
}

// A raw value v lies in the raw-value run of interval i exactly when its
// normalised value lies in the table's run (zero_run's bounds, got from an
// End of that interval), for frames with several offsets and scales.
TEST(PreIntegration, ValueRunsHoldTheValuesWhoseNormalisedValueIsInTheRun) {
  const TransferFunction tf = plateau_tf();
  const detail::PreIntegration table(tf, 0.01f, 0.02f);
  const int n = int(tf.opacity_table().size());
  std::size_t checked = 0, inside = 0;
  for (const auto& [offset, scale] : std::vector<std::pair<float, float>>{
           {0.0f, 1.0f}, {-0.73f, 1.0f / 1.37f}, {1e6f, 1e-3f}, {-3.0f, 7.0f}, {0.1f, 3e5f}}) {
    const detail::PreIntegration::ValueRuns runs = table.value_runs(offset, scale);
    const std::vector<float> values = probe_values(runs, n);
    for (int i = 0; i + 1 < n; ++i) {
      detail::PreIntegration::End e;
      table.set_end(e, (float(i) + 0.5f) / float(n - 1));
      ASSERT_EQ(e.i, i);
      float lo, hi;
      table.zero_run(e, lo, hi);
      for (const float v : values) {
        const float u = runs.normalize(v);
        const bool want = u >= lo && u < hi,
                   got = v >= runs.lo[std::size_t(i)] && v < runs.hi[std::size_t(i)];
        ASSERT_EQ(got, want) << "offset " << offset << " scale " << scale << " interval " << i
                             << " v " << v << " u " << u;
        ++checked;
        inside += want;
      }
    }
  }
  EXPECT_GT(checked, 100000u);
  EXPECT_GT(inside, 10000u);
  // No runs where the normalisation is not monotone (a zero or infinite scale).
  for (const float scale : {0.0f, INFINITY, -1.0f}) {
    const auto runs = table.value_runs(0.0f, scale);
    for (std::size_t i = 0; i < runs.lo.size(); ++i) ASSERT_FALSE(runs.lo[i] < runs.hi[i]);
  }
}

// Eight lanes of chains of joined segments in raw values, each lane's
// segments taken either four lanes at once (take_zero_runs on lanes 0-3 and
// 4-7, where it takes them) or one by one (segment): the colour and opacity
// of Sweep::segment and of the table's own segment on the normalised values,
// bit for bit; and the same with mean_extinction against Sweep's.
TEST(PreIntegration, SweepLanesGiveTheSweepsSegments) {
  const TransferFunction tf = plateau_tf();
  const detail::PreIntegration table(tf, 0.01f, 0.02f);
  const int n = int(tf.opacity_table().size());
  const detail::PreIntegration::ValueRuns runs = table.value_runs(-0.73f, 1.0f / 1.37f);
  const std::vector<float> values = probe_values(runs, n);
  // Colour and opacity (segment), then the mean extinction alone.
  for (const bool extinction : {false, true}) {
    detail::PreIntegration::SweepLanes lanes(table, runs);
    constexpr int kL = detail::PreIntegration::SweepLanes::kLanes;
    static_assert(kL == 8);
    std::vector<detail::PreIntegration::Sweep> sweeps(kL, detail::PreIntegration::Sweep(table));
    float last[kL] = {};
    std::size_t taken = 0, took_high = 0, one_by_one = 0, nonempty = 0;
    for (std::uint32_t step = 0; step < 40000; ++step) {
      const RandomStream rng(21, 0, step, 0);
      alignas(16) float v0[kL], v1[kL];
      for (int l = 0; l < kL; ++l) {
        if (step % 61 == std::uint32_t(l) * 7) {  // a new ray in the lane
          lanes.reset(l);
          sweeps[std::size_t(l)] = detail::PreIntegration::Sweep(table);
        }
        const float r = rng.uniform(std::uint64_t(l), 0), q = rng.uniform(std::uint64_t(l), 1);
        float next;
        if (r < 0.6f)  // a small step (most of a walk's)
          next = last[l] + 0.02f * (q - 0.5f);
        else if (r < 0.9f)
          next = values[std::size_t(q * float(values.size())) % values.size()];
        else
          next = 2.0f * q - 1.0f;
        if (!std::isfinite(next) && std::isfinite(last[l]) && r < 0.6f) next = 0.5f;
        // Now and then a segment that does not join the last.
        v0[l] = rng.uniform(std::uint64_t(l), 2) < 0.05f
                    ? 2.0f * rng.uniform(std::uint64_t(l), 3) - 1.0f
                    : last[l];
        v1[l] = next;
        last[l] = next;
      }
      const int candidates = int(rng.uniform(9, 0) * 256.0f) & 255;
#if defined(__SSE2__)
      int took = 0;
      for (int h = 0; h < kL; h += 4) {
        const int c = candidates >> h;
        const __m128i mask = _mm_setr_epi32(-(c & 1), -(c >> 1 & 1), -(c >> 2 & 1), -(c >> 3 & 1));
        const int half = lanes.take_zero_runs(h, mask, _mm_load_ps(v0 + h), _mm_load_ps(v1 + h));
        ASSERT_EQ(half & ~15, 0);
        took |= half << h;
      }
      ASSERT_EQ(took & ~candidates, 0);
#else
      const int took = 0;
#endif
      for (int l = 0; l < kL; ++l) {
        const float len = 0.001f + 0.05f * rng.uniform(std::uint64_t(l), 4);
        const float u0 = runs.normalize(v0[l]), u1 = runs.normalize(v1[l]);
        if (extinction) {  // the stochastic pass's use: the mean extinction alone
          const float want = sweeps[std::size_t(l)].mean_extinction(u0, u1);
          float got = 0.0f, gu0 = u0, gu1 = u1;
          if (took >> l & 1)
            ++taken, took_high += l >= 4;
          else
            got = lanes.mean_extinction(l, v0[l], v1[l], gu0, gu1), ++one_by_one;
          ASSERT_EQ(bits(got), bits(want)) << "step " << step << " lane " << l;
          ASSERT_EQ(bits(gu0), bits(u0));
          if (want > 0.0f) {
            ASSERT_EQ(bits(gu1), bits(u1));
          }
          nonempty += want > 0.0f;
          continue;
        }
        const glm::vec4 want = sweeps[std::size_t(l)].segment(u0, u1, len);
        const glm::vec4 direct = table.segment(u0, u1, len);
        glm::vec4 got(0.0f);
        if (took >> l & 1) {
          ++taken, took_high += l >= 4;
        } else {
          got = lanes.segment(l, v0[l], v1[l], len);
          ++one_by_one;
        }
        for (int c = 0; c < 4; ++c) {
          ASSERT_EQ(bits(got[c]), bits(want[c])) << "step " << step << " lane " << l << " v0 "
                                                 << v0[l] << " v1 " << v1[l] << " channel " << c;
          ASSERT_EQ(bits(direct[c]), bits(want[c]));
        }
        nonempty += want.a > 0.0f;
      }
    }
#if defined(__SSE2__)
    EXPECT_GT(taken, 40000u);
    EXPECT_GT(took_high, 20000u);
#endif
    EXPECT_GT(one_by_one, 80000u);
    EXPECT_GT(nonempty, 40000u);
  }
}

#if defined(__x86_64__)
// The zero-run batch in both forms, TetZeroRunLanes::take on lanes 0-3 and
// 4-7 (SSE2) and take8 on all eight (AVX2), on the same lanes' chains of
// segments: the same lanes taken, bit for bit, and the same sweeps after
// (the segments neither takes, given to each one's mean_extinction, give the
// same bits). The segments' bounds hit the rays' [t_min, t_max] exactly, run
// backwards, are empty or NaN; the values hit the runs' bounds exactly.
TEST(PreIntegration, SweepLanesTakeTheSameInBothForms) {
  if (!__builtin_cpu_supports("avx2")) GTEST_SKIP() << "the CPU has no AVX2";
  const TransferFunction tf = plateau_tf();
  const detail::PreIntegration table(tf, 0.01f, 0.02f);
  const int n = int(tf.opacity_table().size());
  const detail::PreIntegration::ValueRuns runs = table.value_runs(-0.73f, 1.0f / 1.37f);
  const std::vector<float> values = probe_values(runs, n);
  constexpr int kL = detail::TetZeroRunLanes::kLanes;
  static_assert(kL == 8);
  detail::TetZeroRunLanes halves{detail::PreIntegration::SweepLanes(table, runs)},
      wide{detail::PreIntegration::SweepLanes(table, runs)};
  float last_v[kL] = {}, last_t[kL] = {}, t_min[kL] = {}, t_max[kL] = {};
  std::size_t taken = 0, taken_high = 0, left = 0, nonempty = 0, refused = 0;
  for (std::uint32_t step = 0; step < 60000; ++step) {
    const RandomStream rng(24, 0, step, 0);
    alignas(32) float t0[kL], t1[kL], v0[kL], v1[kL];
    for (int l = 0; l < kL; ++l) {
      const auto u = [&](int k) { return rng.uniform(std::uint64_t(l), std::uint32_t(k)); };
      if (step % 53 == std::uint32_t(l) * 5) {  // a new ray in the lane
        t_min[l] = u(0), t_max[l] = t_min[l] + 2.0f * u(1);
        const bool plain = u(2) < 0.85f;
        halves.begin(l, t_min[l], t_max[l], plain), wide.begin(l, t_min[l], t_max[l], plain);
        last_t[l] = t_min[l] - 0.1f * u(3);
      }
      const float r = u(4), q = u(5), p = u(6);
      v0[l] = u(7) < 0.05f ? 2.0f * u(8) - 1.0f : last_v[l];
      if (r < 0.6f)  // a small step (most of a walk's)
        v1[l] = last_v[l] + 0.02f * (q - 0.5f);
      else if (r < 0.9f)
        v1[l] = values[std::size_t(q * float(values.size())) % values.size()];
      else
        v1[l] = 2.0f * q - 1.0f;
      if (!std::isfinite(v1[l]) && std::isfinite(last_v[l]) && r < 0.6f) v1[l] = 0.5f;
      last_v[l] = v1[l];
      t0[l] = last_t[l];
      if (p < 0.80f)
        t1[l] = t0[l] + 0.05f * u(9);
      else if (p < 0.86f)
        t1[l] = t_max[l];
      else if (p < 0.90f)
        t0[l] = t_min[l], t1[l] = t0[l] + 0.01f * u(9);
      else if (p < 0.94f)
        t1[l] = t0[l];
      else if (p < 0.97f)
        t1[l] = t0[l] - 0.01f;
      else
        t1[l] = p < 0.985f ? NAN : std::nextafter(t_max[l], INFINITY);
      last_t[l] = std::isfinite(t1[l]) ? t1[l] : t0[l];
    }
    const int mask = rng.uniform(9, 0) < 0.7f ? 255 : int(rng.uniform(9, 1) * 256.0f) & 255;
    const int want = halves.take(0, mask & 15, t0, t1, v0, v1) |
                     halves.take(4, mask >> 4 & 15, t0 + 4, t1 + 4, v0 + 4, v1 + 4) << 4;
    const int got = wide.take8(mask, t0, t1, v0, v1);
    ASSERT_EQ(got, want) << "step " << step << " mask " << mask;
    ASSERT_EQ(want & ~mask, 0);
    for (int l = 0; l < kL; ++l) {
      if (want >> l & 1) {
        ++taken, taken_high += l >= 4;
        continue;
      }
      refused += mask >> l & 1;
      float a0, a1, b0, b1;
      const float a = halves.sweeps.mean_extinction(l, v0[l], v1[l], a0, a1);
      const float b = wide.sweeps.mean_extinction(l, v0[l], v1[l], b0, b1);
      ASSERT_EQ(bits(a), bits(b)) << "step " << step << " lane " << l;
      ASSERT_EQ(bits(a0), bits(b0));
      ASSERT_EQ(bits(a1), bits(b1));
      ++left, nonempty += a > 0.0f;
    }
  }
  EXPECT_GT(taken, 35000u);
  EXPECT_GT(taken_high, 17000u);
  EXPECT_GT(refused, 300000u);
  EXPECT_GT(nonempty, 250000u);
  EXPECT_GT(left, 400000u);
}
#endif

#if defined(__x86_64__)
// The whole segments the zero-run batch leaves, in AVX2 lanes
// (TetZeroRunLanes::take_segments8, SweepLanes::segments8) against the
// scalar form the exact frame used for them (take8, then SweepLanes::segment
// with FmaExp lane by lane), bit for bit: every whole lane taken, the same
// colour and opacity where the scalar form gives opacity > 0 (and drawn
// exactly there), and sweeps that give the same after (the segments neither
// takes, given to both). Values on the table's nodes and one ulp off, one
// table step apart exactly (a table of 257 entries, h = 1/256, so that the
// step between Simpson's rule and C's difference is hit), equal, both
// beyond [0, 1], infinite and NaN; lengths 0, tiny, long (depth past 88), NaN.
__attribute__((target("avx2,fma"))) glm::vec4 scalar_segment(
    detail::PreIntegration::SweepLanes& sweeps, int l, float v0, float v1, float length) {
  return sweeps.segment(l, v0, v1, length, detail::FmaExp{});
}

// Eight lanes' chains of segments (the inputs of the tests below), on two
// tables (256 entries with a raw-value normalisation, 257 with the identity):
// for each step, check(scalar, lanes, mask, t0, t1, v0, v1, whole, step),
// scalar and lanes two TetZeroRunLanes that have seen the same, whole the
// lanes in mask the batch may take whole.
template <class Check>
void lane_chains(Check&& check) {
  constexpr int kL = detail::TetZeroRunLanes::kLanes;
  static_assert(kL == 8);
  for (const int resolution : {256, 257}) {
    const TransferFunction tf(
        {{0.0f, {0.0f, 0.0f, 0.6f}}, {0.5f, {0.1f, 0.9f, 0.2f}}, {1.0f, {1.0f, 0.1f, 0.0f}}},
        {{0.0f, 0.0f}, {0.4f, 0.0f}, {0.5f, 0.08f}, {0.6f, 0.0f}, {0.8f, 0.0f}, {1.0f, 0.5f}},
        resolution);
    const detail::PreIntegration table(tf, 0.01f, 0.02f);
    const int n = int(tf.opacity_table().size());
    const detail::PreIntegration::ValueRuns runs =
        resolution == 257 ? table.value_runs(0.0f, 1.0f) : table.value_runs(-0.73f, 1.0f / 1.37f);
    std::vector<float> values = probe_values(runs, n);
    values.insert(values.end(), {-0.5f, -2.0f, 1.5f, 3.0f, 0.45f, 0.55f, 0.9f});
    const float h = 1.0f / float(n - 1);  // one table step in u (exact for 257)
    detail::TetZeroRunLanes scalar{detail::PreIntegration::SweepLanes(table, runs)},
        lanes{detail::PreIntegration::SweepLanes(table, runs)};
    float last_v[kL] = {}, last_t[kL] = {}, t_min[kL] = {}, t_max[kL] = {};
    bool plain[kL] = {};
    for (std::uint32_t step = 0; step < 60000; ++step) {
      const RandomStream rng(25, std::uint32_t(resolution), step, 0);
      alignas(32) float t0[kL], t1[kL], v0[kL], v1[kL];
      for (int l = 0; l < kL; ++l) {
        const auto u = [&](int k) { return rng.uniform(std::uint64_t(l), std::uint32_t(k)); };
        if (step % 47 == std::uint32_t(l) * 5) {  // a new ray in the lane
          t_min[l] = u(0), t_max[l] = t_min[l] + 3.0f * u(1);
          plain[l] = u(2) < 0.9f;
          scalar.begin(l, t_min[l], t_max[l], plain[l]),
              lanes.begin(l, t_min[l], t_max[l], plain[l]);
          last_t[l] = t_min[l];
          last_v[l] = values[std::size_t(u(3) * float(values.size())) % values.size()];
        }
        const float r = u(4), q = u(5), p = u(6);
        v0[l] = u(7) < 0.05f ? 2.0f * u(8) - 1.0f : last_v[l];
        const float v = runs.normalize(last_v[l]);
        if (r < 0.4f)  // a small step (most of a walk's)
          v1[l] = last_v[l] + 0.05f * (q - 0.5f);
        else if (r < 0.55f)  // one table step (in u: exact where the runs are the identity)
          v1[l] = resolution == 257 ? (q < 0.5f ? v + h : v - h) : last_v[l] + (q - 0.5f) * h;
        else if (r < 0.62f)
          v1[l] = last_v[l];
        else if (r < 0.67f)  // a node, or one ulp next to it
          v1[l] = std::nextafter(std::round(q * float(n - 1)) * h, q < 0.3f ? -1.0f : 2.0f);
        else if (r < 0.9f)
          v1[l] = values[std::size_t(q * float(values.size())) % values.size()];
        else
          v1[l] = 4.0f * q - 1.5f;
        if (resolution == 257 && r < 0.67f && u(10) < 0.5f)  // on the table's grid
          v0[l] = last_v[l] = std::round(v * float(n - 1)) * h,
          v1[l] = std::round(runs.normalize(v1[l]) * float(n - 1)) * h + (u(11) < 0.5f ? h : 0.0f);
        last_v[l] = v1[l];
        t0[l] = last_t[l];
        if (p < 0.70f)
          t1[l] = t0[l] + 0.05f * u(9);
        else if (p < 0.76f)
          t1[l] = t0[l] + 1e-6f * u(9);
        else if (p < 0.82f)
          t1[l] = t0[l] + 40.0f * u(9);  // opaque: the depth beyond 88
        else if (p < 0.86f)
          t1[l] = t_max[l];
        else if (p < 0.90f)
          t1[l] = t0[l];  // zero length
        else if (p < 0.94f)
          t0[l] = t_min[l], t1[l] = t0[l] + 0.01f * u(9);
        else if (p < 0.97f)
          t1[l] = std::nextafter(t_max[l], INFINITY);
        else
          t1[l] = NAN;
        last_t[l] = std::isfinite(t1[l]) && t1[l] < t_max[l] ? t1[l] : t_min[l];
      }
      const int mask = rng.uniform(9, 0) < 0.7f ? 255 : int(rng.uniform(9, 1) * 256.0f) & 255;
      // The scalar form: take8, then segment() for the other whole lanes.
      int whole = 0;
      for (int l = 0; l < kL; ++l)
        whole |= int((mask >> l & 1) && t1[l] > t0[l] && t0[l] >= t_min[l] && t1[l] <= t_max[l] &&
                     plain[l])
                 << l;
      check(scalar, lanes, mask, t0, t1, v0, v1, whole, step);
      if (::testing::Test::HasFatalFailure()) return;
    }
  }
}

TEST(PreIntegration, SegmentsInLanesAreTheSweepsSegments) {
  if (!detail::fma_exp()) GTEST_SKIP() << "the CPU has no FMA and AVX2";
  constexpr int kL = detail::TetZeroRunLanes::kLanes;
  std::size_t drawn_total = 0, whole_total = 0, empty_total = 0, left_total = 0;
  lane_chains([&](detail::TetZeroRunLanes& scalar, detail::TetZeroRunLanes& lanes, int mask,
                  const float* t0, const float* t1, const float* v0, const float* v1, int whole,
                  std::uint32_t step) {
    const int empty = scalar.take8(mask, t0, t1, v0, v1);
    ASSERT_EQ(empty & ~whole, 0);
    glm::vec4 c[kL];
    int drawn = -1;
    const int taken = lanes.take_segments8(mask, t0, t1, v0, v1, c, drawn);
    ASSERT_EQ(taken, whole) << "step " << step;
    ASSERT_EQ(drawn & ~whole, 0);
    for (int l = 0; l < kL; ++l) {
      if (whole >> l & 1) {
        ++whole_total;
        glm::vec4 want(0.0f);
        if (empty >> l & 1)
          ++empty_total;
        else
          want = scalar_segment(scalar.sweeps, l, v0[l], v1[l], t1[l] - t0[l]);
        ASSERT_EQ(drawn >> l & 1, int(want.a > 0.0f))
            << "step " << step << " lane " << l << " v0 " << v0[l] << " v1 " << v1[l] << " length "
            << t1[l] - t0[l] << " a " << want.a;
        if (!(want.a > 0.0f)) continue;
        ++drawn_total;
        for (int k = 0; k < 4; ++k)
          ASSERT_EQ(bits(c[l][k]), bits(want[k]))
              << "step " << step << " lane " << l << " v0 " << v0[l] << " v1 " << v1[l]
              << " length " << t1[l] - t0[l] << " channel " << k;
        continue;
      }
      // Neither takes it: both sweeps give it the same (their states agree).
      const float len = t1[l] - t0[l];
      const glm::vec4 a = scalar_segment(scalar.sweeps, l, v0[l], v1[l], len),
                      b = scalar_segment(lanes.sweeps, l, v0[l], v1[l], len);
      for (int k = 0; k < 4; ++k)
        ASSERT_EQ(bits(a[k]), bits(b[k])) << "step " << step << " lane " << l << " channel " << k;
      ++left_total;
    }
  });
  EXPECT_GT(whole_total, 400000u);
  EXPECT_GT(empty_total, 40000u);
  EXPECT_GT(drawn_total, 150000u);
  EXPECT_GT(left_total, 150000u);
}

// The stochastic pass's rejection before the mean extinction
// (SweepLanes::bounds8 and may_reach, after take8) against take8 and mean_extinction
// lane by lane: where it rejects, tau is 0 or xi >= tau L (and the segment
// is taken); where it does not, mean_extinction on its sweep gives the same
// bits; the sweeps give the same after. xi near tau L (within 2^-16 either side, one
// ulp, equal) as well as uniform. And the bound itself: never below the mean
// extinction of two ends, for all pairs of values on and next to nodes, and
// bounds8's entries in lanes those of extinction_bound.
TEST(PreIntegration, BoundRejectsWhereTheMeanExtinctionRejects) {
  if (!__builtin_cpu_supports("avx2")) GTEST_SKIP() << "the CPU has no AVX2";
  constexpr int kL = detail::TetZeroRunLanes::kLanes;
  std::size_t rejected = 0, reached = 0, near = 0, left = 0, cached = 0;
  lane_chains([&](detail::TetZeroRunLanes& scalar, detail::TetZeroRunLanes& lanes, int mask,
                  const float* t0, const float* t1, const float* v0, const float* v1, int whole,
                  std::uint32_t step) {
    // The sweeps' states are caches of their last ends; the zero run after
    // an end that is not finite may differ (no interval to take it from),
    // so one may take a segment as empty that the other computes: as 0.
    const int empty = scalar.take8(mask, t0, t1, v0, v1);
    int whole_lanes = -1;
    const int lanes_empty = lanes.take8(mask, t0, t1, v0, v1, whole_lanes);
    ASSERT_EQ(whole_lanes, whole);
    const RandomStream rng(31, 0, step, 0);
    detail::PreIntegration::SweepLanes::Bounds8 bounds;
    lanes.sweeps.bounds8(v0, v1, bounds);
    for (int l = 0; l < kL; ++l) {
      const bool scalar_took = (empty >> l & 1) != 0;
      if (scalar_took && (lanes_empty >> l & 1)) continue;
      float a0 = 0.0f, a1 = 0.0f, b0, b1;
      const float tau = scalar_took ? 0.0f : scalar.sweeps.mean_extinction(l, v0[l], v1[l], a0, a1);
      if (lanes_empty >> l & 1) {
        ASSERT_FALSE(tau > 0.0f) << "step " << step << " lane " << l;
        ++cached;
        continue;
      }
      if (!(whole >> l & 1)) {
        ASSERT_EQ(bits(lanes.sweeps.mean_extinction(l, v0[l], v1[l], b0, b1)), bits(tau));
        ++left;
        continue;
      }
      const float len = t1[l] - t0[l], optical = tau * len, r = rng.uniform(std::uint64_t(l), 0);
      float xi = rng.uniform(std::uint64_t(l), 1);
      if (r < 0.5f && optical < 1.0f) {
        xi = r < 0.1f   ? optical
             : r < 0.2f ? std::nextafter(optical, 2.0f)
             : r < 0.3f ? std::nextafter(optical, -1.0f)
                        : optical * (1.0f + 0x1p-16f * (4.0f * r - 1.0f));
        ++near;
      }
      if (!lanes.sweeps.may_reach(l, bounds, v1[l], len, xi)) {
        ASSERT_FALSE(tau > 0.0f && xi < optical)
            << "step " << step << " lane " << l << " v0 " << v0[l] << " v1 " << v1[l] << " tau "
            << tau << " length " << len;
        ++rejected;
        continue;
      }
      ++reached;
      ASSERT_EQ(bits(lanes.sweeps.mean_extinction(l, v0[l], v1[l], b0, b1)), bits(tau))
          << "step " << step << " lane " << l;
      if (scalar_took) continue;
      ASSERT_EQ(bits(b0), bits(a0));
      ASSERT_EQ(bits(b1), bits(a1));
    }
  });
  EXPECT_GT(rejected, 100000u);
  EXPECT_GT(reached, 50000u);
  EXPECT_GT(near, 50000u);
  EXPECT_GT(left, 150000u);

  for (const int resolution : {256, 257, 37}) {
    const TransferFunction tf(
        {{0.0f, {0.0f, 0.0f, 0.6f}}, {1.0f, {1.0f, 0.1f, 0.0f}}},
        {{0.0f, 0.0f}, {0.4f, 0.0f}, {0.5f, 0.08f}, {0.6f, 0.0f}, {0.8f, 0.0f}, {1.0f, 0.5f}},
        resolution);
    const detail::PreIntegration table(tf, 0.01f, 0.02f);
    const int n = int(tf.opacity_table().size());
    std::vector<float> us = {-1.0f, -0.0f, 1.5f, 1e30f, -1e30f};
    for (int k = 0; k < n; ++k) {
      const float node = float(k) / float(n - 1);
      us.insert(us.end(), {node, std::nextafter(node, -1.0f), std::nextafter(node, 2.0f)});
    }
    // bounds8's entries in lanes: extinction_bound's (the identity as the
    // runs' normalisation), and which ends are finite.
    const detail::PreIntegration::SweepLanes sweeps(table, table.value_runs(0.0f, 1.0f));
    us.insert(us.end(), {NAN, INFINITY, -INFINITY});
    for (const float a : us)
      for (std::size_t j = 0; j < us.size(); j += kL) {
        alignas(32) float v0[kL], v1[kL];
        for (int l = 0; l < kL; ++l) v0[l] = a, v1[l] = us[(j + std::size_t(l)) % us.size()];
        detail::PreIntegration::SweepLanes::Bounds8 b;
        sweeps.bounds8(v0, v1, b);
        for (int l = 0; l < kL; ++l) {
          const bool finite = std::isfinite(a) && std::isfinite(v1[l]);
          ASSERT_EQ(b.finite >> l & 1, int(finite)) << a << " " << v1[l];
          ASSERT_EQ(b.finite1 >> l & 1, int(std::isfinite(v1[l])));
          if (!finite) continue;
          const float bound = table.extinction_bound(table.interval(a), table.interval(v1[l]));
          ASSERT_EQ(bits(table.bound_of(b.ia[l], b.ib[l])), bits(bound)) << a << " " << v1[l];
          ASSERT_EQ(b.i1[l], table.interval(v1[l]));
          ASSERT_LE(table.mean_extinction(a, v1[l]), bound)
              << resolution << " " << a << " " << v1[l];
        }
      }
  }
}
#endif

// The branch-free clamp and the colour index of both ends in one register
// against std::clamp and the scalar form, bit for bit.
TEST(PreIntegration, ColourIndexMatchesTheScalarForm) {
  const detail::PreIntegration table(plateau_tf(), 0.01f, 0.02f, 37);
  std::vector<float> us = {0.0f, -0.0f, 1.0f, -1e-30f, 1e-30f, 2.0f, -2.0f, 1e30f, -1e30f};
  for (int k = 0; k < 37; ++k) {
    const float node = float(k) / 36.0f;
    us.insert(us.end(), {node, std::nextafter(node, -1.0f), std::nextafter(node, 2.0f)});
  }
  for (std::uint32_t k = 0; k < 4000; ++k)
    us.push_back(1.4f * RandomStream(22, 0, k, 0).uniform(0, 0) - 0.2f);
  for (const float u : us) {
    ASSERT_EQ(bits(detail::PreIntegration::clamp01(u)), bits(std::clamp(u, 0.0f, 1.0f))) << u;
  }
  ASSERT_TRUE(std::isnan(detail::PreIntegration::clamp01(NAN)));
  for (std::size_t a = 0; a < us.size(); a += 3)
    for (std::size_t b = 0; b < us.size(); b += 5) {
      const glm::vec4 got = table.mean_color4(us[a], us[b]),
                      want = table.mean_color4_scalar(us[a], us[b]);
      for (int c = 0; c < 4; ++c) ASSERT_EQ(bits(got[c]), bits(want[c])) << us[a] << " " << us[b];
    }
}

#if defined(__x86_64__)
// FmaExp against std::exp, bit for bit, where glibc takes its FMA form:
// every 97th float of [-88, 0] and the ends; below -88, 1 - exp(x) (which is
// all opacity_of_depth asks there).
__attribute__((target("avx2,fma"))) float fma_exp_of(float x) {
  return detail::FmaExp{}(x);
}

TEST(PreIntegration, FmaExpIsTheLibrarysExpf) {
  if (!detail::fma_exp()) GTEST_SKIP() << "the CPU has no FMA and AVX2";
  std::size_t compared = 0;
  const std::uint32_t last = bits(-88.0f);
  for (std::uint32_t b = bits(-0.0f);; b += 97) {
    const float x = std::bit_cast<float>(std::min(b, last));
    ASSERT_EQ(bits(fma_exp_of(x)), bits(std::exp(x))) << x;
    ++compared;
    if (b >= last) break;
  }
  for (const float x : {0.0f, -1e-30f, -0.03125f, -1.0f, -17.0f, -87.99f})
    ASSERT_EQ(bits(fma_exp_of(x)), bits(std::exp(x))) << x;
  for (const float x : {-88.5f, -100.0f, -103.9f, -104.0f, -1e30f, -INFINITY})
    ASSERT_EQ(bits(1.0f - fma_exp_of(x)), bits(1.0f - std::exp(x))) << x;
  EXPECT_GT(compared, 10000000u);
}
#endif

// The walk in lanes with a consumer that takes whole segments four lanes at
// once (on_segment.lanes): each ray gets the same segments, in the same
// order, as from a consumer without it, and lanes() is offered only whole
// segments of walking lanes; in every form of the walk (four lanes in SSE2
// or VEX, eight in AVX2: lanes 0-3 and 4-7 offered apart).
TEST(TetrahedraRenderer, LaneBatchGetsEachRaysSegmentsInOrder) {
  UnstructuredVolumeObject v = test::cube_of_tets(6);
  Array<float> values(v.values.size());
  for (std::size_t i = 0; i < values.size(); ++i) values[i] = std::sin(0.41f * float(i));
  v.values = values;
  const auto m = detail::prepare_tet_mesh(v);
  struct Ray {
    glm::vec3 o, d;
    float t_min, t_max;
  };
  std::vector<Ray> rays;
  for (std::uint64_t i = 0; i < 3000; ++i) {
    const glm::vec3 d = test::random_direction(i + 900);
    const RandomStream rng(23, 0, i, 0);
    const glm::vec3 p(rng.uniform(0, 0), rng.uniform(0, 1), rng.uniform(0, 2));
    Ray r{glm::vec3(glm::dvec3(1.2f * p - 0.1f - 2.0f * d) - m->origin), d, 0.0f, INFINITY};
    if (i % 4 == 1) r.t_min = 1.5f + 0.5f * p.x, r.t_max = 2.0f + p.y;  // clipped at both ends
    rays.push_back(r);
  }
  using Segments = std::vector<std::vector<detail::TetSegment>>;
  const auto walk = [&]<int Lanes, bool Wide>(std::integral_constant<int, Lanes>,
                                              std::bool_constant<Wide>, bool batch,
                                              std::size_t& batched) {
    Segments got(rays.size());
    int ray_of[detail::kTetWideLanes] = {-1, -1, -1, -1, -1, -1, -1, -1};
    struct Consumer {
      Segments& got;
      int* ray_of;
      const std::vector<Ray>& rays;
      bool batch;
      std::size_t& batched;
      std::size_t high = 0;  // batched in lanes 4-7
      bool operator()(int lane, const detail::TetSegment& s) {
        got[std::size_t(ray_of[lane])].push_back(s);
        return true;
      }
      int lanes(int first, int mask, const float* t0, const float* t1, const float* v0,
                const float* v1) {
        EXPECT_TRUE(first == 0 || first == 4) << first;
        EXPECT_EQ(mask & ~15, 0);
        int took = 0;
        for (int l = 0; l < 4; ++l) {
          if (!(mask >> l & 1)) continue;
          const int ray = ray_of[first + l];
          EXPECT_GE(ray, 0);
          if (ray < 0) continue;
          const Ray& r = rays[std::size_t(ray)];
          // Take the whole segments of odd steps (the others go one by one).
          if (!batch || !(t1[l] > t0[l] && t0[l] >= r.t_min && t1[l] <= r.t_max) ||
              got[std::size_t(ray)].size() % 2 == 0)
            continue;
          got[std::size_t(ray)].push_back(
              detail::TetSegment{got[std::size_t(ray)].back().cell, t0[l], t1[l], v0[l], v1[l]});
          took |= 1 << l;
          ++batched;
          high += first == 4;
        }
        return took;
      }
    };
    // Offering lanes8 too: the eight-lane walk's one call for all lanes.
    struct WideConsumer : Consumer {
      std::size_t wide = 0;  // lanes8 calls
      int lanes8(int mask, const float* t0, const float* t1, const float* v0, const float* v1) {
        EXPECT_EQ(mask & ~255, 0);
        ++wide;
        return this->lanes(0, mask & 15, t0, t1, v0, v1) |
               this->lanes(4, mask >> 4 & 15, t0 + 4, t1 + 4, v0 + 4, v1 + 4) << 4;
      }
    };
    const Consumer base{got, ray_of, rays, batch, batched};
    std::conditional_t<Wide, WideConsumer, Consumer> consumer{base};
    detail::walk_rays_in_lanes<Lanes>(
        *m, int(rays.size()),
        [&](int lane, int i, detail::TetRayStart& r) {
          ray_of[lane] = i;
          r.o = rays[std::size_t(i)].o, r.d = rays[std::size_t(i)].d;
          r.t_min = rays[std::size_t(i)].t_min, r.t_max = rays[std::size_t(i)].t_max;
          return true;
        },
        consumer, [&](int lane, int) { ray_of[lane] = -1; });
    std::size_t wide = 0;
    if constexpr (Wide) wide = consumer.wide;
    // lanes8 is called by the eight-lane walk only, and by it every packet step.
    if (Lanes == 4 || !detail::tet_lanes_avx2()) {
      EXPECT_EQ(wide, 0u);
    } else if (Wide) {
      EXPECT_GT(wide, 1000u);
    }
    return std::pair(got, consumer.high);
  };
  const auto check = [&](auto lanes, const char* form, auto wide) {
    std::size_t none = 0, batched = 0;
    const Segments plain = walk(lanes, wide, false, none).first;
    const auto [mixed, high] = walk(lanes, wide, true, batched);
    EXPECT_EQ(none, 0u) << form;
#if defined(__SSE2__)
    EXPECT_GT(batched, 10000u) << form;
#endif
    std::size_t differ = 0, segments = 0;
    for (std::size_t i = 0; i < rays.size(); ++i) {
      segments += plain[i].size();
      bool same = plain[i].size() == mixed[i].size();
      // The batch does not get the cell: compare t and values (the cell of a
      // batched segment is its predecessor's in `mixed`).
      for (std::size_t k = 0; same && k < plain[i].size(); ++k)
        same = std::memcmp(&plain[i][k].t0, &mixed[i][k].t0, 4 * sizeof(float)) == 0;
      differ += !same;
    }
    EXPECT_EQ(differ, 0u) << "of " << rays.size() << " rays, " << form;
    EXPECT_GT(segments, 5u * rays.size()) << form;
    return high;
  };
  const std::integral_constant<int, 4> four;
  const std::integral_constant<int, detail::kTetWideLanes> eight;
#if defined(__SSE2__)
  const auto sse2 = [&](auto wide) {
    detail::set_tet_lanes_avx2(false);
    EXPECT_EQ(check(four, "four lanes, SSE2", wide), 0u);
    EXPECT_EQ(check(eight, "eight asked, four in SSE2", wide), 0u);
    detail::set_tet_lanes_avx2(true);
  };
  sse2(std::false_type{}), sse2(std::true_type{});
#endif
  EXPECT_EQ(check(four, "four lanes", std::false_type{}), 0u);
  EXPECT_EQ(check(four, "four lanes, lanes8 offered", std::true_type{}), 0u);
  const std::size_t high = check(eight, "eight lanes where the CPU has AVX2", std::false_type{});
  const std::size_t wide_high =
      check(eight, "eight lanes where the CPU has AVX2, lanes8 offered", std::true_type{});
#if defined(__SSE2__)
  if (detail::tet_lanes_avx2()) {
    EXPECT_GT(high, 3000u);
    EXPECT_GT(wide_high, 3000u);
  }
#endif
  (void)high, (void)wide_high;
}

}  // namespace
}  // namespace tsubu
