#include "tsubu/core/parallel.hpp"

#include <atomic>
#include <vector>

#include <gtest/gtest.h>

namespace tsubu {
namespace {

TEST(Parallel, EveryTileOnceAndPixelsCovered) {
  for (int threads : {0, 1, 2, 3}) {
    const TileGrid grid{37, 21, 8};
    std::vector<std::atomic<int>> hits(std::size_t(37 * 21));
    parallel_for_tiles(grid, Threading{threads}, [&](const Tile& t) {
      for (int y = t.y0; y < t.y1; ++y)
        for (int x = t.x0; x < t.x1; ++x) hits[std::size_t(y) * 37 + x]++;
    });
    for (auto& h : hits) ASSERT_EQ(h.load(), 1) << "threads " << threads;
  }
}

TEST(Parallel, TileIndicesAreRowMajor) {
  const TileGrid grid{40, 20, 16};
  EXPECT_EQ(grid.tiles_x(), 3);
  EXPECT_EQ(grid.tiles_y(), 2);
  const Tile t = grid.tile(4);
  EXPECT_EQ(t.x0, 16);
  EXPECT_EQ(t.y0, 16);
  EXPECT_EQ(t.x1, 32);
  EXPECT_EQ(t.y1, 20);
}

TEST(Parallel, ForCoversRangeInFixedChunks) {
  std::vector<std::atomic<int>> hits(1000);
  parallel_for(1000, 64, Threading{2}, [&](std::size_t b, std::size_t e) {
    EXPECT_EQ(b % 64, 0u);
    for (std::size_t i = b; i < e; ++i) hits[i]++;
  });
  for (auto& h : hits) ASSERT_EQ(h.load(), 1);
}

TEST(Parallel, ThreadCountHonoured) {
  EXPECT_EQ(thread_count(Threading{3}), 3);
  EXPECT_GE(thread_count(Threading{0}), 1);
}

}  // namespace
}  // namespace tsubu

#include <mutex>
#include <set>
#include <thread>

namespace tsubu {
namespace {

TEST(Parallel, PrivateArenaReallyUsesItsThreads) {
  // With 8 threads and tiles that each wait until several threads have
  // arrived, more than 2 distinct threads must have run tiles.
  std::mutex m;
  std::set<std::thread::id> seen;
  std::atomic<int> arrived{0};
  parallel_for_tiles(TileGrid{64, 64, 8}, Threading{8}, [&](const Tile&) {
    {
      std::lock_guard<std::mutex> l(m);
      seen.insert(std::this_thread::get_id());
    }
    arrived++;
    for (int spin = 0; spin < 2000 && arrived.load() < 8; ++spin) std::this_thread::yield();
  });
  EXPECT_GT(seen.size(), 2u);
}

}  // namespace
}  // namespace tsubu
