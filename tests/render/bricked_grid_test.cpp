// The bricked copy of a grid (lib/render/bricked_grid.hpp, measured against the
// x-major layout by BM_TrilinearFetch) must give the x-major sampler's values
// bit for bit, at brick faces, the last cell and on single-node axes.
#include "render/bricked_grid.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "render/volume_test_util.hpp"

namespace tsubu {
namespace {

TEST(BrickedGrid, SamplesEqualTheXMajorSampler) {
  for (glm::uvec3 dims : {glm::uvec3(19, 9, 17), glm::uvec3(1, 12, 1), glm::uvec3(2, 2, 2)}) {
    const auto v = test::make_volume(dims, [](int i, int j, int k) {
      return std::sin(0.9 * i) + std::cos(0.5 * j) * 0.3 + 0.01 * k * k;
    });
    const glm::ivec3 n(dims);
    const float* data = v.values.get_if<float>()->data();
    const detail::GridSampler<float> g(data, n);
    const auto b = detail::build_bricked(data, n, Threading{2});
    const detail::BrickedSampler<float> bs(*b);
    int count = 0;
    for (float z = -0.5f; z <= float(n.z) - 0.5f; z += 0.29f)
      for (float y = -0.5f; y <= float(n.y) - 0.5f; y += 0.31f)
        for (float x = -0.5f; x <= float(n.x) - 0.5f; x += 0.37f) {
          const detail::GridCell c = g.locate({x, y, z});
          ASSERT_EQ(bs.value(c), g.value(c)) << x << "," << y << "," << z;
          ++count;
        }
    EXPECT_GT(count, 20);
  }
}

}  // namespace
}  // namespace tsubu
