// KVSML (KVS's XML format), written here as kvs::KVSML*Object writes it:
// internal text, external ascii and binary data arrays of both byte orders.
#include <gtest/gtest.h>

#include <bit>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "io/io_test_util.hpp"
#include "support/scratch_dir.hpp"

namespace tsubu {
namespace {

using test::contains;
namespace fs = std::filesystem;

TEST(KvsmlReader, UniformStructuredVolumeWithCommaSeparatedText) {
  const auto r = test::import_text("v.kvsml", R"(<?xml version="1.0"?>
<KVSML>
  <Object type="StructuredVolumeObject">
    <StructuredVolumeObject resolution="2 2 1" grid_type="uniform">
      <Node><Value veclen="1" label="density"><DataArray type="ushort">1, 2, 3 65535</DataArray></Value></Node>
    </StructuredVolumeObject>
  </Object>
</KVSML>)");
  EXPECT_EQ(r.report.format, FileFormat::Kvsml);
  const auto& v = std::get<StructuredVolumeObject>(r.object);
  EXPECT_EQ(v.dims, glm::uvec3(2, 2, 1));
  EXPECT_EQ(v.values.type(), DataType::U16);
  EXPECT_EQ(v.values.at(3), 65535.0);
  EXPECT_EQ(r.report.selected_array, "density");
}

using KvsmlFiles = test::ScratchDirTest;

TEST_F(KvsmlFiles, RectilinearWithExternalBigEndianBinary) {
  std::string be;
  for (float f : {10.0f, 20.0f, 30.0f, 40.0f}) {
    std::uint32_t u = std::bit_cast<std::uint32_t>(f);
    u = __builtin_bswap32(u);
    be.append(reinterpret_cast<const char*>(&u), 4);
  }
  put("value.dat", be);
  put("coord.dat", "0 3 0 2 5\n");
  const std::string f = put("r.kvsml", R"(<KVSML><Object type="StructuredVolumeObject">
<StructuredVolumeObject resolution="2 2 1" grid_type="rectilinear"><Node>
<Value veclen="1"><DataArray type="float" file="value.dat" format="binary" endian="big"/></Value>
<Coord><DataArray type="float" file="coord.dat" format="ascii"/></Coord>
</Node></StructuredVolumeObject></Object></KVSML>)");
  const ImportResult r = import_file(f);
  const auto& v = std::get<StructuredVolumeObject>(r.object);
  EXPECT_EQ(v.grid, GridType::Rectilinear);
  EXPECT_EQ(v.coords[0][1], 3.0f);
  EXPECT_EQ(v.coords[2][0], 5.0f);
  EXPECT_EQ(v.values.at(2), 30.0);
}

TEST(KvsmlReader, TetrahedraWithNodeValues) {
  const auto r = test::import_text("t.kvsml", R"(<KVSML><Object type="UnstructuredVolumeObject">
<UnstructuredVolumeObject cell_type="tetrahedra">
<Node nnodes="5"><Value veclen="1"><DataArray type="double">0 1 2 3 4</DataArray></Value>
<Coord><DataArray type="float">0 0 0  1 0 0  0 1 0  0 0 1  1 1 1</DataArray></Coord></Node>
<Cell ncells="2"><Connection><DataArray type="uint">0 1 2 3  1 2 3 4</DataArray></Connection></Cell>
</UnstructuredVolumeObject></Object></KVSML>)");
  const auto& u = std::get<UnstructuredVolumeObject>(r.object);
  EXPECT_EQ(u.cell_count(), 2u);
  EXPECT_EQ(u.cell(1)[3], 4u);
  EXPECT_EQ(u.positions[4], glm::vec3(1, 1, 1));
  EXPECT_EQ(u.values.at(4), 4.0);
}

TEST(KvsmlReader, ErrorsNameTheElement) {
  Error e = test::import_error("e.kvsml", R"(<KVSML><Object type="UnstructuredVolumeObject">
<UnstructuredVolumeObject cell_type="tetrahedra">
<Node nnodes="4"><Coord><DataArray type="float">0 0 0 1 0 0 0 1 0 0 0 1</DataArray></Coord></Node>
<Cell ncells="1"><Connection><DataArray type="int">0 1 2 9</DataArray></Connection></Cell>
</UnstructuredVolumeObject></Object></KVSML>)");
  EXPECT_TRUE(contains(e.what(), "e.kvsml:4: byte ")) << e.what();
  EXPECT_TRUE(contains(e.what(), "KVSML/Object/UnstructuredVolumeObject/Cell/Connection"))
      << e.what();
  EXPECT_TRUE(contains(e.what(), "cell 0 refers to node 9")) << e.what();

  e = test::import_error("p.kvsml", R"(<KVSML><Object type="UnstructuredVolumeObject">
<UnstructuredVolumeObject cell_type="prism"><Node nnodes="1"><Coord><DataArray type="float">0 0 0</DataArray></Coord></Node>
</UnstructuredVolumeObject></Object></KVSML>)");
  EXPECT_EQ(e.kind(), ErrorKind::Parse);
  EXPECT_TRUE(contains(e.what(), "expected a <Cell> element")) << e.what();

  e = test::import_error("q.kvsml", R"(<KVSML><Object type="UnstructuredVolumeObject">
<UnstructuredVolumeObject cell_type="quadratic prism"><Node nnodes="1"><Coord><DataArray type="float">0 0 0</DataArray></Coord></Node>
</UnstructuredVolumeObject></Object></KVSML>)");
  EXPECT_TRUE(contains(e.what(), "unknown cell_type 'quadratic prism'")) << e.what();
}

}  // namespace
}  // namespace tsubu
