// The cell-by-cell generation loop shared by every cell type: count, prefix
// sum, fill. Internal to the library.
//
// A Source describes the cells:
//   std::size_t cell_count() const;
//   struct Cell;   // one cell's nodes, loaded once and shared by every set
//   bool load(std::size_t c, Cell&, CellInfo&) const;  // false: no particle possible
//   PointSample sample(const Cell&, const glm::vec3& r, bool gradient) const;
//        // r uniform in [0,1)^3 -> a point uniform in the cell's reference domain
//   // optional, for ParticleSampler::Layered:
//   PointSample sample_layered(const Cell&, CellRandom&, bool gradient) const;
#pragma once

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <vector>

#include "core/scratch_buffer.hpp"
#include "mapper/cell_random.hpp"
#include "mapper/color_lookup.hpp"
#include "mapper/count_rounding.hpp"
#include "mapper/uniform_block.hpp"
#include "tsubu/core/error.hpp"
#include "tsubu/core/random.hpp"
#include "tsubu/mapper/cell_by_cell_sampling.hpp"
#include "tsubu/mapper/particle_density.hpp"
#include "tsubu/object/packed_normal.hpp"
#include "tsubu/object/packed_point.hpp"

namespace tsubu::detail {

struct CellInfo {
  double volume = 0.0;        // physical volume
  float mean_density = 0.0f;  // rho averaged over the cell (what the count uses)
  float max_density = 0.0f;   // an upper bound of rho in the cell (rejection)
  bool affine = true;         // uniform reference points are uniform in space (weight 1)
};

struct PointSample {
  glm::vec3 position{0.0f};
  float u = 0.0f;            // normalised value
  glm::vec3 gradient{0.0f};  // of u, in object space (only when asked)
  float weight = 1.0f;       // |det J| / max |det J|, in [0, 1], for curved cells
};

struct KernelSettings {
  ParticleSampler sampler = ParticleSampler::Uniform;
  const ParticleDensityTable* density = nullptr;
  const TransferFunction* tf = nullptr;
  ParticleSamplingParams params;
};

template <class Source>
struct HasLayered {
  template <class S>
  static auto test(int)
      -> decltype(std::declval<const S&>().sample_layered(std::declval<const typename S::Cell&>(),
                                                          std::declval<CellRandom&>(), false),
                  std::true_type{});
  template <class>
  static std::false_type test(...);
  static constexpr bool value = decltype(test<Source>(0))::value;
};

template <class Source>
struct HasSkip {
  template <class S>
  static auto test(int)
      -> decltype(std::declval<const S&>().next_candidate(std::size_t{}, std::size_t{}),
                  std::true_type{});
  template <class>
  static std::false_type test(...);
  static constexpr bool value = decltype(test<Source>(0))::value;
};

template <class Source>
struct HasLoadCount {
  template <class S>
  static auto test(int)
      -> decltype(std::declval<const S&>().load_count(std::size_t{}, std::declval<double&>()),
                  std::true_type{});
  template <class>
  static std::false_type test(...);
  static constexpr bool value = decltype(test<Source>(0))::value;
};

// A cell's expected particle count rho_mean * V; false when it has none.
template <class Source>
bool cell_expected_count(const Source& src, std::size_t c, typename Source::Cell& cell,
                         CellInfo& info, double& x) {
  if constexpr (HasLoadCount<Source>::value) {
    return src.load_count(c, x);
  } else {
    if (!src.load(c, cell, info)) return false;
    x = double(info.mean_density) * info.volume;
    return true;
  }
}

// The first cell in [c, e) worth loading: all of them, unless the source can
// skip cells it knows to be empty.
template <class Source>
std::size_t next_cell(const Source& src, std::size_t c, std::size_t e) {
  if constexpr (HasSkip<Source>::value) return src.next_candidate(c, e);
  return c;
}

// The longest run for_each_count_run hands over.
constexpr std::size_t kMaxCountRun = 256;

// Sources with for_each_count_run(b, e, fn(c0, const double* x, n)): the
// counts of runs of consecutive cells, 0 for cells without particles.
template <class Source>
inline constexpr bool kCountsByRuns = requires {
  requires Source::kCountsByRuns;
};

template <class Source>
struct HasRowCount {
  template <class S>
  static auto test(int)
      -> decltype(std::declval<const S&>().for_each_count(std::size_t{}, std::size_t{},
                                                          [](std::size_t, double) {}),
                  std::true_type{});
  template <class>
  static std::false_type test(...);
  static constexpr bool value = decltype(test<Source>(0))::value;
};

// fn(c, expected count) for the cells of [b, e) that may hold particles, in
// order: the source's own row loop when it has one.
template <class Source, class Fn>
void for_each_cell_count(const Source& src, std::size_t b, std::size_t e, Fn&& fn) {
  if constexpr (HasRowCount<Source>::value) {
    src.for_each_count(b, e, fn);
  } else {
    typename Source::Cell cell{};
    CellInfo info;
    double x = 0.0;
    for (std::size_t c = next_cell(src, b, e); c < e; c = next_cell(src, c + 1, e))
      if (cell_expected_count(src, c, cell, info, x)) fn(c, x);
  }
}

// What fill_cell needs that does not change from cell to cell, set up once
// per chunk instead of once per cell and set.
struct FillContext {
  FillContext(const KernelSettings& k, const ColorLookup& color_, glm::vec3* pos_,
              glm::u8vec3* col_, std::uint32_t* nrm_, std::uint32_t* word_)
      : rho(*k.density),
        color(color_),
        sampler(k.sampler),
        grad(k.params.shading),
        trials(std::max(k.params.max_trials, 1)),
        pos(pos_),
        col(col_),
        nrm(nrm_),
        word(word_) {}
  const ParticleDensityTable& rho;
  const ColorLookup& color;
  ParticleSampler sampler;
  bool grad;
  int trials;
  glm::vec3* pos;
  glm::u8vec3* col;
  std::uint32_t* nrm;
  std::uint32_t* word;
};

// The colours of n unshaded particles at consecutive indices from `at`.
[[gnu::always_inline]] inline void put_colors(const FillContext& f, std::uint64_t at,
                                              const float* u, std::size_t n) {
  if (!f.word) {
    f.color.put_rgb8(u, n, reinterpret_cast<std::uint8_t*>(f.col + at));
    return;
  }
  for (std::size_t t = 0; t < n; ++t) {
    const std::uint32_t c = f.color.rgb8(u[t]);
    f.word[at + t] = pack_color_normal(
        glm::u8vec3(std::uint8_t(c), std::uint8_t(c >> 8), std::uint8_t(c >> 16)), glm::vec3(0.0f));
  }
}

// The colours and normals of a chunk's particles, written in batches after
// their positions. One particle's chain from its hash to its colour is long
// (hash, trilinear value, table index, lookup, conversion), and with one
// particle per cell the processor overlapped little of two cells' chains; a
// loop over a batch of values has independent iterations. kContiguous: the
// particles are pushed at base, base + 1, ... (one set), so that their
// indices need not be kept.
template <bool kContiguous>
class ColorBatch {
 public:
  explicit ColorBatch(const FillContext& f, std::uint64_t base = 0) : f_(f), base_(base) {}
  ColorBatch(const ColorBatch&) = delete;
  ColorBatch& operator=(const ColorBatch&) = delete;
  ~ColorBatch() { flush(); }

