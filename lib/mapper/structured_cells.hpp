// Cell sources (see cell_by_cell_kernel.hpp) for structured volumes: axis-aligned
// cells of uniform and rectilinear grids (trilinear, exact uniform sampling)
// and the hexahedra of curvilinear grids (isoparametric). Internal.
#pragma once

#include <bit>
#include <limits>
#include <type_traits>
#include <vector>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "mapper/iso_cells.hpp"
#include "mapper/uniform_block.hpp"
#include "tsubu/core/parallel.hpp"
#include "tsubu/object/structured_volume_object.hpp"

namespace tsubu::detail {

// Maps raw node values to the transfer function's [0, 1] coordinate.
struct ValueMap {
  float scale = 1.0f, offset = 0.0f;
  float operator()(float v) const { return v * scale + offset; }
};

// n / d by a multiply (Lemire, Kaser & Kurz, "Faster remainder by direct
// computation", 2019): exact for n, d < 2^32; a plain division otherwise. A
// division per cell index would cost more than the empty-cell test.
class FastDivider {
 public:
  explicit FastDivider(std::size_t d) : d_(std::max<std::size_t>(d, 1)) {
    small_ = d_ < (std::size_t(1) << 32);
    m_ = small_ ? ~std::uint64_t(0) / d_ + 1 : 0;
  }
  std::size_t operator()(std::size_t n) const {
    if (small_ && n < (std::size_t(1) << 32)) {
      __extension__ using U128 = unsigned __int128;
      return std::size_t((U128(m_) * n) >> 64);
    }
    return n / d_;
  }

 private:
  std::size_t d_;
  std::uint64_t m_ = 0;
  bool small_ = true;
};

template <class T>
class AxisAlignedCells {
 public:
  struct Cell {
    float u[8];  // corner i + 2j + 4k
    glm::vec3 p0, size;
  };
  // Small integer types: densities and values tabulated by raw value.
  static constexpr bool kTabulated = std::is_integral_v<T> && sizeof(T) <= 2;
  // for_each_count_run is there (cell_by_cell_kernel.hpp).
  static constexpr bool kCountsByRuns = kTabulated;
  // Every cell is a box: load() sets CellInfo::affine.
  static constexpr bool kAffine = true;
  // collect_uniform is there (cell_by_cell_kernel.hpp).
  static constexpr bool kUniformBlocks = true;

  AxisAlignedCells(const StructuredVolumeObject& v, const T* values, ValueMap map,
                   const ParticleDensityTable& rho, const Threading& threading)
      : v_(v),
        values_(values),
        map_(map),
        rho_(rho),
        nx_(v.dims.x),
        ny_(v.dims.y),
        cx_(v.dims.x - 1),
        cy_(v.dims.y - 1),
        cz_(v.dims.z - 1),
        div_x_(cx_),
        div_xy_(cx_ * cy_) {
    if constexpr (kTabulated) {
      const std::size_t n = std::size_t(1) << (8 * sizeof(T));
      u_tab_.resize(n);
      rho_tab_.resize(n);
      first_tab_.resize(n);
      last_tab_.resize(n);
      for (std::size_t r = 0; r < n; ++r) {
        const T raw = T(std::int64_t(r) + std::int64_t(std::numeric_limits<T>::min()));
        u_tab_[r] = map_(float(raw));
        rho_tab_[r] = rho_.at(u_tab_[r]);
        first_tab_[r] = rho_.first_entry(u_tab_[r]);
        last_tab_[r] = rho_.last_entry(u_tab_[r]);
      }
    }
    find_live_spans(threading);
  }

