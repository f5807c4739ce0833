// Write with tsubu's exporters, read back with its importers, compare.
#include <gtest/gtest.h>

#include <filesystem>

#include "io/io_test_util.hpp"
#include "tsubu/io/exporter.hpp"

namespace tsubu {
namespace {

std::string out_path(const std::string& name) {
  const std::string dir = std::string(TSUBU_TEST_OUTPUT_DIR) + "/io";
  std::filesystem::create_directories(dir);
  return dir + "/" + name;
}

PolygonObject test_mesh(ColorBinding colours) {
  PolygonObject m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0.5f}, {0, 1, 1e-7f}, {0.25f, -3.5f, 2}};
  m.triangles = {{0, 1, 2}, {0, 2, 3}, {1, 4, 2}};
  m.color_binding = colours;
  if (colours == ColorBinding::Vertex)
    m.colors = {{255, 0, 0}, {0, 255, 0}, {0, 0, 255}, {1, 2, 3}, {9, 8, 7}};
  if (colours == ColorBinding::Primitive) m.colors = {{10, 20, 30}, {40, 50, 60}, {70, 80, 90}};
  m.normal_binding = NormalBinding::Vertex;
  m.normals = {{0, 0, 1}, {0, 0, 1}, {0, 0.6f, 0.8f}, {1, 0, 0}, {0, -1, 0}};
  return m;
}

void expect_same_mesh(const PolygonObject& a, const PolygonObject& b, bool normals) {
  ASSERT_EQ(a.positions.size(), b.positions.size());
  for (std::size_t i = 0; i < a.positions.size(); ++i)
    EXPECT_EQ(a.positions[i], b.positions[i]) << i;
  ASSERT_EQ(a.triangles.size(), b.triangles.size());
  for (std::size_t i = 0; i < a.triangles.size(); ++i) EXPECT_EQ(a.triangles[i], b.triangles[i]);
  EXPECT_EQ(a.color_binding, b.color_binding);
  ASSERT_EQ(a.colors.size(), b.colors.size());
  for (std::size_t i = 0; i < a.colors.size(); ++i) EXPECT_EQ(a.colors[i], b.colors[i]);
  if (!normals) return;
  ASSERT_EQ(b.normal_binding, NormalBinding::Vertex);
  for (std::size_t i = 0; i < a.normals.size(); ++i) EXPECT_EQ(a.normals[i], b.normals[i]);
}

TEST(RoundTrip, PolygonsThroughVtkAndPly) {
  for (auto binding : {ColorBinding::Object, ColorBinding::Vertex, ColorBinding::Primitive})
    for (auto enc : {WriteEncoding::Binary, WriteEncoding::Ascii}) {
      const PolygonObject m = test_mesh(binding);
      const std::string e = enc == WriteEncoding::Binary ? "bin" : "ascii";
      write_vtk_legacy(out_path("mesh_" + e + ".vtk"), m, enc);
      expect_same_mesh(
          m, std::get<PolygonObject>(import_file(out_path("mesh_" + e + ".vtk")).object), true);
      write_ply(out_path("mesh_" + e + ".ply"), m, enc);
      expect_same_mesh(
          m, std::get<PolygonObject>(import_file(out_path("mesh_" + e + ".ply")).object), true);
    }
}

TEST(RoundTrip, PolygonsThroughStl) {
  const PolygonObject m = test_mesh(ColorBinding::Object);
  for (auto enc : {WriteEncoding::Binary, WriteEncoding::Ascii}) {
    write_stl(out_path("mesh.stl"), m, enc);
    const auto r = std::get<PolygonObject>(import_file(out_path("mesh.stl")).object);
    ASSERT_EQ(r.triangles.size(), m.triangles.size());
    for (std::size_t t = 0; t < m.triangles.size(); ++t)
      for (int c = 0; c < 3; ++c)
        EXPECT_EQ(r.positions[r.triangles[t][c]], m.positions[m.triangles[t][c]]);
  }
}

TEST(RoundTrip, PointsAndLinesThroughVtk) {
  PointObject p;
  p.positions = {{1, 2, 3}, {4, 5, 6}};
  p.colors = {{1, 2, 3}, {250, 251, 252}};
  write_vtk_legacy(out_path("points.vtk"), p);
  const auto rp = std::get<PointObject>(import_file(out_path("points.vtk")).object);
  EXPECT_EQ(rp.positions[1], p.positions[1]);
  EXPECT_EQ(rp.colors[1], p.colors[1]);
  LineObject l;
  l.type = LineType::Strip;
  l.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}};
  write_vtk_legacy(out_path("lines.vtk"), l, WriteEncoding::Ascii);
  const auto rl = std::get<LineObject>(import_file(out_path("lines.vtk")).object);
  EXPECT_EQ(rl.line_count(), 2u);
  EXPECT_EQ(rl.connections[3], 2u);
}

