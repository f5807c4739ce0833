// VolumeLayout: the padded and the bricked copies of a volume's values
// (lib/render/march_values.hpp) hold the same values, and every renderer path
// draws the same bytes from them as from the object's own array.
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "render/march_values.hpp"
#include "render/volume_drawable.hpp"
#include "render/volume_simd.hpp"
#include "tsubu/filter/analytic_volumes.hpp"
#include "tsubu/render/framebuffer.hpp"
#include "volume_test_util.hpp"

namespace tsubu {
namespace {

using detail::NodeStrides;

TEST(VolumeLayout, PadsStridesThatShareCacheSets) {
  // 256³ floats: slices of 256 KiB (a multiple of 1 KiB) get one 64-byte line
  // more, rows of 1 KiB stay.
  EXPECT_EQ(detail::padded_strides({256, 256, 256}, 4), (NodeStrides{256, 256 * 256 + 16}));
  // Rows of 4 KiB get a line more too; the slice of 8 padded rows (33280
  // bytes) is not a multiple of 1 KiB and stays.
  EXPECT_EQ(detail::padded_strides({1024, 8, 8}, 4), (NodeStrides{1040, 1040 * 8}));
  // u16 slices of 8 KiB: 32 nodes more; doubles of 32 KiB slices: 8 more.
  EXPECT_EQ(detail::padded_strides({64, 64, 64}, 2), (NodeStrides{64, 64 * 64 + 32}));
  EXPECT_EQ(detail::padded_strides({64, 64, 9}, 8), (NodeStrides{64, 64 * 64 + 8}));
  // The MRI volume's 301 x 370 bytes and small volumes stay dense.
  EXPECT_EQ(detail::padded_strides({301, 370, 316}, 1), detail::dense_strides({301, 370, 316}));
  EXPECT_EQ(detail::padded_strides({2, 2, 2}, 4), detail::dense_strides({2, 2, 2}));
  EXPECT_EQ(detail::padded_strides({1, 1, 7}, 1), detail::dense_strides({1, 1, 7}));
  // Every padded slice is an odd number of lines: consecutive slices start in
  // every L1 set in turn.
  for (const glm::ivec3 n : {glm::ivec3(256), glm::ivec3(128, 64, 3), glm::ivec3(512, 512, 2)})
    for (std::size_t e : {1u, 2u, 4u, 8u}) {
      const NodeStrides s = detail::padded_strides(n, e);
      if (s == detail::dense_strides(n)) continue;
      EXPECT_EQ(std::size_t(s.z) * e % 64, 0u);
      EXPECT_EQ(std::size_t(s.z) * e / 64 % 2, 1u) << n.x << " " << n.y << " " << e;
    }
}

TEST(VolumeLayout, CopyHoldsTheValuesAtItsStrides) {
  const glm::uvec3 dims(32, 16, 5);  // u16 slices of 1 KiB: padded
  const auto v = test::make_volume<std::uint16_t>(
      dims, [](int i, int j, int k) { return double(i + 37 * j + 611 * k); });
  const NodeStrides s = detail::padded_strides(glm::ivec3(dims), 2);
  ASSERT_NE(s, detail::dense_strides(glm::ivec3(dims)));
  const detail::MarchValues m(v, s, {});
  const std::uint16_t* src = v.values.get_if<std::uint16_t>()->data();
  const std::uint16_t* p = m.data<std::uint16_t>();
  for (unsigned k = 0; k < dims.z; ++k)
    for (unsigned j = 0; j < dims.y; ++j)
      for (unsigned i = 0; i < dims.x; ++i)
        ASSERT_EQ(p[k * s.z + j * s.y + i], src[v.index(i, j, k)]) << i << " " << j << " " << k;
  EXPECT_EQ(m.bytes(), std::size_t(s.z) * dims.z * 2);
}

TEST(VolumeLayout, CopiedOncePerDataAndLayout) {
  auto v = marschner_lobb(16);
  const NodeStrides s = detail::padded_strides({16, 16, 16}, 4);
  detail::MacroCellCache cache;
  const auto a = cache.march_values(v, s, {});
  StructuredVolumeObject shallow = v;  // shares the values: same data
  EXPECT_EQ(cache.march_values(shallow, s, {}), a);
  EXPECT_EQ(cache.march_value_builds(), 1u);
  v.values = v.values.clone();  // new storage: copied again
  EXPECT_NE(cache.march_values(v, s, {}), a);
  EXPECT_EQ(cache.march_value_builds(), 2u);
}

// A volume of value type T on a 32 x 32 x 20 grid (slices of 1 KiB x sizeof(T):
// padded), uniform or rectilinear.
template <class T>
StructuredVolumeObject layout_volume(bool rectilinear) {
  const glm::uvec3 dims(32, 32, 20);
  const double offset = std::is_signed_v<T> ? -100.0 : 0.0;
  auto v = test::make_volume<T>(dims, [&](int i, int j, int k) {
    const glm::vec3 p = (glm::vec3(i, j, k) + 0.5f) / glm::vec3(dims);
    return offset + 200.0 * double(marschner_lobb_value(2.0f * p - 1.0f));
  });
  if (rectilinear) {
    v.grid = GridType::Rectilinear;
    for (int a = 0; a < 3; ++a) {
      v.coords[a] = Array<float>(dims[a]);
      for (unsigned i = 0; i < dims[a]; ++i)
        v.coords[a][i] = float(i) + 0.3f * float(i % 3) * float(i > 0 && i + 1 < dims[a]);
    }
  }
  return v;
}

struct Drawn {
  PassBuffer buffer{40, 40};
  std::size_t copies = 0;  // padded
  std::size_t bricks = 0;  // bricked
};

Drawn draw(const StructuredVolumeObject& v, VolumeLayout layout, detail::VolumeMode mode,
           bool shaded, VolumeGradient gradient, int macro_cell_voxels = 4) {
  VolumeRenderParams p;
  p.step_voxels = 0.6f;
  p.macro_cell_voxels = macro_cell_voxels;
  p.layout = layout;
  p.gradient = gradient;
  p.transfer_function = TransferFunction(
      {{0.0f, {0.0f, 0.0f, 0.6f}}, {0.5f, {0.1f, 0.9f, 0.2f}}, {1.0f, {1, 0.1f, 0}}},
      {{0.0f, 0.0f}, {0.4f, 0.0f}, {0.5f, 0.3f}, {0.6f, 0.0f}, {1.0f, 0.9f}});
  if (shaded) {
    p.shading.model = ShadingModel::BlinnPhong;
    p.shading.specular = 0.4f;
  }
  Camera c = Camera::look_at_bounds(v.bounds(), {1.0f, -1.6f, 0.9f}, 40, 40, 30.0f);
  c.up = {0, 0, 1};
  const CameraFrame cam(c);
  Light head;
  head.direction = glm::normalize(c.center - c.eye);
  FrameContext f;
  f.camera = &cam;
  f.seed = 7;
  if (shaded) f.lights = std::span<const Light>(&head, 1);
  auto cache = std::make_shared<detail::MacroCellCache>();
  const auto d = detail::make_volume_drawable(Object(v), p, mode, f, *cache, "test");
  Drawn out;
  const std::uint32_t passes = mode == detail::VolumeMode::Stochastic ? 3u : 1u;
  d->begin_passes(passes, {});  // where the compositor would: the bricks are made here
  for (std::uint32_t pass = 0; pass < passes; ++pass)
    d->render_tile(TileContext{Tile{0, 0, 40, 40}, pass}, out.buffer);
  out.copies = cache->march_value_builds();
  out.bricks = cache->march_brick_builds();
  return out;
}

template <class T>
void expect_same_bytes_in_every_layout() {
  for (const bool rectilinear : {false, true}) {
    const auto v = layout_volume<T>(rectilinear);
    struct Case {
      detail::VolumeMode mode;
      bool shaded;
      VolumeGradient gradient;
    };
    for (const Case c : {Case{detail::VolumeMode::Exact, false, VolumeGradient::Auto},
                         Case{detail::VolumeMode::Exact, true, VolumeGradient::NodeDifferences},
                         Case{detail::VolumeMode::Exact, true, VolumeGradient::SampleDifferences},
                         Case{detail::VolumeMode::Stochastic, false, VolumeGradient::Auto}}) {
      SCOPED_TRACE(testing::Message() << "rectilinear " << rectilinear << ", stochastic "
                                      << (c.mode == detail::VolumeMode::Stochastic) << ", shaded "
                                      << c.shaded << ", gradient " << int(c.gradient));
      const Drawn given = draw(v, VolumeLayout::AsGiven, c.mode, c.shaded, c.gradient);
      const Drawn padded = draw(v, VolumeLayout::Padded, c.mode, c.shaded, c.gradient);
      const Drawn bricked = draw(v, VolumeLayout::Bricked, c.mode, c.shaded, c.gradient);
      const Drawn automatic = draw(v, VolumeLayout::Auto, c.mode, c.shaded, c.gradient);
      // Only the exact unshaded SIMD march of a uniform float grid reads bricks;
      // everywhere else Bricked is Padded.
      const bool bricks = std::is_same_v<T, float> && !rectilinear &&
                          c.mode == detail::VolumeMode::Exact && !c.shaded &&
                          detail::volume_simd_enabled();
      EXPECT_EQ(given.copies + given.bricks, 0u);
      EXPECT_EQ(padded.copies, 1u);
      EXPECT_EQ(padded.bricks, 0u);
      EXPECT_EQ(bricked.copies, bricks ? 0u : 1u);
      EXPECT_EQ(bricked.bricks, bricks ? 1u : 0u);
      // Small: within Auto's budget.
      EXPECT_EQ(automatic.copies, bricks ? 0u : 1u);
      EXPECT_EQ(automatic.bricks, bricks ? 1u : 0u);
      double drawn = 0.0;
      for (const glm::vec4& px : given.buffer.color) drawn += px.a;
      EXPECT_GT(drawn, 5.0);
      EXPECT_EQ(given.buffer.color, padded.buffer.color);
      EXPECT_EQ(given.buffer.depth, padded.buffer.depth);
      EXPECT_EQ(given.buffer.color, bricked.buffer.color);
      EXPECT_EQ(given.buffer.depth, bricked.buffer.depth);
      EXPECT_EQ(given.buffer.color, automatic.buffer.color);
    }
  }
}

TEST(VolumeLayout, SameBytesInEveryLayoutU8) {
  expect_same_bytes_in_every_layout<std::uint8_t>();
}
TEST(VolumeLayout, SameBytesInEveryLayoutI16) {
  expect_same_bytes_in_every_layout<std::int16_t>();
}
TEST(VolumeLayout, SameBytesInEveryLayoutU16) {
  expect_same_bytes_in_every_layout<std::uint16_t>();
}
TEST(VolumeLayout, SameBytesInEveryLayoutF32) {
  expect_same_bytes_in_every_layout<float>();
}
TEST(VolumeLayout, SameBytesInEveryLayoutF64) {
  expect_same_bytes_in_every_layout<double>();
}

TEST(VolumeLayout, BricksHoldTheNodesOfTheirCells) {
  // 37 x 18 x 17 nodes: 3 x 2 x 1 bricks, the last ones partly past the grid.
  const glm::uvec3 dims(37, 18, 17);
  const auto v = test::make_volume<float>(
      dims, [](int i, int j, int k) { return double(i + 41 * j + 997 * k) + 0.25; });
  ASSERT_TRUE(detail::MarchBricks::applies(v));
  const detail::MarchBricks m(v, {});
  using B = detail::MarchBricks;
  EXPECT_EQ(m.bricks(), glm::ivec3(3, 2, 1));
  EXPECT_EQ(m.bytes(), B::bytes_for(glm::ivec3(dims)));
  EXPECT_EQ(m.bytes(), std::size_t(6 * B::kBrick) * sizeof(float));
  const float* src = v.values.get_if<float>()->data();
  // Every cell's 8 corners, read as the march reads them.
  for (unsigned k = 0; k + 1 < dims.z; ++k)
    for (unsigned j = 0; j + 1 < dims.y; ++j)
      for (unsigned i = 0; i + 1 < dims.x; ++i) {
        const glm::ivec3 b = glm::ivec3(i, j, k) / B::kCells, l = glm::ivec3(i, j, k) % B::kCells;
        const float* c = m.data() + ((b.z * m.bricks().y + b.y) * m.bricks().x + b.x) * B::kBrick +
                         l.x + l.y * B::kRow + l.z * B::kSlice;
        for (int dz = 0; dz < 2; ++dz)
          for (int dy = 0; dy < 2; ++dy)
            for (int dx = 0; dx < 2; ++dx)
              ASSERT_EQ(c[dx + dy * B::kRow + dz * B::kSlice], src[v.index(i + dx, j + dy, k + dz)])
                  << i << " " << j << " " << k;
      }
  // Not bricked: other value types, a single-node axis.
  EXPECT_FALSE(detail::MarchBricks::applies(layout_volume<double>(false)));
  EXPECT_FALSE(detail::MarchBricks::applies(marschner_lobb(1)));
  EXPECT_FALSE(detail::MarchBricks::applies(
      test::make_volume<float>({9, 1, 9}, [](int, int, int) { return 1.0; })));
}

TEST(VolumeLayout, BricksCopiedOncePerData) {
  auto v = marschner_lobb(20);
  detail::MacroCellCache cache;
  const auto a = cache.march_bricks(v, {});
  StructuredVolumeObject shallow = v;
  EXPECT_EQ(cache.march_bricks(shallow, {}), a);
  EXPECT_EQ(cache.march_brick_builds(), 1u);
  v.values = v.values.clone();
  EXPECT_NE(cache.march_bricks(v, {}), a);
  EXPECT_EQ(cache.march_brick_builds(), 2u);
}

// The bricked march against the object's array where cells and rays cross
// brick edges: grids of one brick, of a brick and a node, of several partial
// bricks; macro-cells the size of the bricks (whose number the march reuses),
// smaller, larger, automatic, and no skipping; steps and views that put
// samples on brick faces.
TEST(VolumeLayout, BrickedSameBytesAcrossBrickEdges) {
  if (!detail::volume_simd_enabled()) GTEST_SKIP() << "no SIMD march on this CPU";
  for (const glm::uvec3 dims : {glm::uvec3(2, 2, 2), glm::uvec3(17, 17, 17), glm::uvec3(33, 20, 18),
                                glm::uvec3(40, 31, 47)}) {
    auto v = test::make_volume<float>(dims, [&](int i, int j, int k) {
      const glm::vec3 p = (glm::vec3(i, j, k) + 0.5f) / glm::vec3(dims);
      return double(marschner_lobb_value(2.0f * p - 1.0f));
    });
    for (const int mcv : {0, 4, 16, 32, -1}) {
      for (const float step : {1.0f, 0.37f}) {
        for (const glm::vec3 dir : {glm::vec3(1.0f, -1.6f, 0.9f), glm::vec3(0.0f, 0.0f, 1.0f),
                                    glm::vec3(-0.3f, 1.0f, 0.05f)}) {
          SCOPED_TRACE(testing::Message()
                       << dims.x << "x" << dims.y << "x" << dims.z << ", macro-cells " << mcv
                       << ", step " << step << ", view " << dir.x << " " << dir.y << " " << dir.z);
          const auto frame = [&](VolumeLayout layout, std::size_t& bricks) {
            VolumeRenderParams p;
            p.step_voxels = step;
            p.macro_cell_voxels = std::max(mcv, 0);
            p.empty_space_skipping = mcv >= 0;
            p.layout = layout;
            p.transfer_function = TransferFunction(
                {{0.0f, {0.0f, 0.0f, 0.6f}}, {0.5f, {0.1f, 0.9f, 0.2f}}, {1.0f, {1, 0.1f, 0}}},
                {{0.0f, 0.0f},
                 {0.45f, 0.0f},
                 {0.5f, 0.4f},
                 {0.55f, 0.0f},
                 {0.8f, 0.0f},
                 {1.0f, 0.9f}});
            p.transfer_function.set_range(0.0f, 1.0f);
            Camera c = Camera::look_at_bounds(v.bounds(), dir, 40, 40, 30.0f);
            if (std::abs(dir.z) > 0.9f) c.up = {0, 1, 0};
            const CameraFrame cam(c);
            FrameContext f;
            f.camera = &cam;
            auto cache = std::make_shared<detail::MacroCellCache>();
            const auto d = detail::make_volume_drawable(Object(v), p, detail::VolumeMode::Exact, f,
                                                        *cache, "test");
            PassBuffer out(40, 40);
            d->begin_passes(1, {});
            d->render_tile(TileContext{Tile{0, 0, 40, 40}, 0}, out);
            bricks = cache->march_brick_builds();
            return out;
          };
          std::size_t none = 0, one = 0;
          const PassBuffer given = frame(VolumeLayout::AsGiven, none);
          const PassBuffer bricked = frame(VolumeLayout::Bricked, one);
          EXPECT_EQ(none, 0u);
          EXPECT_EQ(one, 1u);
          double drawn = 0.0;
          for (const glm::vec4& px : given.color) drawn += px.a;
          EXPECT_GT(drawn, 0.1);
          EXPECT_EQ(given.color, bricked.color);
          EXPECT_EQ(given.depth, bricked.depth);
        }
      }
    }
  }
}

// Auto keeps the object's array where no stride needs padding (no copy).
TEST(VolumeLayout, AutoCopiesOnlyWhereAStrideNeedsIt) {
  const auto v = marschner_lobb(21);  // slices of 1764 bytes
  EXPECT_EQ(
      draw(v, VolumeLayout::Auto, detail::VolumeMode::Exact, false, VolumeGradient::Auto).copies,
      0u);
  EXPECT_EQ(
      draw(v, VolumeLayout::Padded, detail::VolumeMode::Exact, false, VolumeGradient::Auto).copies,
      0u);
}

// The frame's decisions say when the values are marched from a copy, and its size.
TEST(VolumeLayout, TheCopyIsReported) {
  // 32 x 32 x 20 floats, slices of 1040 nodes: a copy of 83200 bytes.
  const auto v = layout_volume<float>(false);
  const auto decisions = [&](VolumeLayout layout) {
    VolumeRenderParams p;
    p.layout = layout;
    Camera c = Camera::look_at_bounds(v.bounds(), {1.0f, -1.6f, 0.9f}, 24, 24, 30.0f);
    Scene s = test::volume_scene(v, std::make_shared<RayCastingRenderer>(p), c);
    std::string all;
    for (const std::string& d : test::render_once(s).stats.decisions) all += d + "\n";
    return all;
  };
  EXPECT_NE(decisions(VolumeLayout::Padded)
                .find("values marched from a padded copy (slices one "
                      "cache line longer, 81 KiB)"),
            std::string::npos)
      << decisions(VolumeLayout::Padded);
  EXPECT_EQ(decisions(VolumeLayout::AsGiven).find("copy"), std::string::npos);
  // 2 x 2 x 2 bricks of 4928 floats: 157696 bytes.
  if (detail::volume_simd_enabled()) {
    EXPECT_NE(decisions(VolumeLayout::Auto)
                  .find("values marched from a bricked copy (16³ cells a brick with their 17³ "
                        "nodes, 154 KiB)"),
              std::string::npos)
        << decisions(VolumeLayout::Auto);
  }
  // An exact composite traces the object's array: no bricks are made.
  VolumeRenderParams p;
  Camera c = Camera::look_at_bounds(v.bounds(), {1.0f, -1.6f, 0.9f}, 24, 24, 30.0f);
  Scene s = test::volume_scene(v, std::make_shared<RayCastingRenderer>(p), c);
  RenderOptions o;
  o.mode = RenderMode::Exact;
  o.threading.threads = 1;
  std::string all;
  for (const std::string& d : render(s, o).stats.decisions) all += d + "\n";
  EXPECT_NE(all.find("mode exact"), std::string::npos) << all;
  EXPECT_EQ(all.find("copy"), std::string::npos) << all;
}

TEST(VolumeLayout, UnknownLayoutIsAnError) {
  const auto v = marschner_lobb(8);
  EXPECT_THROW(draw(v, VolumeLayout(7), detail::VolumeMode::Exact, false, VolumeGradient::Auto),
               Error);
}

}  // namespace
}  // namespace tsubu