  // What the count pass needs of a cell, cheaper than load(): its expected
  // particle count rho_mean * V (the same float and double arithmetic as
  // load() followed by mean_density * volume). False: no particle.
  bool load_count(std::size_t c, double& count) const {
    if constexpr (!kTabulated) {
      Cell cell{};
      CellInfo info;
      if (!load(c, cell, info)) return false;
      count = double(info.mean_density) * info.volume;
      return true;
    } else {
      const std::size_t k = div_xy_(c), r = c - k * cx_ * cy_;
      const std::size_t j = div_x_(r), i = r - j * cx_;
      const std::size_t base = (k * ny_ + j) * nx_ + i, sy = nx_, sz = nx_ * ny_;
      const T* v = values_ + base;
      // The order load() sums in.
      const float sum = rho_tab_[slot(v[0])] + rho_tab_[slot(v[1])] + rho_tab_[slot(v[sy])] +
                        rho_tab_[slot(v[sy + 1])] + rho_tab_[slot(v[sz])] +
                        rho_tab_[slot(v[sz + 1])] + rho_tab_[slot(v[sz + sy])] +
                        rho_tab_[slot(v[sz + sy + 1])];
      if (!(sum > 0.0f)) return false;
      glm::vec3 size = v_.spacing;
      if (v_.grid != GridType::Uniform) {
        const glm::vec3 p0{v_.coords[0][i], v_.coords[1][j], v_.coords[2][k]};
        size = glm::vec3(v_.coords[0][i + 1], v_.coords[1][j + 1], v_.coords[2][k + 1]) - p0;
      }
      count = double(0.125f * sum) * (double(size.x) * size.y * size.z);
      return true;
    }
  }

  // Calls fn(c, count) for every cell c in [b, e) that may hold particles,
  // in order, with load_count()'s count (the same floats and doubles): the
  // count pass row by row, without an index division per cell, each node's
  // density looked up once per cell row instead of twice. Only cells inside
  // their row's live span are looked at.
  template <class Fn>
  void for_each_count(std::size_t b, std::size_t e, Fn&& fn) const {
    if constexpr (!kTabulated) {
      for (std::size_t c = next_candidate(b, e); c < e; c = next_candidate(c + 1, e)) {
        double x = 0.0;
        if (load_count(c, x)) fn(c, x);
      }
    } else {
      for_each_count_run(b, e, [&](std::size_t c0, const double* x, std::size_t n) {
        for (std::size_t q = 0; q < n; ++q)
          if (x[q] > 0.0) fn(c0 + q, x[q]);
      });
    }
  }

  // The same counts by runs of consecutive cells (parts of rows' live
  // spans): fn(c0, x, n) with x[q] the count of cell c0 + q, 0 for a cell
  // that load() turns down. 8- and 16-bit values only (kTabulated).
  template <class Fn>
  void for_each_count_run(std::size_t b, std::size_t e, Fn&& fn) const {
    static_assert(kTabulated);
    const std::size_t sy = nx_, sz = nx_ * ny_;
    const float* rho = rho_tab_.data();
    const bool uniform = v_.grid == GridType::Uniform;
    const double vol = double(v_.spacing.x) * v_.spacing.y * v_.spacing.z;
    for (std::size_t r = div_x_(b); r * cx_ < e; ++r) {
      const std::size_t row0 = r * cx_;
      const std::size_t lo = std::max<std::size_t>(b, row0 + span_lo_[r]);
      const std::size_t hi = std::min<std::size_t>(e, row0 + span_hi_[r]);
      if (lo >= hi) continue;
      const std::size_t k = r / cy_, j = r - k * cy_;
      const T* v = values_ + (k * ny_ + j) * nx_;
      constexpr std::size_t kBlock = kMaxCountRun;
      alignas(32) double xs[kBlock];
      for (std::size_t i0 = lo - row0; i0 < hi - row0; i0 += kBlock) {
        const std::size_t n = std::min(kBlock, hi - row0 - i0);
        const T* w = v + i0;
        // Densities of the left corners of the cell, in load_count's order.
        float a0 = rho[slot(w[0])], a2 = rho[slot(w[sy])], a4 = rho[slot(w[sz])],
              a6 = rho[slot(w[sz + sy])];
        alignas(32) float sums[kBlock];
        for (std::size_t q = 0; q < n; ++q) {
          const float a1 = rho[slot(w[q + 1])], a3 = rho[slot(w[sy + q + 1])],
                      a5 = rho[slot(w[sz + q + 1])], a7 = rho[slot(w[sz + sy + q + 1])];
          sums[q] = a0 + a1 + a2 + a3 + a4 + a5 + a6 + a7;
          a0 = a1;
          a2 = a3;
          a4 = a5;
          a6 = a7;
        }
        // A cell with no positive corner density gets 0 (and load() says no).
        // Apart from the lookups, so that the compiler vectorises it.
        if (uniform) {
          std::size_t q = 0;
#if defined(__SSE2__)
          // Four cells at a time (GCC kept this loop scalar, with a branch):
          // the same float product, its exact widening, the same double
          // product, and the mask of sums > 0 (exact in double as well).
          const __m128 eighth = _mm_set1_ps(0.125f);
          const __m128d vv = _mm_set1_pd(vol), zero = _mm_setzero_pd();
          for (; q + 4 <= n; q += 4) {
            const __m128 sm = _mm_load_ps(sums + q);
            const __m128 m = _mm_mul_ps(eighth, sm);
            const __m128 sm_hi = _mm_movehl_ps(sm, sm), m_hi = _mm_movehl_ps(m, m);
            _mm_store_pd(xs + q, _mm_and_pd(_mm_cmpgt_pd(_mm_cvtps_pd(sm), zero),
                                            _mm_mul_pd(_mm_cvtps_pd(m), vv)));
            _mm_store_pd(xs + q + 2, _mm_and_pd(_mm_cmpgt_pd(_mm_cvtps_pd(sm_hi), zero),
                                                _mm_mul_pd(_mm_cvtps_pd(m_hi), vv)));
          }
#endif
          for (; q < n; ++q) xs[q] = sums[q] > 0.0f ? double(0.125f * sums[q]) * vol : 0.0;
        } else {
          for (std::size_t q = 0; q < n; ++q) {
            const std::size_t i = i0 + q;
            const glm::vec3 p0{v_.coords[0][i], v_.coords[1][j], v_.coords[2][k]};
            const glm::vec3 size =
                glm::vec3(v_.coords[0][i + 1], v_.coords[1][j + 1], v_.coords[2][k + 1]) - p0;
            xs[q] = sums[q] > 0.0f ? double(0.125f * sums[q]) * (double(size.x) * size.y * size.z)
                                   : 0.0;
          }
        }
        fn(row0 + i0, static_cast<const double*>(xs), n);
      }
    }
  }

