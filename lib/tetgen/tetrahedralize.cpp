#include "tsubu/filter/tetrahedralize.hpp"

#include <cstdio>
#include <string>
#include <vector>

#include <tetgen.h>

namespace tsubu {

namespace {
// TetGen reports failures by throwing an int (with TETLIBRARY defined).
std::string tetgen_reason(int code) {
  switch (code) {
    case 1:
      return "out of memory";
    case 2:
      return "internal error";
    case 3:
      return "a self-intersection was found in the surface";
    case 4:
      return "a very small input feature size was found";
    case 5:
      return "two very close input facets were found";
    case 10:
      return "an input error was found";
    default:
      return "TetGen error " + std::to_string(code);
  }
}
}  // namespace

UnstructuredVolumeObject tetrahedralize(const PolygonObject& surface,
                                        const TetrahedralizeOptions& options) {
  if (auto e = surface.validate()) throw invalid_argument("tetrahedralize: " + e->message());
  if (surface.triangle_count() < 4)
    throw invalid_argument("tetrahedralize: a closed surface needs at least 4 triangles");
  if (!(options.radius_edge_ratio >= 1.0) || !(options.max_volume >= 0.0))
    throw invalid_argument("tetrahedralize: radius-edge ratio must be >= 1 and max volume >= 0");

  tetgenio in, out;
  in.firstnumber = 0;
  in.numberofpoints = int(surface.positions.size());
  in.pointlist = new REAL[std::size_t(in.numberofpoints) * 3];
  for (int i = 0; i < in.numberofpoints; ++i)
    for (int c = 0; c < 3; ++c) in.pointlist[3 * i + c] = surface.positions[std::size_t(i)][c];
  in.numberoffacets = int(surface.triangle_count());
  in.facetlist = new tetgenio::facet[std::size_t(in.numberoffacets)];
  for (int f = 0; f < in.numberoffacets; ++f) {
    tetgenio::facet& facet = in.facetlist[f];
    tetgenio::init(&facet);
    facet.numberofpolygons = 1;
    facet.polygonlist = new tetgenio::polygon[1];
    tetgenio::init(&facet.polygonlist[0]);
    facet.polygonlist[0].numberofvertices = 3;
    facet.polygonlist[0].vertexlist = new int[3];
    for (int c = 0; c < 3; ++c)
      facet.polygonlist[0].vertexlist[c] = int(surface.triangles[std::size_t(f)][c]);
  }

  std::string switches = "pzQq" + std::to_string(options.radius_edge_ratio);
  if (options.max_volume > 0.0) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "a%.17g", options.max_volume);
    switches += buf;
  }
  try {
    ::tetrahedralize(switches.data(), &in, &out);
  } catch (int code) {
    throw invalid_argument("tetrahedralize: " + tetgen_reason(code));
  }

  UnstructuredVolumeObject mesh;
  mesh.cell_type = CellType::Tetrahedra;
  mesh.positions = Array<glm::vec3>(std::size_t(out.numberofpoints));
  for (int i = 0; i < out.numberofpoints; ++i)
    mesh.positions[std::size_t(i)] =
        glm::vec3(out.pointlist[3 * i], out.pointlist[3 * i + 1], out.pointlist[3 * i + 2]);
  const int corners = out.numberofcorners;
  mesh.connectivity = Array<std::uint32_t>(std::size_t(out.numberoftetrahedra) * 4);
  for (int t = 0; t < out.numberoftetrahedra; ++t)
    for (int c = 0; c < 4; ++c)
      mesh.connectivity[std::size_t(t) * 4 + c] =
          std::uint32_t(out.tetrahedronlist[std::size_t(t) * corners + c]);
  mesh.xform = surface.xform;
  return mesh;
}

}  // namespace tsubu
