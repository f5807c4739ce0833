// Empty-space skipping: macro-cell min/max, the transparency test, the cache,
// and that skipping never changes an image.
#include "render/macro_cells.hpp"

#include <algorithm>
#include <cmath>
#include <thread>

#include <gtest/gtest.h>

#include "render/volume_ray_integrator.hpp"
#include "render/volume_simd.hpp"
#include "render/volume_test_util.hpp"
#include "tsubu/core/random.hpp"
#include "tsubu/filter/analytic_volumes.hpp"

namespace tsubu {
namespace {

TEST(MacroCells, MinMaxCoverEveryNodeABricksSamplesRead) {
  // Odd sizes, a NaN node: compare with brute force over each brick's nodes.
  auto v = test::make_volume({19, 10, 7}, [](int i, int j, int k) {
    return double(to_unit_float(mix64(std::uint64_t(i + 100 * j + 10000 * k))));
  });
  v.values.get_if<float>()->data()[v.index(5, 5, 3)] = std::nanf("");
  const detail::MacroCells mc = detail::build_macro_cells(v, 4, Threading{2});
  ASSERT_EQ(mc.bricks, glm::ivec3(5, 3, 2));
  for (int bz = 0; bz < 2; ++bz)
    for (int by = 0; by < 3; ++by)
      for (int bx = 0; bx < 5; ++bx) {
        float lo = INFINITY, hi = -INFINITY;
        for (int k = bz * 4; k <= std::min(bz * 4 + 4, 6); ++k)
          for (int j = by * 4; j <= std::min(by * 4 + 4, 9); ++j)
            for (int i = bx * 4; i <= std::min(bx * 4 + 4, 18); ++i) {
              const float x = float(v.values.at(v.index(i, j, k)));
              if (std::isnan(x)) continue;
              lo = std::min(lo, x);
              hi = std::max(hi, x);
            }
        const std::size_t b = mc.index({bx, by, bz});
        EXPECT_EQ(mc.min[b], lo);
        EXPECT_EQ(mc.max[b], hi);
      }
}

TEST(MacroCells, TransparentImpliesTransferFunctionMaxOpacityZero) {
  TransferFunction tf = TransferFunction::preset(ColorMapPreset::Rainbow);
  tf.set_opacities(
      {{0.0f, 0.0f}, {0.4f, 0.0f}, {0.5f, 0.08f}, {0.6f, 0.0f}, {0.8f, 0.0f}, {1.0f, 0.5f}});
  const detail::VolumeClassifier cls(tf, 0.0, 1.0, 1.0f);
  int transparent = 0;
  for (int i = 0; i < 200; ++i)
    for (int w = 0; w < 40; w += 3) {
      const float u0 = float(i) / 200.0f, u1 = std::min(u0 + float(w) / 200.0f, 1.0f);
      if (cls.transparent(u0, u1)) {
        ++transparent;
        EXPECT_EQ(tf.max_opacity_normalized(u0, u1), 0.0f) << u0 << ".." << u1;
      }
    }
  EXPECT_GT(transparent, 100);
  EXPECT_TRUE(cls.transparent(0.1f, 0.35f));
  EXPECT_FALSE(cls.transparent(0.1f, 0.45f));
  EXPECT_TRUE(cls.transparent(1.0f, 0.0f));  // empty range: a brick of NaN only
}

// brick_radii against brute force: the max-norm distance (in bricks) to the
// nearest brick that is not transparent, 0 on those, the cap where there is
// none; bricks outside the grid count as transparent.
TEST(MacroCells, BrickRadiiAreChebyshevDistances) {
  detail::MacroCells mc;
  mc.bricks = {13, 7, 9};
  const std::size_t n = std::size_t(mc.bricks.x) * mc.bricks.y * mc.bricks.z;
  for (int density : {0, 2, 20, 120}) {
    std::vector<std::uint8_t> empty(n);
    for (std::size_t i = 0; i < n; ++i)
      empty[i] = int(mix64(i * 7919u + std::uint64_t(density)) % 1000) >= density;
    const std::vector<std::uint8_t> r = detail::brick_radii(mc, empty);
    ASSERT_EQ(r.size(), n);
    int multi = 0;
    for (int z = 0; z < mc.bricks.z; ++z)
      for (int y = 0; y < mc.bricks.y; ++y)
        for (int x = 0; x < mc.bricks.x; ++x) {
          int want = empty[mc.index({x, y, z})] ? detail::kMaxBrickRadius : 0;
          for (int c = 0; c < mc.bricks.z; ++c)
            for (int b = 0; b < mc.bricks.y; ++b)
              for (int a = 0; a < mc.bricks.x; ++a)
                if (!empty[mc.index({a, b, c})])
                  want =
                      std::min(want, std::max({std::abs(a - x), std::abs(b - y), std::abs(c - z)}));
          EXPECT_EQ(int(r[mc.index({x, y, z})]), want) << x << " " << y << " " << z;
          multi += want > 1;
        }
    if (density > 0) {
      EXPECT_GT(multi, 0);
    }
  }
}

VolumeRenderParams skip_params(bool skip) {
  VolumeRenderParams p;
  p.step_voxels = 0.7f;
  p.transfer_function = TransferFunction::preset(ColorMapPreset::Rainbow);
  p.transfer_function.set_opacities(
      {{0.0f, 0.0f}, {0.4f, 0.0f}, {0.5f, 0.3f}, {0.6f, 0.0f}, {0.8f, 0.0f}, {1.0f, 0.5f}});
  p.empty_space_skipping = skip;
  p.macro_cell_voxels = 4;
  return p;
}

TEST(EmptySpaceSkipping, DoesNotChangeTheImage) {
  const auto v = marschner_lobb(41);
  // Some bricks really are skipped under this transfer function.
  const detail::MacroCells mc = detail::build_macro_cells(v, 4, Threading{1});
  const detail::VolumeClassifier cls(skip_params(true).transfer_function, 0.0, 1.0, 0.7f);
  const auto empty = detail::empty_bricks(mc, cls);
  const auto skipped = std::count(empty.begin(), empty.end(), 1);
  EXPECT_GT(skipped, long(empty.size() / 10));
  EXPECT_LT(skipped, long(empty.size()));
  Camera oblique = Camera::look_at_bounds(v.bounds(), {1.0f, -1.6f, 0.9f}, 40, 40);
  oblique.up = {0, 0, 1};
  for (const Camera& cam : {oblique, test::ortho_down_z({0, 0, 0}, 2.0f, 48)})
    for (bool stochastic : {false, true}) {
      const auto make = [&](bool skip) -> std::shared_ptr<const Renderer> {
        if (stochastic) return std::make_shared<StochasticUniformGridRenderer>(skip_params(skip));
        return std::make_shared<RayCastingRenderer>(skip_params(skip));
      };
      const Image on = test::render_once(test::volume_scene(v, make(true), cam), 4).image;
      const Image off = test::render_once(test::volume_scene(v, make(false), cam), 4).image;
      EXPECT_EQ(on.color, off.color) << (stochastic ? "stochastic" : "exact");
      EXPECT_EQ(on.depth, off.depth);
    }
}

// The leaps past a transparent cube of bricks land on the first sample past its
// far face: a wall whose value rises from 0 at x = 21 to 1 (any value above 0
// is visible under the ramp) behind empty space that the Chebyshev radii
// cross several bricks at a time; steps longer than a voxel put the first
// sample past a cube's face more than a node beyond it, where it has
// opacity. Landing one sample too far, or a radius one brick too large,
// changes the image.
TEST(EmptySpaceSkipping, LeapsLandOnTheFirstSamplePastTheCube) {
  const auto v = test::make_volume({46, 38, 41}, [](int i, int j, int k) {
    const double blob =
        std::sqrt((i - 8.0) * (i - 8.0) + (j - 30.0) * (j - 30.0) + (k - 9.0) * (k - 9.0));
    return std::max({0.0, std::min(1.0, (i - 21) / 6.0), 1.0 - blob / 2.5});
  });
  VolumeRenderParams p;
  p.transfer_function = TransferFunction::preset(ColorMapPreset::Rainbow);
  p.transfer_function.set_opacities({{0.0f, 0.0f}, {1.0f, 0.6f}});
  p.transfer_function.set_range(0.0, 1.0);
  p.termination_alpha = 1.0f;
  for (int b : {2, 4}) {
    p.macro_cell_voxels = b;
    const detail::VolumeClassifier cls(p.transfer_function, 0.0, 1.0, 1.0f);
    detail::MacroCellCache cache;
    const auto cells = cache.get(v, b, cls, {});
    const std::size_t n = cells.cells->min.size();
    EXPECT_GT(std::count_if(cells.empty->begin(), cells.empty->begin() + long(n),
                            [](std::uint8_t r) { return r > 2; }),
              long(n / 10))
        << b;
    Camera oblique = Camera::look_at_bounds(v.bounds(), {-1.0f, 0.35f, 0.2f}, 48, 40);
    oblique.up = {0, 0, 1};
    Camera side = Camera::look_at_bounds(v.bounds(), {-1.0f, -0.1f, -0.05f}, 40, 40);
    side.projection = Projection::Orthographic;
    for (const Camera& cam : {oblique, side})
      for (float step : {2.5f, 1.7f, 0.9f})
        for (bool simd : {true, false}) {
          detail::set_volume_simd(simd);
          p.step_voxels = step;
          p.empty_space_skipping = true;
          const Image on =
              test::render_once(test::volume_scene(v, std::make_shared<RayCastingRenderer>(p), cam))
                  .image;
          p.empty_space_skipping = false;
          const Image off =
              test::render_once(test::volume_scene(v, std::make_shared<RayCastingRenderer>(p), cam))
                  .image;
          EXPECT_EQ(on.color, off.color) << b << " " << step << " " << simd;
          EXPECT_EQ(on.depth, off.depth) << b << " " << step << " " << simd;
        }
    detail::set_volume_simd(true);
  }
}

// Every sample a leap skips lies in the node box of the cube it leaps (the
// bricks' ranges hold only their own nodes), also where rounding of the exit
// would put the last one outside: rays from far away (positions lose bits to
// cancellation) with steps of a hundredth of a voxel, through bricks of 2.
TEST(EmptySpaceSkipping, LeapsSkipOnlySamplesInsideTheCube) {
  const auto v = marschner_lobb(29);
  const glm::ivec3 dims(v.dims);
  const VolumeRenderParams p = skip_params(true);
  const detail::VolumeClassifier cls(p.transfer_function, 0.0, 1.0, 0.013f);
  detail::MacroCellCache cache;
  const auto cells = cache.get(v, 2, cls, {});
  const auto view = test::uniform_view(v, cls, cells, 0.013f);
  const Bounds box = v.bounds();
  long leaps = 0, checked = 0, shortened = 0;
  for (std::uint64_t i = 0; i < 6000; ++i) {
    const auto u = [&](int c) { return to_unit_float(mix64(i * 8 + std::uint64_t(c))); };
    const glm::vec3 at = box.min + (box.max - box.min) * glm::vec3(u(0), u(1), u(2));
    const glm::vec3 dir =
        glm::normalize(glm::vec3(u(3) - 0.5f, u(4) - 0.5f, u(5) - 0.5f) + glm::vec3(0, 0, 1e-3f));
    detail::VolumeRay ray;
    ray.origin = at - (700.0f + 300.0f * u(6)) * dir;
    ray.direction = dir;
    Ray r{ray.origin, dir};
    if (!clip_ray_to_box(r, box, ray.s0, ray.s1)) continue;
    detail::RayMarch<float, detail::UniformMap> m;
    m.begin(view, ray);
    const auto& mr = m.map_ray();
    detail::VolumeSample smp;
    while (m.k() < m.count()) {
      const std::int64_t k = m.k();
      const bool tail = k == m.full_steps();
      const float s =
          m.s0() +
          (tail ? float(m.full_steps()) + 0.5f * m.remainder() : float(k) + 0.5f) * view.ds;
      const detail::GridCell c = view.grid.locate(mr.index_at(s));
      const glm::ivec3 b = c.i >> view.cells->shift;
      const int radius = view.empty[view.cells->index(b)];
      m.step(view, smp);
      if (radius == 0) continue;
      ++leaps;
      glm::ivec3 lo, hi;
      view.cells->node_range(b, radius, dims, lo, hi);
      const float exit = mr.exit(lo, hi);
      const double next = std::floor(double(exit - m.s0()) / double(view.ds) - 0.5) + 1.0;
      if (std::int64_t(std::min(next, double(m.full_steps()))) > m.k()) ++shortened;
      // Checked here without sample_within (what the march uses): the cell
      // the skipped sample locates reads only nodes of the box with a
      // non-zero weight.
      for (std::int64_t j = k + 1; j < m.k(); ++j, ++checked) {
        const detail::GridCell cj =
            view.grid.locate(mr.index_at(m.s0() + (float(j) + 0.5f) * view.ds));
        for (int a = 0; a < 3; ++a) {
          const int last = cj.f[a] > 0.0f ? cj.i[a] + 1 : cj.i[a];
          ASSERT_TRUE(cj.i[a] >= lo[a] && last <= hi[a])
              << "ray " << i << " leap from " << k << " to " << m.k() << ", sample " << j
              << ", axis " << a;
        }
      }
    }
  }
  EXPECT_GT(leaps, 1000);
  EXPECT_GT(checked, 100000);
  EXPECT_GT(shortened, 0);  // the check did bring some leaps back
}

// KVS's default transfer function (a linear ramp from 0) over data whose
// background sits at the bottom of the range, as in an MRI: background bricks
// are transparent (entry 0 has opacity 0 and a value exactly at an entry does
// not weigh the next), and skipping them changes nothing.
TEST(EmptySpaceSkipping, BackgroundAtTheRangeFloorIsSkipped) {
  const detail::VolumeClassifier ramp(TransferFunction(), 0.0, 130.0, 0.5f);
  EXPECT_TRUE(ramp.transparent(0.0f, 0.0f));
  EXPECT_FALSE(ramp.transparent(0.0f, 0.01f));
  EXPECT_FALSE(ramp.transparent(3.0f, 3.0f));
  const auto v = test::make_volume<std::uint8_t>({33, 30, 27}, [](int i, int j, int k) {
    const double r =
        std::sqrt((i - 16.0) * (i - 16.0) + (j - 15.0) * (j - 15.0) + (k - 13.0) * (k - 13.0));
    return r < 9.0 ? 130.0 * (1.0 - r / 9.0) : 0.0;
  });
  const detail::MacroCells mc = detail::build_macro_cells(v, 4, Threading{1});
  const detail::VolumeClassifier cls(TransferFunction(), 0.0, 130.0, 0.5f);
  const auto empty = detail::empty_bricks(mc, cls);
  EXPECT_GT(std::count(empty.begin(), empty.end(), 1), long(empty.size() / 2));
  const Camera cam = Camera::look_at_bounds(v.bounds(), {0.3f, -0.8f, 0.5f}, 32, 32);
  for (bool stochastic : {false, true}) {
    const auto make = [&](bool skip) -> std::shared_ptr<const Renderer> {
      VolumeRenderParams p;
      p.empty_space_skipping = skip;
      p.macro_cell_voxels = 4;
      if (stochastic) return std::make_shared<StochasticUniformGridRenderer>(p);
      return std::make_shared<RayCastingRenderer>(p);
    };
    const Image on = test::render_once(test::volume_scene(v, make(true), cam), 4).image;
    const Image off = test::render_once(test::volume_scene(v, make(false), cam), 4).image;
    EXPECT_EQ(on.color, off.color);
    EXPECT_EQ(on.depth, off.depth);
  }
}

TEST(EmptySpaceSkipping, CacheRebuildsOnlyWhenDataChanges) {
  auto v = marschner_lobb(17);
  auto r = std::make_shared<RayCastingRenderer>(skip_params(true));
  const Camera cam = Camera::look_at_bounds(v.bounds(), {0, 0, 1}, 8, 8);
  test::render_once(test::volume_scene(v, r, cam));
  test::render_once(test::volume_scene(v, r, cam));
  StructuredVolumeObject shallow = v;  // shares the values: same data
  test::render_once(test::volume_scene(shallow, r, cam));
  EXPECT_EQ(r->macro_cell_builds(), 1u);
  v.values = v.values.clone();  // new storage: rebuilt
  test::render_once(test::volume_scene(v, r, cam));
  EXPECT_EQ(r->macro_cell_builds(), 2u);

  // The flags follow the transfer function; min/max do not.
  detail::MacroCellCache cache;
  const detail::VolumeClassifier a(skip_params(true).transfer_function, 0.0, 1.0, 1.0f);
  detail::VolumeClassifier b(TransferFunction::preset(ColorMapPreset::Grayscale), 0.0, 1.0, 1.0f);
  cache.get(v, 4, a, {});
  cache.get(v, 4, a, {});
  EXPECT_EQ(cache.flag_builds(), 1u);
  cache.get(v, 4, b, {});
  EXPECT_EQ(cache.cell_builds(), 1u);
  EXPECT_EQ(cache.flag_builds(), 2u);
}

// The automatic brick size: the model's choice, checked on the empty shares
// measured for the benchmark volumes (ML 256³: 0.323 / 0.312 / 0.250 of the
// bricks of 8 / 16 / 32 transparent, where 16 was measured fastest; the MRI:
// 0.545 / 0.496 / 0.400, where 8 was), then through the cache and a frame.
TEST(EmptySpaceSkipping, AutomaticBrickSizeFollowsTheCostModel) {
  EXPECT_EQ(detail::choose_brick_size({0.323, 0.312, 0.250}), 16);
  EXPECT_EQ(detail::choose_brick_size({0.545, 0.496, 0.400}), 8);
  EXPECT_EQ(detail::choose_brick_size({0.0, 0.0, 0.0}), 32);  // nothing to skip: fewest crossings
  EXPECT_EQ(detail::choose_brick_size({0.9, 0.9, 0.9}), 32);
  EXPECT_EQ(detail::choose_brick_size({0.9, 0.5, 0.1}), 8);
  // Through the cache: the size whose flags give the least modelled cost, from
  // the flags built for each size (each once, then cached).
  const auto v = marschner_lobb(65);
  const detail::VolumeClassifier cls(skip_params(true).transfer_function, 0.0, 1.0, 1.0f);
  detail::MacroCellCache cache;
  double share[3];
  for (int i = 0; i < 3; ++i) {
    const auto r = cache.get(v, detail::kAutoBrickSizes[i], cls, {});
    const std::size_t n = r.cells->min.size();
    share[i] = double(std::count_if(r.empty->begin(), r.empty->begin() + long(n),
                                    [](std::uint8_t x) { return x != 0; })) /
               double(n);
  }
  const auto chosen = cache.get(v, 0, cls, {});
  EXPECT_EQ(chosen.cells->size, detail::choose_brick_size(share));
  EXPECT_EQ(cache.cell_builds(), 3u);
  EXPECT_EQ(cache.flag_builds(), 3u);
  // A frame says which size it used, and the image is the one of any size.
  const Camera cam = Camera::look_at_bounds(v.bounds(), {1.0f, -1.6f, 0.9f}, 24, 24);
  VolumeRenderParams p = skip_params(true);
  p.macro_cell_voxels = 0;
  const RenderResult automatic =
      test::render_once(test::volume_scene(v, std::make_shared<RayCastingRenderer>(p), cam));
  p.macro_cell_voxels = 4;
  const RenderResult four =
      test::render_once(test::volume_scene(v, std::make_shared<RayCastingRenderer>(p), cam));
  EXPECT_EQ(automatic.image.color, four.image.color);
  const std::string said = "macro-cells of " + std::to_string(chosen.cells->size) + "³ cells";
  EXPECT_TRUE(std::any_of(automatic.stats.decisions.begin(), automatic.stats.decisions.end(),
                          [&](const std::string& d) { return d.find(said) != std::string::npos; }))
      << said;
}

// The data range (when neither the transfer function nor the volume sets one)
// is computed once per data, and a set value_range wins without a sweep.
TEST(EmptySpaceSkipping, DataRangeIsCachedPerData) {
  auto v = marschner_lobb(9);
  v.value_range.reset();  // the generator sets the analytic range
  detail::MacroCellCache cache;
  const ValueRange r0 = cache.range(v);
  EXPECT_EQ(r0.min, v.range().min);
  EXPECT_EQ(r0.max, v.range().max);
  cache.range(v);
  EXPECT_EQ(cache.range_builds(), 1u);
  auto a = v.values.get_if<float>()->clone();
  a[0] = 7.0f;  // new storage with a new maximum
  v.values = a;
  EXPECT_EQ(cache.range(v).max, 7.0);
  EXPECT_EQ(cache.range_builds(), 2u);
  v.value_range = ValueRange{-1.0, 2.0};
  EXPECT_EQ(cache.range(v).min, -1.0);
  EXPECT_EQ(cache.range_builds(), 2u);
}

TEST(EmptySpaceSkipping, CacheIsSafeUnderConcurrentFrames) {
  const auto v = marschner_lobb(25);
  auto r = std::make_shared<RayCastingRenderer>(skip_params(true));
  const Scene s = test::volume_scene(v, r, Camera::look_at_bounds(v.bounds(), {1, 1, 1}, 16, 16));
  std::vector<std::uint8_t> out[4];
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&, t] { out[t] = test::render_once(s, 1, 1).image.to_rgba8(); });
  for (auto& t : threads) t.join();
  for (int t = 1; t < 4; ++t) EXPECT_EQ(out[t], out[0]);
  EXPECT_EQ(r->macro_cell_builds(), 1u);
}

}  // namespace
}  // namespace tsubu