  // The first cell at or after c (and before e) that may hold particles: cells
  // of a row outside its live span have zero density at all eight corners, the
  // same cells load() turns down, found without loading them.
  std::size_t next_candidate(std::size_t c, std::size_t e) const {
    while (c < e) {
      const std::size_t r = div_x_(c), i = c - r * cx_;
      if (i < span_lo_[r]) return std::min(e, r * cx_ + span_lo_[r]);
      if (i < span_hi_[r]) return c;
      c = (r + 1) * cx_;
    }
    return e;
  }

  std::size_t cell_count() const {
    return v_.dims.x < 2 || v_.dims.y < 2 || v_.dims.z < 2 ? 0 : cx_ * cy_ * cz_;
  }

  bool load(std::size_t c, Cell& cell, CellInfo& info) const {
    const std::size_t k = div_xy_(c), r = c - k * cx_ * cy_;
    const std::size_t j = div_x_(r), i = r - j * cx_;
    return load_at(i, j, k, cell, info, true, true, frame());
  }

  // Calls fn(c, cell, info, code) for every cell c of [b, e) whose code in
  // `marks` (kBits bits per cell, cell c - b at bit kBits * (c - b)) is not
  // 0, in order, loaded as load() loads it but row by row, with no index
  // division per cell. The density bound only when `bound` (the uniform
  // sampler does not use it); the mean density (info.mean_density) only for
  // kBits = 1 and for code 3: codes 1 and 2 of kBits = 2 are the cell's
  // count already (cell_by_cell_kernel.hpp).
  template <int kBits, class Fn>
  void for_each_marked(std::size_t b, std::size_t e, const std::uint64_t* marks, bool bound,
                       Fn&& fn) const {
    constexpr std::size_t kPerWord = 64 / kBits;
    Cell cell{};
    CellInfo info;
    // In a local: read through the members, every cell reloaded them (the
    // fill's float stores could alias them).
    const Frame fr = frame();
    for (std::size_t r = div_x_(b); r * cx_ < e; ++r) {
      const std::size_t row0 = r * cx_;
      const std::size_t lo = std::max(b, row0) - b, hi = std::min(e, row0 + cx_) - b;
      const std::size_t k = r / cy_, j = r - k * cy_;
      for (std::size_t w = lo / kPerWord; w * kPerWord < hi; ++w) {
        // The bits of this row's cells only.
        std::uint64_t keep = ~std::uint64_t(0);
        if (w * kPerWord < lo) keep <<= kBits * (lo % kPerWord);
        if (hi < (w + 1) * kPerWord) keep &= (std::uint64_t(1) << (kBits * (hi % kPerWord))) - 1;
        for_each_code<kBits>(
            marks[w], keep, [&](std::size_t q, unsigned code) __attribute__((always_inline)) {
              const std::size_t c = b + w * kPerWord + q;
              if (load_at(c - row0, j, k, cell, info, bound, kBits == 1 || code == 3, fr))
                fn(c, cell, info, code);
            });
      }
    }
  }

