// VTK XML (.vti .vtu .vtp): files written by VTK 9.1's own XML writers
// (tests/data/io/make_vtk_xml.py) in every data mode tsubu reads, compared with
// each other, with the legacy file they came from, and with the ranges VTK wrote.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>

#include "io/io_test_util.hpp"

namespace tsubu {
namespace {

using test::contains;
using test::import_error;
using test::import_text;
using test::io_data;

const StructuredVolumeObject& volume(const ImportResult& r) {
  return std::get<StructuredVolumeObject>(r.object);
}

// ascii; inline base64 big-endian UInt32; appended raw zlib UInt64.
TEST(VtkXmlReader, ImageDataInEveryModeMatchesVtk) {
  const ImportResult a = import_file(io_data("wavelet_ascii.vti"));
  EXPECT_EQ(a.report.format, FileFormat::VtkXml);
  const auto& va = volume(a);
  EXPECT_EQ(va.dims, glm::uvec3(10, 8, 6));
  EXPECT_EQ(va.spacing, glm::vec3(0.5f, 0.25f, 1.0f));
  EXPECT_EQ(va.origin, glm::vec3(1, 2, 3));
  ASSERT_EQ(a.report.arrays.size(), 1u);
  EXPECT_EQ(a.report.selected_array, "RTData");
  // RangeMin/RangeMax as VTK wrote them into the file.
  EXPECT_NEAR(a.report.arrays[0].min, -18.344924927, 1e-5);
  EXPECT_NEAR(a.report.arrays[0].max, 266.18762207, 1e-4);
  for (const char* f : {"wavelet_base64_be.vti", "wavelet_zlib64.vti"}) {
    const ImportResult b = import_file(io_data(f));
    const auto& vb = volume(b);
    ASSERT_EQ(vb.dims, va.dims) << f;
    ASSERT_EQ(vb.values.type(), DataType::F32) << f;
    const auto& x = *va.values.get_if<float>();
    const auto& y = *vb.values.get_if<float>();
    ASSERT_EQ(x.size(), y.size());
    for (std::size_t i = 0; i < x.size(); ++i) {
      // The ascii file holds VTK's decimal rendering of the same floats.
      ASSERT_NEAR(x[i], y[i], 1e-4f * std::max(1.0f, std::abs(y[i]))) << f << " value " << i;
    }
  }
}

// hybrid.vtk (gmsh's mesh) rewritten by vtkXMLUnstructuredGridWriter: raw
// appended UInt64 and inline base64 zlib must give the legacy reader's object.
TEST(VtkXmlReader, UnstructuredGridMatchesTheLegacyFile) {
  const ImportResult l = import_file(io_data("hybrid.vtk"));
  const auto& v = std::get<UnstructuredVolumeObject>(l.object);
  for (const char* f : {"hybrid_appended.vtu", "hybrid_zlib_base64.vtu"}) {
    const ImportResult r = import_file(io_data(f));
    const auto& u = std::get<UnstructuredVolumeObject>(r.object);
    EXPECT_EQ(r.report.cells, l.report.cells) << f;
    ASSERT_EQ(u.cell_count(), v.cell_count()) << f;
    ASSERT_EQ(u.positions.size(), v.positions.size()) << f;
    for (std::size_t i = 0; i < u.positions.size(); ++i) ASSERT_EQ(u.positions[i], v.positions[i]);
    for (std::size_t c = 0; c < u.cell_count(); ++c) {
      ASSERT_EQ(u.type_of(c), v.type_of(c));
      const auto a = u.cell(c), b = v.cell(c);
      ASSERT_TRUE(std::equal(a.begin(), a.end(), b.begin(), b.end())) << f << " cell " << c;
    }
    EXPECT_EQ(r.report.selected_array, "CellEntityIds");
    ASSERT_EQ(u.cell_values.size(), v.cell_values.size());
    for (std::size_t c = 0; c < u.cell_values.size(); ++c)
      ASSERT_EQ(u.cell_values.at(c), v.cell_values.at(c));
  }
}

TEST(VtkXmlReader, PolyDataAsciiAndBigEndianZlibAgree) {
  const ImportResult a = import_file(io_data("sphere_ascii.vtp"));
  const ImportResult b = import_file(io_data("sphere_zlib_be.vtp"));
  const auto& p = std::get<PolygonObject>(a.object);
  const auto& q = std::get<PolygonObject>(b.object);
  EXPECT_EQ(a.report.cells, 144u);  // NumberOfPolys
  EXPECT_EQ(p.positions.size(), 74u);
  ASSERT_EQ(p.triangles.size(), q.triangles.size());
  for (std::size_t t = 0; t < p.triangles.size(); ++t) ASSERT_EQ(p.triangles[t], q.triangles[t]);
  ASSERT_EQ(q.normal_binding, NormalBinding::Vertex);
  for (std::size_t i = 0; i < q.positions.size(); ++i) {
    // A sphere of radius 0.5 about the origin; normals point outwards.
    ASSERT_NEAR(glm::length(q.positions[i]), 0.5f, 1e-6f);
    ASSERT_NEAR(glm::dot(q.normals[i], q.positions[i] * 2.0f), 1.0f, 1e-5f);
    ASSERT_NEAR(glm::length(p.positions[i] - q.positions[i]), 0.0f, 1e-6f);
  }
}

// Written by hand: a 2x1x1 image with base64 data (header "CAAAAAAAAAA=" is
// UInt64 8; the data "AACAPwAAAEA=" are the floats 1 and 2) encoded separately.
const char* kImage64 = R"(<?xml version="1.0"?>
<VTKFile type="ImageData" version="1.0" byte_order="LittleEndian" header_type="UInt64">
 <ImageData WholeExtent="0 1 0 0 0 0" Origin="0 0 0" Spacing="1 1 1">
  <Piece Extent="0 1 0 0 0 0"><PointData>
   <DataArray type="Float32" Name="s" format="binary">CAAAAAAAAAA=AACAPwAAAEA=</DataArray>
  </PointData></Piece>
 </ImageData>
</VTKFile>)";

TEST(VtkXmlReader, Base64WithSeparatelyPaddedHeader) {
  const auto r = import_text("a.vti", kImage64);
  const auto& v = volume(r);
  EXPECT_EQ(v.values.at(0), 1.0);
  EXPECT_EQ(v.values.at(1), 2.0);
}

TEST(VtkXmlReader, AppendedBase64AndDetectionByContent) {
  const std::string f = R"(<VTKFile type="ImageData" byte_order="LittleEndian">
 <ImageData WholeExtent="0 1 0 0 0 0"><Piece><PointData>
   <DataArray type="Float32" Name="s" format="appended" offset="0"/>
 </PointData></Piece></ImageData>
 <AppendedData encoding="base64">_CAAAAAAAgD8AAABA</AppendedData>
</VTKFile>)";
  const auto r = import_text("no_extension", f);
  EXPECT_EQ(r.report.format, FileFormat::VtkXml);
  EXPECT_EQ(volume(r).values.at(1), 2.0);
}

