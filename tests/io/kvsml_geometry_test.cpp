// KVSML's PointObject, LineObject and PolygonObject, and the node orders of
// its quadratic, pyramid and prism cells, on files laid out as KVS's
// kvs::KVSML*Object classes write them (no KVS here to write real ones).
#include <gtest/gtest.h>

#include <sstream>

#include "io/io_test_util.hpp"

namespace tsubu {
namespace {

using test::contains;

std::string object(const std::string& type, const std::string& body) {
  return "<?xml version=\"1.0\"?>\n<KVSML>\n<Object type=\"" + type + "\">\n" + body +
         "\n</Object>\n</KVSML>\n";
}

TEST(KvsmlGeometry, PointObjectAsInKvsSampleWithUntypedArraysAndOneSize) {
  // KVS's own sample point file: DataArrays without a type, one <DataValue> size.
  const auto r = test::import_text("p.kvsml", object("PointObject", R"(<PointObject>
  <Vertex nvertices="4">
    <Coord><DataArray> 1.0 0.0 2.0  2.0 0.0 2.0  1.5 0.8 1.7  1.5 0.0 1.1 </DataArray></Coord>
    <Color><DataArray> 255 0 0  0 255 0  0 0 255  255 255 0 </DataArray></Color>
    <Normal><DataArray type="float">0 0 1 0 0 1 0 1 0 1 0 0</DataArray></Normal>
    <Size><DataValue>10</DataValue></Size>
  </Vertex>
</PointObject>)"));
  const auto& p = std::get<PointObject>(r.object);
  ASSERT_EQ(p.point_count(), 4u);
  EXPECT_EQ(p.positions[2], glm::vec3(1.5f, 0.8f, 1.7f));
  ASSERT_EQ(p.colors.size(), 4u);
  EXPECT_EQ(p.colors[3], glm::u8vec3(255, 255, 0));
  ASSERT_EQ(p.normals.size(), 4u);
  EXPECT_EQ(p.normals[3], glm::vec3(1, 0, 0));
  EXPECT_TRUE(p.sizes.empty());
  EXPECT_EQ(p.size, 10.0f);
}

TEST(KvsmlGeometry, PointObjectOneColourAndPerPointSizes) {
  const auto r = test::import_text("p.kvsml", object("PointObject", R"(<PointObject>
<Vertex nvertices="2"><Coord><DataArray type="double">0 0 0 1 1 1</DataArray></Coord>
<Color><DataValue>10 20 30</DataValue></Color>
<Size><DataArray type="float">0.5 2</DataArray></Size></Vertex></PointObject>)"));
  const auto& p = std::get<PointObject>(r.object);
  EXPECT_TRUE(p.colors.empty());
  EXPECT_EQ(p.color, glm::u8vec3(10, 20, 30));
  ASSERT_EQ(p.sizes.size(), 2u);
  EXPECT_EQ(p.sizes[1], 2.0f);
}

TEST(KvsmlGeometry, PolylineWithPerLineColoursAndWidth) {
  const auto r = test::import_text("l.kvsml", object("LineObject", R"(
<LineObject line_type="polyline" color_type="line">
<Vertex nvertices="5"><Coord><DataArray type="float">0 0 0 1 0 0 2 0 0 0 1 0 1 1 0</DataArray></Coord></Vertex>
<Line nlines="2"><Connection><DataArray type="uint">0 2 3 4</DataArray></Connection>
<Color><DataArray type="uchar">255 0 0 0 0 255</DataArray></Color>
<Size><DataValue>3</DataValue></Size></Line></LineObject>)"));
  const auto& l = std::get<LineObject>(r.object);
  EXPECT_EQ(l.type, LineType::Polyline);
  ASSERT_EQ(l.line_count(), 2u);
  EXPECT_EQ(l.connections[2], 3u);
  EXPECT_EQ(l.color_binding, ColorBinding::Primitive);
  EXPECT_EQ(l.colors[1], glm::u8vec3(0, 0, 255));
  EXPECT_EQ(l.width, 3.0f);
}

TEST(KvsmlGeometry, StripColouredPerSegmentBecomesSegments) {
  const auto r = test::import_text("s.kvsml", object("LineObject", R"(
<LineObject line_type="strip" color_type="line">
<Vertex nvertices="3"><Coord><DataArray type="float">0 0 0 1 0 0 1 1 0</DataArray></Coord></Vertex>
<Line nlines="2"><Color><DataArray type="uchar">1 2 3 4 5 6</DataArray></Color></Line></LineObject>)"));
  const auto& l = std::get<LineObject>(r.object);
  EXPECT_EQ(l.type, LineType::Segment);
  ASSERT_EQ(l.connections.size(), 4u);
  EXPECT_EQ(l.connections[2], 1u);
  EXPECT_EQ(l.connections[3], 2u);
  EXPECT_EQ(l.colors[1], glm::u8vec3(4, 5, 6));

  // A strip with per-vertex colours and no <Line> stays a strip.
  const auto v = test::import_text("v.kvsml", object("LineObject", R"(
<LineObject line_type="strip" color_type="vertex">
<Vertex nvertices="2"><Coord><DataArray type="float">0 0 0 1 0 0</DataArray></Coord>
<Color><DataArray type="uchar">1 2 3 4 5 6</DataArray></Color></Vertex></LineObject>)"));
  const auto& lv = std::get<LineObject>(v.object);
  EXPECT_EQ(lv.type, LineType::Strip);
  EXPECT_EQ(lv.color_binding, ColorBinding::Vertex);
}

TEST(KvsmlGeometry, QuadranglesWithPolygonColoursOpacityAndVertexNormals) {
  const auto r = test::import_text("q.kvsml", object("PolygonObject", R"(
<PolygonObject polygon_type="quadrangle" color_type="polygon" normal_type="vertex">
<Vertex nvertices="4"><Coord><DataArray type="float">0 0 0 1 0 0 1 1 0 0 1 0</DataArray></Coord>
<Normal><DataArray type="float">0 0 1 0 0 1 0 0 1 0 0 1</DataArray></Normal></Vertex>
<Polygon npolygons="1"><Connection><DataArray type="uint">0 1 2 3</DataArray></Connection>
<Color><DataArray type="uchar">200 100 50</DataArray></Color>
<Opacity><DataValue>51</DataValue></Opacity></Polygon></PolygonObject>)"));
  const auto& p = std::get<PolygonObject>(r.object);
  ASSERT_EQ(p.triangle_count(), 2u);
  EXPECT_EQ(p.triangles[0], glm::uvec3(0, 1, 2));
  EXPECT_EQ(p.triangles[1], glm::uvec3(0, 2, 3));
  EXPECT_EQ(p.color_binding, ColorBinding::Primitive);
  ASSERT_EQ(p.colors.size(), 2u);
  EXPECT_EQ(p.colors[1], glm::u8vec3(200, 100, 50));
  EXPECT_FLOAT_EQ(p.opacity, 0.2f);
  EXPECT_EQ(p.normal_binding, NormalBinding::Vertex);
}

TEST(KvsmlGeometry, TrianglesWithoutConnectionTakeVerticesInOrder) {
  const auto r = test::import_text("t.kvsml", object("PolygonObject", R"(
<PolygonObject polygon_type="triangle" color_type="vertex" normal_type="polygon">
<Vertex nvertices="6"><Coord><DataArray type="float">0 0 0 1 0 0 0 1 0 0 0 1 1 0 1 0 1 1</DataArray></Coord>
<Color><DataValue>9 8 7</DataValue></Color>
<Opacity><DataArray type="uchar">255 255 255 0 0 0</DataArray></Opacity></Vertex>
<Polygon npolygons="2"><Normal><DataArray type="float">0 0 1 0 0 -1</DataArray></Normal></Polygon>
</PolygonObject>)"));
  const auto& p = std::get<PolygonObject>(r.object);
  ASSERT_EQ(p.triangle_count(), 2u);
  EXPECT_EQ(p.triangles[1], glm::uvec3(3, 4, 5));
  EXPECT_EQ(p.color, glm::u8vec3(9, 8, 7));
  EXPECT_EQ(p.opacity_binding, ColorBinding::Vertex);
  EXPECT_EQ(p.opacities[3], 0.0f);
  EXPECT_EQ(p.normal_binding, NormalBinding::Face);
  EXPECT_EQ(p.normals[1], glm::vec3(0, 0, -1));
}

TEST(KvsmlGeometry, BadGeometryNamesTheElement) {
  Error e = test::import_error("b.kvsml", object("PolygonObject", R"(<PolygonObject>
<Vertex nvertices="3"><Coord><DataArray type="float">0 0 0 1 0 0 0 1 0</DataArray></Coord></Vertex>
<Polygon npolygons="1"><Connection><DataArray type="uint">0 1 7</DataArray></Connection></Polygon>
</PolygonObject>)"));
  EXPECT_TRUE(contains(e.what(), "b.kvsml:6:")) << e.what();
  EXPECT_TRUE(contains(e.what(), "PolygonObject/Polygon/Connection")) << e.what();
  EXPECT_TRUE(contains(e.what(), "refers to vertex 7")) << e.what();

  e = test::import_error("c.kvsml", object("PointObject", R"(<PointObject>
<Vertex nvertices="1"><Coord><DataArray>0 0 0</DataArray></Coord><Color><DataValue>300 0 0</DataValue></Color></Vertex></PointObject>)"));
  EXPECT_TRUE(contains(e.what(), "colours must be 0..255")) << e.what();

  e = test::import_error("d.kvsml", object("LineObject", R"(<LineObject line_type="segment">
<Vertex nvertices="2"><Coord><DataArray>0 0 0 1 0 0</DataArray></Coord></Vertex></LineObject>)"));
  EXPECT_TRUE(contains(e.what(), "a segment line needs a <Line> element")) << e.what();

  e = test::import_error("e.kvsml", object("PointObject", R"(<PointObject>
<Vertex nvertices="1000000000"><Coord><DataArray>0 0 0</DataArray></Coord></Vertex></PointObject>)"));
  EXPECT_TRUE(contains(e.what(), "claims 3000000000")) << e.what();
}

// One cell whose KVS node k sits at KVS's local coordinate of node k (from
// KVS's interpolation functions); after import, tsubu's (VTK's) node i must sit
// at VTK's parametric coordinate of node i.
void expect_vtk_order(const std::string& cell_type, const std::vector<glm::vec3>& kvs_local,
                      const std::vector<glm::vec3>& vtk_param) {
  std::ostringstream coords, conn;
  for (std::size_t k = 0; k < kvs_local.size(); ++k) {
    coords << kvs_local[k].x << " " << kvs_local[k].y << " " << kvs_local[k].z << " ";
    conn << k << " ";
  }
  const auto r = test::import_text(
      "c.kvsml", object("UnstructuredVolumeObject",
                        "<UnstructuredVolumeObject cell_type=\"" + cell_type +
                            "\"><Node nnodes=\"" + std::to_string(kvs_local.size()) +
                            "\"><Coord><DataArray type=\"float\">" + coords.str() +
                            "</DataArray></Coord></Node><Cell ncells=\"1\">"
                            "<Connection><DataArray type=\"uint\">" +
                            conn.str() +
                            "</DataArray></Connection></Cell>"
                            "</UnstructuredVolumeObject>"));
  const auto& u = std::get<UnstructuredVolumeObject>(r.object);
  const auto cell = u.cell(0);
  ASSERT_EQ(cell.size(), vtk_param.size()) << cell_type;
  for (std::size_t i = 0; i < cell.size(); ++i)
    EXPECT_EQ(u.positions[cell[i]], vtk_param[i]) << cell_type << " VTK node " << i;
}

TEST(KvsmlGeometry, CellNodeOrdersMatchVtkGeometrically) {
  const float h = 0.5f;
  expect_vtk_order("quadratic tetrahedra",
                   {{0, 0, 0},
                    {1, 0, 0},
                    {0, 0, 1},
                    {0, 1, 0},
                    {h, 0, 0},
                    {0, 0, h},
                    {0, h, 0},
                    {h, 0, h},
                    {0, h, h},
                    {h, h, 0}},
                   {{0, 0, 0},
                    {1, 0, 0},
                    {0, 1, 0},
                    {0, 0, 1},
                    {h, 0, 0},
                    {h, h, 0},
                    {0, h, 0},
                    {0, 0, h},
                    {h, 0, h},
                    {0, h, h}});
  const std::vector<glm::vec3> kvs_hex = {{0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1},
                                          {0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  const std::vector<glm::vec3> vtk_hex = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                                          {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  expect_vtk_order("hexahedra", kvs_hex, vtk_hex);
  std::vector<glm::vec3> kvs_qhex = kvs_hex, vtk_qhex = vtk_hex;
  for (glm::vec3 m : {glm::vec3(h, 0, 1),
                      {1, h, 1},
                      {h, 1, 1},
                      {0, h, 1},
                      {h, 0, 0},
                      {1, h, 0},
                      {h, 1, 0},
                      {0, h, 0},
                      {0, 0, h},
                      {1, 0, h},
                      {1, 1, h},
                      {0, 1, h}})
    kvs_qhex.push_back(m);
  for (glm::vec3 m : {glm::vec3(h, 0, 0),
                      {1, h, 0},
                      {h, 1, 0},
                      {0, h, 0},
                      {h, 0, 1},
                      {1, h, 1},
                      {h, 1, 1},
                      {0, h, 1},
                      {0, 0, h},
                      {1, 0, h},
                      {1, 1, h},
                      {0, 1, h}})
    vtk_qhex.push_back(m);
  expect_vtk_order("quadratic hexahedra", kvs_qhex, vtk_qhex);
  // KVS's pyramid: apex first, then the base around (its base spans -1..1; the
  // same square is written here at 0..1).
  expect_vtk_order("pyramid", {{h, h, 1}, {0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}},
                   {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {h, h, 1}});
  expect_vtk_order("prism", {{0, 0, 1}, {1, 0, 1}, {0, 1, 1}, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}},
                   {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {0, 1, 1}});
}

}  // namespace
}  // namespace tsubu
