// Whether the structured-volume drawables run the SIMD march
// (volume_simd_march.hpp) or the scalar one. Both give the same bytes; the
// switch exists so that tests can compare them and benchmarks can measure
// them in one run. Internal to the library.
#pragma once

namespace tsubu::detail {

// The CPU can run the SIMD march (AVX2).
bool volume_simd_available();

// The drawables prepared from now on use the SIMD march: the CPU has AVX2,
// the environment variable TSUBU_VOLUME_SIMD is not "0" (read once), and
// set_volume_simd(false) has not been called. Read in prepare(), never while
// rendering.
bool volume_simd_enabled();

// Tests and benchmarks: false forces the scalar march; true goes back to the
// default above.
void set_volume_simd(bool on);

// How many steps ahead the SIMD march prefetches each lane's cells:
// TSUBU_VOLUME_PREFETCH (read once, 0 to 64), else 8. A tuning knob for
// benchmarks; it never changes the image.
int volume_simd_prefetch_steps();

}  // namespace tsubu::detail