  // The uniform sampler's fill of one set (two-bit marks, as for_each_marked)
  // by blocks (uniform_block.hpp), for uniform grids only (uniform_grid()):
  // each particle of a marked cell, in order, goes into `block` with its key
  // (draw 1, 2, ... of the cell's CellRandom for block.prefix), its cell's
  // corner values and corner; flush(block) runs when the block is full, and
  // the caller flushes what is left. count3(c, info): the count of a cell of
  // code 3, whose density load() has set. kChains (Metropolis, whose
  // particles of a cell are a chain): cells of code 2 and 3 are not put in
  // the block but handed, loaded as for_each_marked loads them, to
  // chain(c, cell, info, code), in their turn.
  bool uniform_grid() const {
    return v_.grid == GridType::Uniform;
  }
  template <bool kChains, class Count, class Flush, class Chain>
  void collect_uniform(std::size_t b, std::size_t e, const std::uint64_t* marks,
                       UniformBlock& block, Count&& count3, Flush&& flush, Chain&& chain) const {
    constexpr std::size_t kPerWord = 32;
    const Frame fr = frame();
    block.size = fr.spacing;
    const std::size_t sy = fr.nx, sz = fr.nx * fr.ny;
    for (std::size_t r = div_x_(b); r * cx_ < e; ++r) {
      const std::size_t row0 = r * cx_;
      const std::size_t lo = std::max(b, row0) - b, hi = std::min(e, row0 + cx_) - b;
      const std::size_t k = r / cy_, j = r - k * cy_;
      // load_at's corner, its y and z once per row.
      const float y0 = fr.origin.y + fr.spacing.y * float(j);
      const float z0 = fr.origin.z + fr.spacing.z * float(k);
      const T* row = fr.values + (k * fr.ny + j) * fr.nx;
      for (std::size_t w = lo / kPerWord; w * kPerWord < hi; ++w) {
        std::uint64_t keep = ~std::uint64_t(0);
        if (w * kPerWord < lo) keep <<= 2 * (lo % kPerWord);
        if (hi < (w + 1) * kPerWord) keep &= (std::uint64_t(1) << (2 * (hi % kPerWord))) - 1;
        for_each_code<2>(
            marks[w], keep, [&](std::size_t q, unsigned code) __attribute__((always_inline)) {
              const std::size_t c = b + w * kPerWord + q, i = c - row0;
              if (kChains && code >= 2) {
                chain_cell(c, i, j, k, fr, code, chain);
                return;
              }
              if (code == 3) {
                collect_many(c, i, j, k, fr, block, count3, flush);
                return;
              }
              // Room for both particles of code 2 first, so that no corner value
              // is kept across the flush (and block.n is not reloaded per store).
              std::size_t at = block.n;
              if (at + 2 > UniformBlock::kSize) {
                flush(block);
                at = block.n;
              }
              // load_at's corner values and corner (size_t to float as int64_t:
              // the same value below 2^63, without the unsigned conversion's test).
              const T* v = row + i;
              const float u[8] = {node_u(v[0], fr),       node_u(v[1], fr),
                                  node_u(v[sy], fr),      node_u(v[sy + 1], fr),
                                  node_u(v[sz], fr),      node_u(v[sz + 1], fr),
                                  node_u(v[sz + sy], fr), node_u(v[sz + sy + 1], fr)};
              const float x0 = fr.origin.x + fr.spacing.x * float(std::int64_t(i));
              for (unsigned d = 1; d <= code; ++d, ++at) {
                block.cell[at] = c;
                block.draw[at] = d;
                block.p0[0][at] = x0;
                block.p0[1][at] = y0;
                block.p0[2][at] = z0;
                for (int m = 0; m < 8; ++m) block.u[m][at] = u[m];
              }
              block.n = at;
            });
      }
    }
  }