  // kGrad: f.grad, known where the fill loop is compiled.
  template <bool kGrad>
  [[gnu::always_inline]] void push(std::uint64_t at, float u, const glm::vec3& gradient) {
    if constexpr (!kContiguous) at_[n_] = at;
    u_[n_] = u;
    if (kGrad) g_[n_] = gradient;
    if (++n_ == kSize) flush();
  }

  void flush() {
    const bool grad = f_.grad;
    if constexpr (kContiguous) {
      if (!grad) {
        put_colors(f_, base_, u_, std::size_t(n_));
        done();
        return;
      }
    }
    if (!f_.word && !grad) {
      // Unshaded, as put_colors, and 3 bytes for the last of a run of
      // consecutive particles too.
      auto* col = reinterpret_cast<std::uint8_t*>(f_.col);
      for (int t = 0; t < n_; ++t) {
        const std::uint64_t at = index(t);
        const std::uint32_t c = f_.color.rgb8(u_[t]);
        std::uint8_t* out = col + 3 * at;
        if (t + 1 < n_ && (kContiguous || at_[t + 1] == at + 1)) {
          std::memcpy(out, &c, 4);
        } else {
          out[0] = std::uint8_t(c);
          out[1] = std::uint8_t(c >> 8);
          out[2] = std::uint8_t(c >> 16);
        }
      }
      done();
      return;
    }
    for (int t = 0; t < n_; ++t) {
      const std::uint64_t at = index(t);
      const std::uint32_t c = f_.color.rgb8(u_[t]);
      const glm::u8vec3 c8(std::uint8_t(c), std::uint8_t(c >> 8), std::uint8_t(c >> 16));
      if (f_.word) {
        f_.word[at] = pack_color_normal(c8, grad ? -g_[t] : glm::vec3(0.0f));
        continue;
      }
      // Three byte stores: a u8vec3 built on the stack and copied as a word
      // and a byte waited for its bytes' stores (a store-to-load forwarding
      // stall, 13% of the uniform sampler's profile).
      auto* out = reinterpret_cast<std::uint8_t*>(f_.col + at);
      out[0] = c8.r;
      out[1] = c8.g;
      out[2] = c8.b;
      if (grad) f_.nrm[at] = pack_normal(-g_[t]);
    }
    done();
  }

