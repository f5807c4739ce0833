#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <vector>

#include "io/io_test_util.hpp"

namespace tsubu {
namespace {

using test::io_data;

// hybrid.inp is hybrid.vtk converted by meshio: after UCD's node orders are
// permuted into VTK's, every cell must equal the VTK file's.
TEST(AvsUcdReader, NodeOrdersMatchVtkForEveryCellType) {
  const auto v = std::get<UnstructuredVolumeObject>(import_file(io_data("hybrid.vtk")).object);
  const ImportResult r = import_file(io_data("hybrid.inp"));
  EXPECT_EQ(r.report.format, FileFormat::AvsUcd);
  const auto& u = std::get<UnstructuredVolumeObject>(r.object);
  ASSERT_EQ(u.cell_count(), v.cell_count());
  // meshio groups cells by type: match them by their node sets, then compare orders.
  std::map<std::vector<std::uint32_t>, std::size_t> by_nodes;
  for (std::size_t c = 0; c < v.cell_count(); ++c) {
    std::vector<std::uint32_t> key(v.cell(c).begin(), v.cell(c).end());
    std::sort(key.begin(), key.end());
    by_nodes[key] = c;
  }
  for (std::size_t c = 0; c < u.cell_count(); ++c) {
    std::vector<std::uint32_t> key(u.cell(c).begin(), u.cell(c).end());
    std::sort(key.begin(), key.end());
    ASSERT_TRUE(by_nodes.count(key)) << c;
    const std::size_t d = by_nodes[key];
    ASSERT_EQ(u.type_of(c), v.type_of(d)) << c;
    const auto a = u.cell(c), b = v.cell(d);
    ASSERT_TRUE(std::equal(a.begin(), a.end(), b.begin()))
        << "cell " << c << " (" << to_string(u.type_of(c)) << ")";
  }
  for (std::size_t i = 0; i < u.positions.size(); ++i) ASSERT_EQ(u.positions[i], v.positions[i]);
}

TEST(AvsUcdReader, MayaviSurfaceWithNodeAndCellData) {
  const ImportResult r = import_file(io_data("cellsnd.ascii.inp"));
  const auto& p = std::get<PolygonObject>(r.object);
  EXPECT_EQ(p.positions.size(), 13u);
  EXPECT_EQ(p.triangles.size(), 8u + 2u * 4u);
  ASSERT_EQ(r.report.arrays.size(), 3u);  // 1 node data, 2 cell data
  EXPECT_EQ(r.report.arrays[0].association, Association::Point);
  EXPECT_EQ(r.report.arrays[1].association, Association::Cell);
}

TEST(AvsUcdReader, UndefinedNodeIsAnError) {
  const Error e = test::import_error("u.inp", "# c\n2 1 0 0 0\n1 0 0 0\n2 1 0 0\n1 1 line 1 3\n");
  EXPECT_TRUE(test::contains(e.what(), "u.inp:5:")) << e.what();
  EXPECT_TRUE(test::contains(e.what(), "refers to node 3, which is not defined")) << e.what();
}

}  // namespace
}  // namespace tsubu