  // What load_at reads of the grid for every cell.
  struct Frame {
    glm::vec3 origin, spacing;
    const T* values;
    const float* u_tab;
    std::size_t nx, ny;
    bool uniform;
  };
  Frame frame() const {
    return {v_.origin, v_.spacing, values_, u_tab_.data(), nx_, ny_, v_.grid == GridType::Uniform};
  }

  // A node's normalised value, as load_at reads it.
  [[gnu::always_inline]] float node_u(T raw, const Frame& fr) const {
    if constexpr (kTabulated) return fr.u_tab[slot(raw)];
    return map_(float(raw));
  }

  // load() of cell (i, j, k). Without `density` the cell is taken to be live
  // and info.mean_density and info.volume are left alone.
  [[gnu::always_inline]] bool load_at(std::size_t i, std::size_t j, std::size_t k, Cell& cell,
                                      CellInfo& info, bool bound, bool density,
                                      const Frame& fr) const {
    const std::size_t nx = fr.nx, ny = fr.ny;
    const std::size_t base = (k * ny + j) * nx + i, sx = 1, sy = nx, sz = nx * ny;
    const T* values = fr.values;
    const std::size_t off[8] = {0, sx, sy, sx + sy, sz, sz + sx, sz + sy, sz + sx + sy};
    if constexpr (kTabulated) {
      // Small integer types: table lookups by raw value instead of
      // conversions. A cell whose node densities are all 0 gets no particle
      // (its count is their mean): that test comes first and is all most
      // cells of a real volume need.
      T raw[8];
      for (int n = 0; n < 8; ++n) raw[n] = values[base + off[n]];
      if (density) {
        float sum = 0.0f;
        for (int n = 0; n < 8; ++n) sum += rho_tab_[slot(raw[n])];
        if (!(sum > 0.0f)) return false;
        info.mean_density = 0.125f * sum;
      }
      for (int n = 0; n < 8; ++n) cell.u[n] = node_u(raw[n], fr);
      if (bound) {
        T lo = raw[0], hi = raw[0];
        for (int n = 0; n < 8; ++n) {
          lo = std::min(lo, raw[n]);
          hi = std::max(hi, raw[n]);
        }
        info.max_density = rho_.max_over_entries(first_tab_[slot(lo)], last_tab_[slot(hi)]);
      }
    } else {
      float lo = 2.0f, hi = -2.0f;
      for (int n = 0; n < 8; ++n) {
        const float u = node_u(values[base + off[n]], fr);
        cell.u[n] = u;
        lo = std::min(lo, u);
        hi = std::max(hi, u);
      }
      float sum = 0.0f;
      for (int n = 0; n < 8; ++n) sum += rho_.at(cell.u[n]);
      if (!(sum > 0.0f)) return false;
      info.mean_density = 0.125f * sum;
      if (bound) info.max_density = rho_.max_over(lo, hi);
    }
    if (fr.uniform) {
      cell.p0 = fr.origin + fr.spacing * glm::vec3(float(i), float(j), float(k));
      cell.size = fr.spacing;
    } else {
      cell.p0 = {v_.coords[0][i], v_.coords[1][j], v_.coords[2][k]};
      cell.size =
          glm::vec3(v_.coords[0][i + 1], v_.coords[1][j + 1], v_.coords[2][k + 1]) - cell.p0;
    }
    if (density) info.volume = double(cell.size.x) * cell.size.y * cell.size.z;
    info.affine = true;
    return true;
  }

  // collect_uniform's cells of code 3: their count from their density, and
  // as many particles, flushing as the block fills.
  template <class Count, class Flush>
  [[gnu::noinline]] void collect_many(std::size_t c, std::size_t i, std::size_t j, std::size_t k,
                                      const Frame& fr, UniformBlock& block, Count& count3,
                                      Flush& flush) const {
    Cell cell{};
    CellInfo info;
    // The count pass marked the cell 3 from the same density sum, so it is
    // live; if it were not, info would be the last cell's: skip it, as the
    // cell-by-cell fill does.
    if (!load_at(i, j, k, cell, info, false, true, fr)) return;
    const std::uint64_t n = count3(c, info);
    for (std::uint64_t d = 1; d <= n; ++d) {
      if (block.n == UniformBlock::kSize) flush(block);
      const std::size_t at = block.n++;
      block.cell[at] = c;
      block.draw[at] = d;
      for (int a = 0; a < 3; ++a) block.p0[a][at] = cell.p0[a];
      for (int m = 0; m < 8; ++m) block.u[m][at] = cell.u[m];
    }
  }