 private:
  std::uint64_t index(int t) const { return kContiguous ? base_ + std::uint64_t(t) : at_[t]; }
  void done() {
    if constexpr (kContiguous) base_ += std::uint64_t(n_);
    n_ = 0;
  }
  static constexpr int kSize = 256;
  const FillContext& f_;
  std::uint64_t base_;
  int n_ = 0;
  std::uint64_t at_[kSize];
  float u_[kSize];
  glm::vec3 g_[kSize];
};

// fill_cell's colour batch for particles whose values go to slots of an
// array (values[at - base]) instead of a batch.
struct ValueSlots {
  float* values;
  std::uint64_t base;
  template <bool kGrad>
  void push(std::uint64_t at, float u, const glm::vec3&) {
    values[at - base] = u;
  }
};

// Sources with collect_uniform, uniform_grid and block_cell
// (S::kUniformBlocks): the uniform and Metropolis samplers' fill of one set,
// unshaded, by blocks of particles.
template <class Source>
inline constexpr bool kUniformBlocks = requires {
  requires Source::kUniformBlocks;
};

// Sources whose cells are all affine (S::kAffine: CellInfo::affine is always
// true), so that the fill loop is compiled without the Jacobian retries.
template <class Source>
inline constexpr bool kAlwaysAffine = requires {
  requires Source::kAffine;
};

// Makes n particles of one cell and one set at the outputs' index `at`.
// kGrad is f.grad: the unshaded loop is compiled without the gradient.
template <bool kGrad, class Source, class Batch>
[[gnu::always_inline]] inline void fill_cell(const Source& src, const typename Source::Cell& cell,
                                             const CellInfo& info, CellRandom& rng, std::uint64_t n,
                                             const FillContext& f, Batch& colors,
                                             std::uint64_t at) {
  const ParticleDensityTable& rho = f.rho;
  constexpr bool grad = kGrad;
  const bool affine = kAlwaysAffine<Source> || info.affine;
  const int trials = f.trials;
  glm::vec3* pos = f.pos + at;
  // Inlined: as an out-of-line function of the shared library it is called
  // through the PLT, once per particle.
  auto emit = [&](std::uint64_t j, const PointSample& s) __attribute__((always_inline)) {
    pos[j] = s.position;
    colors.template push<kGrad>(at + j, s.u, s.gradient);
  };
  // The target density of a proposal, times the Jacobian weight that makes
  // uniform reference points uniform in space on a curved cell.
  auto target = [&](const PointSample& s) __attribute__((always_inline)) {
    return rho.at(s.u) * (affine ? 1.0f : s.weight);
  };
  switch (f.sampler) {
    case ParticleSampler::Uniform:
      for (std::uint64_t j = 0; j < n; ++j) {
        PointSample s = src.sample(cell, rng.next3(), grad);
        for (int t = 1; !affine && t < trials && !(rng.next() < s.weight); ++t)
          s = src.sample(cell, rng.next3(), grad);
        emit(j, s);
      }
      break;
    case ParticleSampler::Rejection: {
      const float inv = info.max_density > 0.0f ? 1.0f / info.max_density : 0.0f;
      for (std::uint64_t j = 0; j < n; ++j) {
        PointSample s = src.sample(cell, rng.next3(), grad);
        for (int t = 1; t < trials && !(rng.next() < target(s) * inv); ++t)
          s = src.sample(cell, rng.next3(), grad);
        emit(j, s);
      }
      break;
    }
    case ParticleSampler::Metropolis: {
      // Start where the density is positive, then keep each accepted
      // independence-proposal move (acceptance min(1, rho'/rho)).
      PointSample cur = src.sample(cell, rng.next3(), grad);
      float cur_d = target(cur);
      for (int t = 1; t < trials && !(cur_d > 0.0f); ++t) {
        cur = src.sample(cell, rng.next3(), grad);
        cur_d = target(cur);
      }
      if (n > 0) emit(0, cur);
      for (std::uint64_t j = 1; j < n; ++j) {
        PointSample s;
        float d = 0.0f;
        for (int t = 0; t < trials; ++t) {
          s = src.sample(cell, rng.next3(), grad);
          d = target(s);
          if (d >= cur_d || rng.next() * cur_d < d) break;
        }
        cur = s;
        cur_d = d;
        emit(j, cur);
      }
      break;
    }
    case ParticleSampler::Layered:
      if constexpr (HasLayered<Source>::value) {
        for (std::uint64_t j = 0; j < n; ++j) emit(j, src.sample_layered(cell, rng, grad));
      }
      break;
  }
}

// fn(q, code) for every cell q of a word of marks (kBits bits per cell, q
// counted from the word's first cell) whose code is not 0 and whose bits are
// in `keep`, in order.
template <int kBits, class Fn>
[[gnu::always_inline]] inline void for_each_code(std::uint64_t word, std::uint64_t keep, Fn&& fn) {
  static_assert(kBits == 1 || kBits == 2);
  constexpr std::uint64_t kLow = kBits == 1 ? ~std::uint64_t(0) : 0x5555555555555555ULL;
  for (std::uint64_t m = (kBits == 1 ? word : word | (word >> 1)) & kLow & keep; m != 0;
       m &= m - 1) {
    const unsigned bit = unsigned(std::countr_zero(m));
    fn(std::size_t(bit / kBits), kBits == 1 ? 1u : unsigned(word >> bit) & 3u);
  }
}

template <class Source>
struct HasMarked {
  template <class S>
  static auto test(int)
      -> decltype(std::declval<const S&>().template for_each_marked<1>(
                      std::size_t{}, std::size_t{}, static_cast<const std::uint64_t*>(nullptr),
                      false,
                      [](std::size_t, const typename S::Cell&, const CellInfo&, unsigned) {}),
                  std::true_type{});
  template <class>
  static std::false_type test(...);
  static constexpr bool value = decltype(test<Source>(0))::value;
};

// fn(c, cell, info, code) for the cells of [b, e) whose code in `marks`
// (kBits bits per cell, run_cell_by_cell) is not 0, in order: the source's own
// row loop when it has one. `bound`: the sampler needs info.max_density.
template <int kBits, class Source, class Fn>
void for_each_marked_cell(const Source& src, std::size_t b, std::size_t e,
                          const std::uint64_t* marks, bool bound, Fn&& fn) {
  if constexpr (HasMarked<Source>::value) {
    src.template for_each_marked<kBits>(b, e, marks, bound, fn);
  } else {
    constexpr std::size_t kPerWord = 64 / kBits;
    typename Source::Cell cell{};
    CellInfo info;
    for (std::size_t w = 0; w * kPerWord < e - b; ++w)
      for_each_code<kBits>(marks[w], ~std::uint64_t(0), [&](std::size_t q, unsigned code) {
        const std::size_t c = b + w * kPerWord + q;
        bool live;
        if constexpr (requires { src.load(c, cell, info, bound); })
          live = src.load(c, cell, info, bound);  // the bound only where it is read
        else
          live = src.load(c, cell, info);
        if (live) fn(c, cell, info, code);
      });
  }
}

// An output array of n elements, uninitialised and on huge pages where the
// system has them (Array's storage): the first touch of hundreds of megabytes
// of fresh 4 KiB pages costs more than generating the particles on a VM
// (docs/particles.md). The fill pass writes every element.
template <class T>
Array<T> output_array(std::size_t n) {
  return Array<T>(n, Uninitialized{});
}

template <class Source>
double expected_count(const Source& src, const Threading& threading) {
  constexpr std::size_t kGrain = 4096;
  const std::size_t cells = src.cell_count();
  std::vector<double> sums((cells + kGrain - 1) / kGrain, 0.0);
  parallel_for(cells, kGrain, threading, [&](std::size_t b, std::size_t e) {
    double s = 0.0;
    for_each_cell_count(src, b, e, [&](std::size_t, double x) { s += x; });
    sums[b / kGrain] = s;
  });
  double total = 0.0;
  for (double s : sums) total += s;  // in chunk order: deterministic
  return total;
}

template <class Source>
PointObject run_cell_by_cell(const Source& src, const KernelSettings& k) {
  constexpr std::size_t kGrain = 2048;
  const std::size_t cells = src.cell_count();
  const std::uint32_t sets = k.params.repetitions;
  const std::size_t chunks = (cells + kGrain - 1) / kGrain;
  std::vector<std::uint64_t> prefix(sets);
  for (std::uint32_t s = 0; s < sets; ++s)
    prefix[s] = set_prefix(k.params.seed, s, k.params.object);

  // 1. Count: counts[chunk * sets + set], and marks for the fill pass, which
  // visits only the marked cells. One set: two bits per cell, its count (1
  // or 2; 3 for 3 or more, recomputed by the fill), so that the fill needs
  // neither the cell's density nor its count's hash. Several sets: one bit,
  // set when some set has particles in the cell. (A bit or two per cell is
  // a sixteenth or an eighth of the memory of a list of 16-bit offsets, and
  // fresh pages cost more than the bit scans.)
  const bool one_set = sets == 1;
  const int mark_bits = one_set ? 2 : 1;
  static_assert(kGrain % 64 == 0);
  const std::size_t mark_words = kGrain / 64 * std::size_t(mark_bits);
  std::vector<std::uint64_t> counts(chunks * sets, 0);
  // Uninitialised (on huge pages when large): each chunk clears its own words
  // in the parallel count pass, instead of one thread zeroing all of them
  // first (8.7 MB on the MRI).
  Array<std::uint64_t> marks(chunks * mark_words, Uninitialized{});
  auto cell_count = [&](const CellInfo& info) { return double(info.mean_density) * info.volume; };
  // One set (the common case) keeps its running count, cursor and mark word
  // in registers: through memory, each live cell would wait on the last
  // one's store.
  const LaneIsa isa = best_lane_isa();
  auto too_many = [] {
    throw invalid_argument(
        "a cell would hold more than 1e9 particles: the step or the "
        "particle length is far too small for this volume");
  };
  auto count_chunk = [&](auto one, std::size_t b, std::size_t e) {
    constexpr bool kOneSet = decltype(one)::value;
    constexpr std::size_t kPerWord = kOneSet ? 32 : 64;
    std::uint64_t* cnt = counts.data() + (b / kGrain) * sets;
    std::uint64_t* mk = marks.data() + (b / kGrain) * mark_words;
    std::fill(mk, mk + mark_words, std::uint64_t(0));
    [[maybe_unused]] std::uint64_t total0 = 0;
    std::uint64_t word = 0;
    std::size_t word_at = 0;
    // Cells come in order, so each word of marks is done when the next begins.
    auto put = [&](std::size_t c, std::uint64_t code) __attribute__((always_inline)) {
      const std::size_t w = (c - b) / kPerWord;
      if (w != word_at) {
        mk[word_at] = word;
        word_at = w;
        word = 0;
      }
      word |= code << ((64 / kPerWord) * ((c - b) % kPerWord));
    };
    if constexpr (kOneSet && kCountsByRuns<Source>) {
      // Four cells' hashes and roundings at a time (count_rounding.hpp).
      src.for_each_count_run(b, e, [&](std::size_t c0, const double* x, std::size_t n) {
        std::uint32_t ns[kMaxCountRun];
        stochastic_round_run(prefix[0], c0, x, n, ns, isa);
        // In locals: through the captured references, every cell's running
        // count and mark word went to memory and back (the stores could
        // alias the captures), ~40% of the run loop's profile; so do the
        // chunk's first cell and its marks (reloaded per cell for the same
        // reason, ~8 of the loop's ~25 instructions per cell).
        std::uint64_t t = total0, wd = word;
        std::size_t wa = word_at;
        std::uint64_t* const marks_here = mk;
        const std::size_t i0 = c0 - b;
        for (std::size_t q = 0; q < n; ++q) {
          if (x[q] >= 1e9) too_many();
          t += ns[q];
          const std::size_t i = i0 + q, w = i / kPerWord;
          if (w != wa) {
            marks_here[wa] = wd;
            wa = w;
            wd = 0;
          }
          wd |= std::uint64_t(std::min(ns[q], 3u)) << (2 * (i % kPerWord));
        }
        total0 = t;
        word = wd;
        word_at = wa;
      });
      mk[word_at] = word;
      cnt[0] = total0;
      return;
    }
    for_each_cell_count(src, b, e, [&](std::size_t c, double x) {
      if (!(x > 0.0)) return;
      if (!(x < 1e9)) too_many();
      std::uint64_t code = 0;
      if constexpr (kOneSet) {
        const std::uint64_t n = stochastic_round(x, CellRandom(prefix[0], c).count_uniform());
        total0 += n;
        code = std::min<std::uint64_t>(n, 3);
      } else {
        for (std::uint32_t s = 0; s < sets; ++s) {
          const std::uint64_t n = stochastic_round(x, CellRandom(prefix[s], c).count_uniform());
          cnt[s] += n;
          code |= n;
        }
        code = code != 0;
      }
      put(c, code);
    });
    mk[word_at] = word;
    if constexpr (kOneSet) cnt[0] = total0;
  };
  parallel_for(cells, kGrain, k.params.threading, [&](std::size_t b, std::size_t e) {
    if (one_set)
      count_chunk(std::true_type{}, b, e);
    else
      count_chunk(std::false_type{}, b, e);
  });

  // 2. Prefix sum in (set, chunk) order: set k contiguous, cells in order.
  std::vector<std::uint64_t> cursor(counts.size());
  Array<std::uint64_t> offsets(std::size_t(sets) + 1);
  std::uint64_t total = 0;
  for (std::uint32_t s = 0; s < sets; ++s) {
    offsets[s] = total;
    for (std::size_t ch = 0; ch < chunks; ++ch) {
      cursor[ch * sets + s] = total;
      total += counts[ch * sets + s];
    }
    if (total - offsets[s] > k.params.max_particles)
      throw invalid_argument("particle set " + std::to_string(s) + " would hold " +
                             std::to_string(total - offsets[s]) +
                             " particles, above max_particles");
  }
  offsets[sets] = total;

  PointObject out;
  out.positions = output_array<glm::vec3>(total);
  const bool compact = k.params.compact;
  if (compact) {
    out.packed_color_normals = output_array<std::uint32_t>(total);
  } else {
    out.colors = output_array<glm::u8vec3>(total);
    if (k.params.shading) out.packed_normals = output_array<std::uint32_t>(total);
  }
  out.set_offsets = offsets;
  glm::vec3* pos = out.positions.data();
  glm::u8vec3* col = out.colors.data();
  std::uint32_t* nrm = out.packed_normals.data();
  std::uint32_t* word = out.packed_color_normals.data();

  // 3. Fill: the same cells, the same counts, each at its own cursor.
  // Only rejection reads info.max_density: Metropolis compares densities of
  // its proposals, and the structured sources' bound (a min/max over the
  // corners and a sparse-table lookup per cell) was 16% of its fill's
  // instructions on the MRI.
  const bool bound = k.sampler == ParticleSampler::Rejection;
  const ColorLookup color(*k.tf);
  auto fill_chunk = [&](auto one, auto with_grad, std::size_t b, std::size_t e) {
    constexpr bool kOneSet = decltype(one)::value;
    constexpr bool kGrad = decltype(with_grad)::value;
    std::uint64_t* cur = cursor.data() + (b / kGrain) * sets;
    [[maybe_unused]] std::uint64_t at0 = cur[0];
    const FillContext f(k, color, pos, col, nrm, word);
    if constexpr (kOneSet && !kGrad && kUniformBlocks<Source>) {
      const bool metropolis = k.sampler == ParticleSampler::Metropolis;
      if ((k.sampler == ParticleSampler::Uniform || metropolis) && src.uniform_grid()) {
        // By blocks of particles (uniform_block.hpp): the same particles.
        // Metropolis: a cell of one particle takes the block's (its first
        // proposal, draw 1) where the density there is positive, as
        // fill_cell does; the others, and cells of more particles, are
        // filled by fill_cell itself.
        auto by_blocks = [&](auto chains) {
          constexpr bool kChains = decltype(chains)::value;
          UniformBlock block;
          block.prefix = prefix[0];
          alignas(32) float values[UniformBlock::kSize];
          auto flush = [&](UniformBlock & bl) __attribute__((always_inline)) {
            sample_uniform_block(bl, pos + at0, values, isa);
            if constexpr (kChains) {
              for (std::size_t q = 0; q < bl.n; ++q)
                if (!(f.rho.at(values[q]) > 0.0f)) {
                  CellRandom rng(prefix[0], bl.cell[q]);
                  ValueSlots slots{values, at0};
                  fill_cell<false>(src, src.block_cell(bl, q), CellInfo{}, rng, 1, f, slots,
                                   at0 + q);
                }
            }
            put_colors(f, at0, values, bl.n);
            at0 += bl.n;
            bl.n = 0;
          };
          auto count3 = [&](std::size_t c, const CellInfo& info) {
            return stochastic_round(cell_count(info), CellRandom(prefix[0], c).count_uniform());
          };
          auto chain = [&](std::size_t c, const typename Source::Cell& cell, const CellInfo& info,
                           unsigned code) {
            flush(block);  // the particles before this cell's
            CellRandom rng(prefix[0], c);
            const std::uint64_t n = code < 3 ? code : count3(c, info);
            ColorBatch<true> colors(f, at0);
            fill_cell<false>(src, cell, info, rng, n, f, colors, at0);
            at0 += n;
          };
          src.template collect_uniform<kChains>(b, e, marks.data() + (b / kGrain) * mark_words,
                                                block, count3, flush, chain);
          if (block.n > 0) flush(block);
        };
        if (metropolis)
          by_blocks(std::true_type{});
        else
          by_blocks(std::false_type{});
        return;
      }
    }
    ColorBatch<kOneSet> colors(f, at0);
    for_each_marked_cell<kOneSet ? 2 : 1>(
        src, b, e, marks.data() + (b / kGrain) * mark_words, bound,
        [&](std::size_t c, const typename Source::Cell& cell, const CellInfo& info, unsigned code)
            __attribute__((always_inline)) {
              if constexpr (kOneSet) {
                CellRandom rng(prefix[0], c);
                const std::uint64_t n =
                    code < 3 ? code : stochastic_round(cell_count(info), rng.count_uniform());
                fill_cell<kGrad>(src, cell, info, rng, n, f, colors, at0);
                at0 += n;
              } else {
                const double x = cell_count(info);
                for (std::uint32_t s = 0; s < sets; ++s) {
                  CellRandom rng(prefix[s], c);
                  const std::uint64_t n = stochastic_round(x, rng.count_uniform());
                  if (n == 0) continue;
                  fill_cell<kGrad>(src, cell, info, rng, n, f, colors, cur[s]);
                  cur[s] += n;
                }
              }
            });
  };
  const bool grad = k.params.shading;
  parallel_for(cells, kGrain, k.params.threading, [&](std::size_t b, std::size_t e) {
    if (one_set && grad)
      fill_chunk(std::true_type{}, std::true_type{}, b, e);
    else if (one_set)
      fill_chunk(std::true_type{}, std::false_type{}, b, e);
    else if (grad)
      fill_chunk(std::false_type{}, std::true_type{}, b, e);
    else
      fill_chunk(std::false_type{}, std::false_type{}, b, e);
  });
  return out;
}

}  // namespace tsubu::detail
