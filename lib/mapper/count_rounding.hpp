// The count pass's stochastic rounding over a run of consecutive cells of one
// set, four cells at a time: the same counts as
// stochastic_round(x[q], CellRandom(prefix, c0 + q).count_uniform()) cell by
// cell (cell_by_cell_kernel.hpp), in integer and IEEE double operations that
// give those bits exactly. AVX2 at run time, else the same lanes in SSE2.
// Internal to the library.
#pragma once

#include <cstddef>
#include <cstdint>

#include "mapper/hash_lanes.hpp"

namespace tsubu::detail {

// n[q] = the count of cell c0 + q, for q < count; x[q] its expected count,
// 0 <= x[q] < 2^52 or NaN (NaN and x <= 0 give 0). Scalar: the cell-by-cell
// definition itself (what the tests compare the lanes with).
void stochastic_round_run(std::uint64_t prefix, std::uint64_t c0, const double* x,
                          std::size_t count, std::uint32_t* n, LaneIsa isa);

}  // namespace tsubu::detail