  // collect_uniform's cells for chain().
  template <class Chain>
  [[gnu::noinline]] void chain_cell(std::size_t c, std::size_t i, std::size_t j, std::size_t k,
                                    const Frame& fr, unsigned code, Chain& chain) const {
    Cell cell{};
    CellInfo info;
    if (load_at(i, j, k, cell, info, false, code == 3, fr)) chain(c, cell, info, code);
  }

  // Particle q's cell in a block of collect_uniform, as load() loads it for
  // the uniform and Metropolis samplers (without the density).
  Cell block_cell(const UniformBlock& block, std::size_t q) const {
    Cell cell;
    for (int m = 0; m < 8; ++m) cell.u[m] = block.u[m][q];
    cell.p0 = {block.p0[0][q], block.p0[1][q], block.p0[2][q]};
    cell.size = block.size;
    return cell;
  }

  // Inlined into the fill loop: a call per particle costs more than the
  // interpolation.
  [[gnu::always_inline]] PointSample sample(const Cell& c, const glm::vec3& r,
                                            bool gradient) const {
    PointSample s;
    s.position = c.p0 + r * c.size;
    const float* u = c.u;
    const Trilinear<float> t = trilinear(u, r.x, r.y, r.z);
    s.u = t.u;
    if (gradient) {
      const float gx0 = (u[1] - u[0]) + r.y * ((u[3] - u[2]) - (u[1] - u[0]));
      const float gx1 = (u[5] - u[4]) + r.y * ((u[7] - u[6]) - (u[5] - u[4]));
      s.gradient =
          glm::vec3(gx0 + r.z * (gx1 - gx0),
                    (t.u10 - t.u00) + r.z * ((t.u11 - t.u01) - (t.u10 - t.u00)), t.u1 - t.u0) /
          c.size;
    }
    return s;
  }

 private:
  const StructuredVolumeObject& v_;
  const T* values_;
  ValueMap map_;
  const ParticleDensityTable& rho_;
  static std::size_t slot(T raw) {
    return std::size_t(std::int64_t(raw) - std::int64_t(std::numeric_limits<T>::min()));
  }
  bool node_live(std::size_t id) const {
    if constexpr (kTabulated) return rho_tab_[slot(values_[id])] > 0.0f;
    return rho_.at(map_(float(values_[id]))) > 0.0f;
  }

  // t where the live raw values are exactly those >= t (a transfer function
  // transparent below some value, as most are), else -1; 8-bit values only.
  int live_threshold() const {
    if constexpr (!std::is_same_v<T, std::uint8_t>) {
      return -1;
    } else {
      int t = 256;
      while (t > 0 && rho_tab_[std::size_t(t - 1)] > 0.0f) --t;
      for (int r = 0; r < t; ++r)
        if (rho_tab_[std::size_t(r)] > 0.0f) return -1;
      return t < 256 ? t : -1;
    }
  }