TEST(VtkXmlReader, RawAppendedBigEndianUInt32) {
  std::string f = R"(<VTKFile type="ImageData" byte_order="BigEndian" header_type="UInt32">
 <ImageData WholeExtent="0 1 0 0 0 0"><Piece><PointData>
   <DataArray type="Int16" Name="s" format="appended" offset="0"/>
 </PointData></Piece></ImageData>
 <AppendedData encoding="raw">
  _)";
  f += std::string("\0\0\0\4\x01\x02\xff\xfe", 8);
  f += "\n </AppendedData>\n</VTKFile>\n";
  const auto r = import_text("be.vti", f);
  EXPECT_EQ(volume(r).values.type(), DataType::I16);
  EXPECT_EQ(volume(r).values.at(0), 258.0);
  EXPECT_EQ(volume(r).values.at(1), -2.0);
}

TEST(VtkXmlReader, ErrorsNameTheElementAndWhatWasExpected) {
  std::string bad = kImage64;
  bad[bad.find("CAAAAAAAAAA=")] = 'D';  // 12 bytes for 8
  Error e = import_error("b.vti", bad);
  EXPECT_TRUE(contains(e.what(), "b.vti:5: byte ")) << e.what();
  EXPECT_TRUE(contains(e.what(), "VTKFile/ImageData/Piece/PointData/DataArray[s]")) << e.what();
  EXPECT_TRUE(contains(e.what(), "the binary header says 12 bytes, expected 8")) << e.what();

  std::string star = kImage64;
  star[star.find("AACAP")] = '*';
  e = import_error("c.vti", star);
  EXPECT_TRUE(contains(e.what(), "invalid base64 character '*'")) << e.what();

  e = import_error(
      "d.vtu",
      "<VTKFile type=\"UnstructuredGrid\"><UnstructuredGrid></UnstructuredGrid></VTKFile>");
  EXPECT_TRUE(contains(e.what(), "expected a <Piece>")) << e.what();
  EXPECT_EQ(e.kind(), ErrorKind::Parse);

  e = import_error("e.vtm", "<VTKFile type=\"vtkMultiBlockDataSet\"></VTKFile>");
  EXPECT_EQ(e.kind(), ErrorKind::Unsupported);
  EXPECT_TRUE(contains(e.what(), "type 'vtkMultiBlockDataSet' is not supported")) << e.what();

  e = import_error("f.vtr",
                   R"(<VTKFile type="RectilinearGrid"><RectilinearGrid WholeExtent="0 1 0 0 0 0">
<Piece Extent="0 1 0 0 0 0"><PointData><DataArray type="Float32" Name="s" format="ascii">1 2</DataArray></PointData>
<Coordinates><DataArray type="Float32" format="ascii">1 0</DataArray>
<DataArray type="Float32" format="ascii">0</DataArray><DataArray type="Float32" format="ascii">0</DataArray>
</Coordinates></Piece></RectilinearGrid></VTKFile>)");
  EXPECT_TRUE(contains(e.what(), "f.vtr:3:")) << e.what();
  EXPECT_TRUE(contains(e.what(), "the x coordinates must be finite and increase strictly"))
      << e.what();
}

