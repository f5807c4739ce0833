// The internal Embree wrapper and the BVH cache.
#include "render/embree_scene.hpp"

#include <atomic>
#include <thread>

#include <gtest/gtest.h>

#include "render/build_cache.hpp"
#include "render/surface_geometry.hpp"
#include "render/surface_hits.hpp"

namespace tsubu::detail {
namespace {

PolygonObject unit_quad(float z = 0.0f) {
  PolygonObject o;
  o.positions = Array<glm::vec3>{{-1, -1, z}, {1, -1, z}, {1, 1, z}, {-1, 1, z}};
  o.triangles = Array<glm::uvec3>{{0, 1, 2}, {0, 2, 3}};
  return o;
}

Ray down_ray(float x, float y) {
  Ray r;
  r.origin = {x, y, 5};
  r.direction = {0, 0, -1};
  return r;
}

TEST(EmbreeScene, TriangleHitAtExpectedDistance) {
  const PolygonObject o = unit_quad(1.0f);
  auto s = EmbreeScene::triangles(o.positions.span(), o.triangles.span(), {});
  EXPECT_EQ(s->primitive_count(), 2u);
  const SurfaceMaterial m = SurfaceMaterial::of(o, glm::mat4(1.0f));
  SurfaceQuery q;
  init_query(q, m, QueryMode::Nearest);
  SurfaceHit h;
  ASSERT_TRUE(nearest_hit(s->handle(), q, down_ray(0.5f, -0.5f), 0.0f, 100.0f, h));
  EXPECT_FLOAT_EQ(h.t, 4.0f);
  EXPECT_EQ(h.prim, 0u);
  ASSERT_TRUE(nearest_hit(s->handle(), q, down_ray(-0.5f, 0.5f), 0.0f, 100.0f, h));
  EXPECT_EQ(h.prim, 1u);
  EXPECT_FALSE(nearest_hit(s->handle(), q, down_ray(3.0f, 0.0f), 0.0f, 100.0f, h));
  // Behind the ray's [t0, t1] window: no hit.
  EXPECT_FALSE(nearest_hit(s->handle(), q, down_ray(0.5f, -0.5f), 0.0f, 3.9f, h));
}

TEST(EmbreeScene, CollectSeesEveryLayerInOrderAcrossBatches) {
  // 70 stacked quads: more than two batches of kCollectBatch hits.
  PolygonObject o;
  o.positions = Array<glm::vec3>();
  o.triangles = Array<glm::uvec3>();
  const int layers = 70;
  for (int i = 0; i < layers; ++i) {
    // Built back to front so that primitive order is not depth order.
    const float z = -float(i) * 0.01f;
    const std::uint32_t b = std::uint32_t(o.positions.size());
    for (auto p :
         {glm::vec3(-1, -1, z), glm::vec3(1, -1, z), glm::vec3(1, 1, z), glm::vec3(-1, 1, z)})
      o.positions.vector().push_back(p);
    o.triangles.vector().push_back({b, b + 1, b + 2});
    o.triangles.vector().push_back({b, b + 2, b + 3});
  }
  auto s = EmbreeScene::triangles(o.positions.span(), o.triangles.span(), {});
  const SurfaceMaterial m = SurfaceMaterial::of(o, glm::mat4(1.0f));
  SurfaceQuery q;
  init_query(q, m, QueryMode::Collect);
  SurfaceShader shader;
  std::vector<float> ts;
  const Ray r = down_ray(0.3f, -0.6f);
  for_each_surface_layer(s->handle(), q, shader, r, r, 0.0f, 100.0f, [&](const SurfaceLayer& l) {
    ts.push_back(l.t);
    return true;
  });
  ASSERT_EQ(ts.size(), std::size_t(layers));
  for (int i = 1; i < layers; ++i) EXPECT_LT(ts[i - 1], ts[i]);
}

TEST(BuildCache, FingerprintIsTheSameForAnyThreadCount) {
  std::vector<std::uint32_t> data(300000);
  for (std::size_t i = 0; i < data.size(); ++i) data[i] = std::uint32_t(i * 2654435761u);
  const auto a = fingerprint(data.data(), data.size() * 4, Threading{1});
  const auto b = fingerprint(data.data(), data.size() * 4, Threading{2});
  EXPECT_EQ(a, b);
  data[123456] ^= 1;
  EXPECT_NE(a, fingerprint(data.data(), data.size() * 4, Threading{1}));
  // A tail shorter than a word still counts.
  unsigned char bytes[13] = {};
  const auto c = fingerprint(bytes, 13, {});
  bytes[12] = 1;
  EXPECT_NE(c, fingerprint(bytes, 13, {}));
}

TEST(BuildCache, ReusesTheBvhRebuildsOnEditAndReleasesDeadObjects) {
  SurfaceCache cache;
  auto o = std::make_unique<PolygonObject>(unit_quad());
  auto g1 = polygon_geometry(*o, cache, {});
  auto g2 = polygon_geometry(*o, cache, {});
  EXPECT_EQ(g1.get(), g2.get());  // built once, reused
  // A shallow copy shares the arrays: same BVH.
  auto copy = std::make_unique<PolygonObject>(*o);
  EXPECT_EQ(polygon_geometry(*copy, cache, {}).get(), g1.get());
  // Edited in place: same identity, new content, new BVH.
  o->positions[0].x = -2.0f;
  auto g3 = polygon_geometry(*o, cache, {});
  EXPECT_NE(g3.get(), g1.get());
  EXPECT_EQ(cache.size(), 2u);
  // While a copy holds the arrays the entries stay.
  o.reset();
  PolygonObject other = unit_quad(3.0f);
  (void)polygon_geometry(other, cache, {});
  EXPECT_EQ(cache.size(), 3u);
  // Once nothing holds them, the next lookup releases both; a drawable's
  // shared_ptr keeps its BVH usable meanwhile.
  copy.reset();
  (void)polygon_geometry(other, cache, {});
  EXPECT_EQ(cache.size(), 1u);
  ASSERT_TRUE(g1->scene);
  EXPECT_EQ(g1->scene->primitive_count(), 2u);
}

TEST(BuildCache, ConcurrentCallersShareOneBuild) {
  BuildCache<int> cache;
  std::atomic<int> builds{0};
  CacheKey key;
  key.content = 42;
  std::vector<std::thread> threads;
  std::vector<const int*> got(8);
  for (int i = 0; i < 8; ++i)
    threads.emplace_back([&, i] {
      got[i] = cache
                   .get(key, {},
                        [&] {
                          ++builds;
                          std::this_thread::sleep_for(std::chrono::milliseconds(20));
                          return std::make_shared<const int>(7);
                        })
                   .get();
    });
  for (auto& t : threads) t.join();
  EXPECT_EQ(builds.load(), 1);
  for (const int* p : got) EXPECT_EQ(p, got[0]);
}

TEST(BuildCache, KeepsAtMostCapacityEntries) {
  BuildCache<int> cache(3);
  for (int i = 0; i < 10; ++i) {
    CacheKey key;
    key.content = std::uint64_t(i);
    cache.get(key, {}, [&] { return std::make_shared<const int>(i); });
  }
  EXPECT_EQ(cache.size(), 3u);
}

}  // namespace
}  // namespace tsubu::detail