  // For every cell row (j, k): the cells [span_lo, span_hi) between the first
  // and the last with a corner of positive density. Cost: one pass over the
  // node rows, from both ends until a live node, in parallel.
  void find_live_spans(const Threading& threading) {
    if (cell_count() == 0) return;
    const std::size_t nz = cz_ + 1, rows = ny_ * nz;
    std::vector<std::uint32_t> first(rows), last(rows);  // [first, last): live nodes
    const int live_from = live_threshold();
    parallel_for(rows, 256, threading, [&](std::size_t b, std::size_t e) {
      for (std::size_t r = b; r < e; ++r) {
        const std::size_t base = r * nx_;
        std::size_t f = 0, l = nx_;
#if defined(__SSE2__)
        if constexpr (std::is_same_v<T, std::uint8_t>) {
          if (live_from >= 0) {
            // 16 nodes at a time: live where max(v, t) == v, v >= t.
            const __m128i t = _mm_set1_epi8(char(std::uint8_t(live_from)));
            auto live_mask = [&](std::size_t at) {
              const __m128i v =
                  _mm_loadu_si128(reinterpret_cast<const __m128i*>(values_ + base + at));
              return unsigned(_mm_movemask_epi8(_mm_cmpeq_epi8(_mm_max_epu8(v, t), v)));
            };
            for (; f + 16 <= nx_; f += 16)
              if (const unsigned m = live_mask(f)) {
                f += unsigned(std::countr_zero(m));
                break;
              }
            while (f < nx_ && !node_live(base + f)) ++f;
            // Down to f, which is live (or nx_, and nothing is).
            for (; l >= f + 16; l -= 16)
              if (const unsigned m = live_mask(l - 16)) {
                l -= unsigned(std::countl_zero(m << 16));
                break;
              }
          }
        }
#endif
        while (f < nx_ && !node_live(base + f)) ++f;
        while (l > f && !node_live(base + l - 1)) --l;
        first[r] = std::uint32_t(f);
        last[r] = std::uint32_t(l);
      }
    });
    span_lo_.assign(cy_ * cz_, 0);
    span_hi_.assign(cy_ * cz_, 0);
    for (std::size_t k = 0; k < cz_; ++k)
      for (std::size_t j = 0; j < cy_; ++j) {
        std::size_t f = nx_, l = 0;
        for (std::size_t dk = 0; dk < 2; ++dk)
          for (std::size_t dj = 0; dj < 2; ++dj) {
            const std::size_t r = (k + dk) * ny_ + j + dj;
            if (first[r] >= last[r]) continue;
            f = std::min<std::size_t>(f, first[r]);
            l = std::max<std::size_t>(l, last[r]);
          }
        if (f >= l) continue;
        // Cell i has corners i and i + 1: live for i in [f - 1, l).
        span_lo_[k * cy_ + j] = std::uint32_t(f > 0 ? f - 1 : 0);
        span_hi_[k * cy_ + j] = std::uint32_t(std::min(l, cx_));
      }
  }

  std::size_t nx_, ny_, cx_, cy_, cz_;
  std::vector<std::uint32_t> span_lo_, span_hi_;  // per cell row k * cy + j
  std::vector<float> u_tab_, rho_tab_;            // by raw value, for kTabulated types
  std::vector<int> first_tab_, last_tab_;
  FastDivider div_x_, div_xy_;
};

template <class T>
class CurvilinearCells {
 public:
  using Cell = IsoCell;

  CurvilinearCells(const StructuredVolumeObject& v, const T* values, ValueMap map,
                   const ParticleDensityTable& rho)
      : v_(v), values_(values), map_(map), rho_(rho) {}

  std::size_t cell_count() const {
    const glm::uvec3 d = v_.dims;
    return d.x < 2 || d.y < 2 || d.z < 2 ? 0 : std::size_t(d.x - 1) * (d.y - 1) * (d.z - 1);
  }

  bool load(std::size_t c, Cell& cell, CellInfo& info) const {
    const std::size_t cx = v_.dims.x - 1, cy = v_.dims.y - 1;
    const unsigned i = unsigned(c % cx), j = unsigned((c / cx) % cy), k = unsigned(c / (cx * cy));
    // VTK hexahedron order.
    static constexpr unsigned o[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                                         {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
    float lo = 2.0f, hi = -2.0f, sum = 0.0f;
    cell.type = CellType::Hexahedra;
    cell.nodes = 8;
    for (int n = 0; n < 8; ++n) {
      const std::size_t id = v_.index(i + o[n][0], j + o[n][1], k + o[n][2]);
      cell.u[n] = map_(float(values_[id]));
      lo = std::min(lo, cell.u[n]);
      hi = std::max(hi, cell.u[n]);
    }
    info.max_density = rho_.max_over(lo, hi);
    if (!(info.max_density > 0.0f)) return false;
    for (int n = 0; n < 8; ++n) {
      const std::size_t id = v_.index(i + o[n][0], j + o[n][1], k + o[n][2]);
      cell.p[n] = v_.points[id];
      sum += rho_.at(cell.u[n]);
    }
    info.mean_density = sum / 8.0f;
    info.volume = finish_iso_cell(cell);
    info.affine = false;
    return info.volume > 0.0;
  }

  PointSample sample(const Cell& c, const glm::vec3& r, bool gradient) const {
    return iso_sample(c, r, gradient);
  }

 private:
  const StructuredVolumeObject& v_;
  const T* values_;
  ValueMap map_;
  const ParticleDensityTable& rho_;
};

}  // namespace tsubu::detail
