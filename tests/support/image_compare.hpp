// Golden-image comparison for tests.
//
// The metric (docs/testing.md): compare 8-bit RGBA. A pixel is *clearly wrong*
// when any channel differs by more than `pixel_tolerance` (default 8/255, far
// above rounding). An image matches when at most `max_wrong_fraction` of its
// pixels (default 0.05%) are clearly wrong AND the mean absolute channel
// difference is at most `max_mean_difference` (default 0.5/255). Rounding
// noise passes; a one-pixel shift, a changed colour or a missing object fails
// (tests/core/image_compare_test.cpp shows each).
#pragma once

#include <string>

#include <gtest/gtest.h>

#include "tsubu/render/framebuffer.hpp"

namespace tsubu::test {

struct CompareTolerance {
  int pixel_tolerance = 8;             // in 1/255 steps
  double max_wrong_fraction = 0.0005;  // of all pixels
  double max_mean_difference = 0.5;    // in 1/255 steps, over all channels
};

struct CompareResult {
  bool same_size = false;
  std::size_t wrong_pixels = 0;
  double wrong_fraction = 0.0;
  double mean_difference = 0.0;  // in 1/255 steps
  int max_difference = 0;        // in 1/255 steps
  bool matches = false;
  std::string summary() const;
};

CompareResult compare_images(const Image& actual, const Image& expected,
                             const CompareTolerance& tol = {});

// Compares `actual` with tests/golden/<name>.png. On a mismatch writes
// <build>/tests/output/<name>.actual.png and <name>.diff.png (differences
// amplified, clearly wrong pixels in red) and returns a failure message.
// With TSUBU_WRITE_GOLDEN=1 in the environment it writes the golden instead
// (tools/regenerate_goldens.sh does that and prints the command).
::testing::AssertionResult matches_golden(const Image& actual, const std::string& name,
                                          const CompareTolerance& tol = {});

// A copy shifted right by dx and down by dy pixels (edges repeated), for tests
// that show the comparison catches a shift.
Image shifted(const Image& img, int dx, int dy);

}  // namespace tsubu::test
