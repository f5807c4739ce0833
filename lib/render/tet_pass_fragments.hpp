// Stochastic tetrahedra: one walk per pixel answers many passes (internal).
//
// A pass's fragment is where the light stops: the first point along the ray
// at which the optical depth from the eye, S(t) = ∫ tau, reaches an Exp(1)
// variate D (P(S(t) reaches D before t) = 1 - exp(-S(t))). Accepting segment i
// with probability 1 - exp(-tau_i) and drawing the depth inside it by inverse
// transform of the optical depth, as the per-pass walk does, is the same
// distribution. So K passes need K independent Exp(1) variates D_p and one
// walk that stops once the largest is reached.
//
// The variates are drawn in increasing order and only as far as the walk
// gets: by Rényi's representation (Rényi 1953; Devroye, "Non-Uniform Random
// Variate Generation", 1986, V.2), the order statistics of K independent
// Exp(1) variables are E(1) = X_1 / K, E(k+1) = E(k) + X_{k+1} / (K - k) with
// X_k independent Exp(1), and which pass holds the k-th smallest is a uniform
// random permutation independent of the values (drawn step by step, as in
// Fisher-Yates). A ray that misses the mesh draws no number; the cost is one
// exponential and one index per fragment found. Keys: RandomStream(seed,
// first pass of the block, pixel, object).hash(k, 2) for X_k and (k, 3) for
// the permutation; the per-pass walk uses (cell, 0) and (cell, 1).
#pragma once

#include <cmath>
#include <cstdint>
#include <memory>
#include <mutex>

#include "render/tet_footprint.hpp"
#include "render/tet_volume_frame.hpp"
#include "tsubu/core/random.hpp"

namespace tsubu::detail {

// One pass's fragment of one pixel: ray parameter (world units along the unit
// world direction) and normalised value; t = +inf when the ray lets the light through.
struct TetFragment {
  float t;
  float u;
};

// One ray's sampling of the passes' fragments, segment by segment (see
// sample_pass_fragments).
class PassFragmentSampler {
 public:
  // `order` holds at least `passes` > 0 entries.
  PassFragmentSampler(const TetVolumeFrame& f, const RandomStream& rng, std::uint32_t passes,
                      std::uint32_t* order)
      : f_(&f), rng_(rng), passes_(passes), order_(order), sweep_(*f.table) {
    for (std::uint32_t i = 0; i < passes; ++i) order[i] = i;
    next_ = exp1(0) / double(passes);
  }
  // Calls on_fragment for the fragments in segment s; false when every pass has one.
  template <class OnFragment>
  bool segment(const TetSegment& s, OnFragment& on_fragment) {
    const PreIntegration& table = *f_->table;
    const float u0 = f_->normalize(s.v0), u1 = f_->normalize(s.v1), len = s.t1 - s.t0;
    const float tau = sweep_.mean_extinction(u0, u1);
    if (!(tau > 0.0f)) return true;
    const double end = reached_ + double(tau) * double(len);
    if (!(next_ <= end)) {
      reached_ = end;
      return true;
    }
    const PreIntegration::DepthInverse inv = table.depth_inverse(u0, u1, len, tau);
    while (next_ <= end) {
      const float x = table.fraction(inv, float(next_ - reached_));
      // The pass that holds the k-th smallest D: uniform among the passes left
      // (Lemire's multiply-shift on 32 random bits; passes - k >= 1).
      const auto left = std::uint64_t(passes_ - k_);
      const std::uint32_t j = k_ + std::uint32_t(((rng_.hash(k_, 3) >> 32) * left) >> 32);
      std::swap(order_[k_], order_[j]);
      on_fragment(order_[k_], s.t0 + x * len, u0 + x * (u1 - u0), s.cell);
      if (++k_ == passes_) return false;
      next_ += exp1(k_) / double(passes_ - k_);
    }
    reached_ = end;
    return true;
  }
  std::uint32_t found() const { return k_; }

 private:
  double exp1(std::uint32_t k) const {  // 1 - u >= 2^-53: a bounded logarithm
    return -std::log1p(-to_unit_double(rng_.hash(k, 2)));
  }
  const TetVolumeFrame* f_;
  RandomStream rng_;
  std::uint32_t passes_;
  std::uint32_t* order_;
  PreIntegration::Sweep sweep_;
  std::uint32_t k_ = 0;   // fragments found so far
  double next_ = 0.0;     // the (k+1)-th smallest D
  double reached_ = 0.0;  // optical depth from the eye so far
};

// Calls on_fragment(pass, t, u, cell) for every pass in [0, passes) whose
// light stops inside the volume along this pixel's ray (mesh-space o, d),
// passes in random order, and returns how many did. `order` holds at least
// `passes` entries; after the call order[0, found) are the passes with a
// fragment, order[found, passes) those without. hint: see EntryHint.
template <class OnFragment>
std::uint32_t sample_pass_fragments(const TetVolumeFrame& f, const RandomStream& rng,
                                    std::uint32_t passes, const glm::vec3& o, const glm::vec3& d,
                                    std::uint32_t* order, OnFragment&& on_fragment,
                                    EntryHint* hint = nullptr) {
  if (passes == 0) return 0;
  PassFragmentSampler sampler(f, rng, passes, order);
  f.walk_pixel(
      o, d, INFINITY, [&](const TetSegment& s) { return sampler.segment(s, on_fragment); }, nullptr,
      hint);
  return sampler.found();
}

// Every pixel's fragments for passes [0, passes), pass-major:
// fragments[pass * pixels + pixel], and the cell of each when `with_cells`
// (shading). Rows run in parallel; every pixel writes only its own slots, each
// exactly once. The arrays are left uninitialised until then, so each thread
// first touches its own rows' pages, and they are kept by the renderer for
// the next frame (TetFragmentPool): a page fault costs ~10 µs on this VM.
struct TetPassFragments {
  std::uint32_t passes = 0;
  std::size_t pixels = 0;
  std::unique_ptr<TetFragment[]> fragments;
  std::unique_ptr<std::uint32_t[]> cells;  // null unless shaded
  std::size_t fragment_capacity = 0, cell_capacity = 0;
  const TetFragment& at(std::uint32_t pass, std::size_t pixel) const {
    return fragments[std::size_t(pass) * pixels + pixel];
  }
};

// Bytes per (pixel, pass) that gather_pass_fragments stores.
inline std::size_t pass_fragment_bytes(bool with_cells) {
  return sizeof(TetFragment) + (with_cells ? sizeof(std::uint32_t) : 0);
}

// `reuse`: arrays of an earlier frame, used again when large enough. A pixel
// outside `footprint` (whose ray cannot meet the mesh) is not walked: it gets
// no fragment in any pass, as its walk would give.
TetPassFragments gather_pass_fragments(const TetVolumeFrame& f, const TetMeshFootprint& footprint,
                                       std::uint64_t seed, std::uint32_t object,
                                       std::uint32_t passes, bool with_cells,
                                       const Threading& threading, TetPassFragments reuse = {});

// The arrays of the last frame's drawable, for the next one (thread-safe).
class TetFragmentPool {
 public:
  TetPassFragments take() {
    std::lock_guard lock(mutex_);
    return std::move(spare_);
  }
  void give(TetPassFragments f) {
    std::lock_guard lock(mutex_);
    if (f.fragment_capacity >= spare_.fragment_capacity) spare_ = std::move(f);
  }

 private:
  std::mutex mutex_;
  TetPassFragments spare_;
};

}  // namespace tsubu::detail