TEST(VtkXmlReader, RectilinearAndStructuredGridsFromVtk) {
  // Written by VTK 9.1 (make_vtk_xml.py): x 0 1 3 6, y 0 0.5 2, z -1 1; t = 0.5 i.
  const auto r = import_file(io_data("grid_zlib.vtr"));
  const auto& g = std::get<StructuredVolumeObject>(r.object);
  EXPECT_EQ(g.grid, GridType::Rectilinear);
  EXPECT_EQ(g.dims, glm::uvec3(4, 3, 2));
  EXPECT_EQ(g.coords[0][3], 6.0f);
  EXPECT_EQ(g.coords[1][1], 0.5f);
  EXPECT_EQ(g.coords[2][0], -1.0f);
  EXPECT_EQ(g.values.at(23), 11.5);

  // Point (i, j, k) at (i + j/4, j + i^2/10, k), value i + 10 j + 100 k.
  const auto s = import_file(io_data("bent_base64.vts"));
  const auto& c = std::get<StructuredVolumeObject>(s.object);
  EXPECT_EQ(c.grid, GridType::Curvilinear);
  EXPECT_EQ(c.dims, glm::uvec3(3, 2, 2));
  const std::size_t n = 2 + 3 * 1 + 6 * 1;  // (2, 1, 1)
  EXPECT_NEAR(c.points[n].x, 2.25f, 1e-6);
  EXPECT_NEAR(c.points[n].y, 1.4f, 1e-6);
  EXPECT_EQ(c.points[n].z, 1.0f);
  EXPECT_EQ(c.values.at(n), 112.0);
}

TEST(VtkXmlReader, TwoPiecesJoinIntoOneGrid) {
  // The same tetrahedra (a wavelet image split by vtkDataSetTriangleFilter),
  // written by VTK in one piece and in two (18 + 27 points, 20 + 40 cells).
  const auto one = import_file(io_data("tets_one_piece.vtu"));
  const auto two = import_file(io_data("tets_two_pieces.vtu"));
  const auto& a = std::get<UnstructuredVolumeObject>(one.object);
  const auto& b = std::get<UnstructuredVolumeObject>(two.object);
  EXPECT_EQ(b.cell_count(), a.cell_count());
  EXPECT_EQ(b.node_count(), 45u);
  EXPECT_EQ(b.values.size(), 45u);
  // The second piece's cells refer to its own points, after the first piece's 18.
  for (std::size_t c = 20; c < b.cell_count(); ++c)
    for (auto v : b.cell(c)) ASSERT_GE(v, 18u) << c;
  // VTK splits each piece's voxels into tets on its own (the split depends on
  // the piece's extent), so compare what must agree: the cells fill the same
  // 3 x 2 x 2 box, which they would not with wrong point offsets.
  auto volume = [](const UnstructuredVolumeObject& u) {
    double sum = 0;
    for (std::size_t c = 0; c < u.cell_count(); ++c) {
      const auto n = u.cell(c);
      const glm::dvec3 p0(u.positions[n[0]]), p1(u.positions[n[1]]), p2(u.positions[n[2]]),
          p3(u.positions[n[3]]);
      sum += std::abs(glm::dot(glm::cross(p1 - p0, p2 - p0), p3 - p0)) / 6.0;
    }
    return sum;
  };
  EXPECT_NEAR(volume(a), 12.0, 1e-9);
  EXPECT_NEAR(volume(b), 12.0, 1e-9);
  EXPECT_EQ(one.report.arrays[0].max, two.report.arrays[0].max);
}

TEST(VtkXmlReader, EmptyGridAndPolyDataGivePoints) {
  const auto r = import_text("p.vtp", R"(<VTKFile type="PolyData"><PolyData>
<Piece NumberOfPoints="2"><Points><DataArray type="Float64" NumberOfComponents="3" format="ascii">
0 0 0 1 2 3</DataArray></Points></Piece></PolyData></VTKFile>)");
  const auto& p = std::get<PointObject>(r.object);
  EXPECT_EQ(p.positions[1], glm::vec3(1, 2, 3));
}

}  // namespace
}  // namespace tsubu