template <class T>
StructuredVolumeObject test_volume(GridType grid, int veclen) {
  StructuredVolumeObject v;
  v.grid = grid;
  v.dims = {3, 4, 2};
  v.origin = {1, -2, 0.5f};
  v.spacing = {0.5f, 0.25f, 2};
  v.veclen = veclen;
  Array<T> a(v.node_count() * std::size_t(veclen));
  for (std::size_t i = 0; i < a.size(); ++i)
    a[i] = T(std::is_signed_v<T> ? int(i) - 7 : int(i) * 3);
  v.values = a;
  for (int ax = 0; ax < 3; ++ax)
    for (unsigned i = 0; i < v.dims[ax]; ++i)
      v.coords[ax].vector().push_back(float(i * i + i) * 0.1f);
  for (std::size_t i = 0; i < v.node_count(); ++i)
    v.points.vector().push_back({float(i), float(i) * 0.5f, -float(i)});
  return v;
}

template <class T>
void expect_same_volume(const StructuredVolumeObject& a, const StructuredVolumeObject& b) {
  EXPECT_EQ(a.grid, b.grid);
  EXPECT_EQ(a.dims, b.dims);
  EXPECT_EQ(a.veclen, b.veclen);
  ASSERT_EQ(b.values.type(), a.values.type());
  const auto& va = *a.values.get_if<T>();
  const auto& vb = *b.values.get_if<T>();
  ASSERT_EQ(va.size(), vb.size());
  for (std::size_t i = 0; i < va.size(); ++i) ASSERT_EQ(va[i], vb[i]) << i;
  if (a.grid == GridType::Uniform) {
    EXPECT_EQ(a.origin, b.origin);
    EXPECT_EQ(a.spacing, b.spacing);
  }
  if (a.grid == GridType::Rectilinear) {
    for (int ax = 0; ax < 3; ++ax) {
      EXPECT_TRUE(std::equal(a.coords[ax].begin(), a.coords[ax].end(), b.coords[ax].begin()));
    }
  }
  if (a.grid == GridType::Curvilinear) {
    for (std::size_t i = 0; i < a.points.size(); ++i) EXPECT_EQ(a.points[i], b.points[i]);
  }
}

template <class T>
void volume_round_trips() {
  for (auto grid : {GridType::Uniform, GridType::Rectilinear, GridType::Curvilinear})
    for (int veclen : {1, 3})
      for (auto enc : {WriteEncoding::Binary, WriteEncoding::Ascii}) {
        const auto v = test_volume<T>(grid, veclen);
        write_vtk_legacy(out_path("vol.vtk"), v, enc);
        expect_same_volume<T>(
            v, std::get<StructuredVolumeObject>(import_file(out_path("vol.vtk")).object));
      }
  for (int veclen : {1, 3})
    for (bool gz : {false, true}) {
      const auto v = test_volume<T>(GridType::Uniform, veclen);
      write_nrrd(out_path("vol.nrrd"), v, gz);
      expect_same_volume<T>(
          v, std::get<StructuredVolumeObject>(import_file(out_path("vol.nrrd")).object));
    }
  const auto v = test_volume<T>(GridType::Uniform, 1);
  write_raw(out_path("vol.raw"), v);
  ImportOptions o;
  o.raw.dims = v.dims;
  o.raw.type = v.values.type();
  o.raw.spacing = v.spacing;
  o.raw.origin = v.origin;
  expect_same_volume<T>(
      v, std::get<StructuredVolumeObject>(import_file(out_path("vol.raw"), o).object));
}

TEST(RoundTrip, VolumesOfEveryTypeThroughVtkNrrdAndRaw) {
  volume_round_trips<std::uint8_t>();
  volume_round_trips<std::int16_t>();
  volume_round_trips<std::uint16_t>();
  volume_round_trips<std::int32_t>();
  volume_round_trips<float>();
  volume_round_trips<double>();
}

TEST(RoundTrip, MixedUnstructuredMeshThroughVtk) {
  auto u = std::get<UnstructuredVolumeObject>(import_file(test::io_data("hybrid.vtk")).object);
  Array<float> nodal(u.node_count());
  for (std::size_t i = 0; i < nodal.size(); ++i) nodal[i] = float(i) * 0.5f;
  u.values = nodal;
  for (auto enc : {WriteEncoding::Binary, WriteEncoding::Ascii}) {
    write_vtk_legacy(out_path("hybrid_rt.vtk"), u, enc);
    const ImportResult r = import_file(out_path("hybrid_rt.vtk"));
    const auto& b = std::get<UnstructuredVolumeObject>(r.object);
    EXPECT_EQ(r.report.selected_array, "values");
    ASSERT_EQ(b.cell_count(), u.cell_count());
    EXPECT_TRUE(std::equal(u.connectivity.begin(), u.connectivity.end(), b.connectivity.begin()));
    for (std::size_t c = 0; c < u.cell_count(); ++c) ASSERT_EQ(u.type_of(c), b.type_of(c));
    EXPECT_DOUBLE_EQ(b.values.at(409), 204.5);
    ASSERT_EQ(r.report.arrays.size(), 2u);
    EXPECT_EQ(r.report.arrays[1].name, "cell_values");
  }
}

TEST(RoundTrip, WriterRefusesWhatTheFormatCannotHold) {
  auto v = test_volume<float>(GridType::Rectilinear, 1);
  EXPECT_THROW(write_nrrd(out_path("x.nrrd"), v), Error);
  EXPECT_FALSE(std::filesystem::exists(out_path("x.nrrd")));
  EXPECT_THROW(write_vtk_legacy("/nonexistent/dir/x.vtk", v), Error);
}

}  // namespace
}  // namespace tsubu
