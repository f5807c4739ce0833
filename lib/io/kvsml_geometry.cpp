// KVSML's geometry objects, as KVS's KVSMLPointObject, KVSMLLineObject and
// KVSMLPolygonObject read them:
//   <PointObject><Vertex nvertices="n"><Coord/> [<Color/>] [<Normal/>] [<Size/>]
//   <LineObject line_type="strip|uniline|polyline|segment" color_type="line|vertex">
//     <Vertex nvertices="n"><Coord/> [<Color/>] [<Size/>]</Vertex>
//     [<Line nlines="m"> [<Connection/>] [<Color/>] [<Size/>]</Line>]
//   <PolygonObject polygon_type="triangle|quadrangle" color_type="polygon|vertex"
//                  normal_type="polygon|vertex">
//     <Vertex nvertices="n"><Coord/> [<Color/>] [<Opacity/>] [<Normal/>]</Vertex>
//     [<Polygon npolygons="m"> [<Connection/>] [<Color/>] [<Opacity/>] [<Normal/>]</Polygon>]
// A <Color>, <Size> or <Opacity> holds a <DataArray> (one per element) or one
// <DataValue> for all. Colours and opacities are bytes (0..255). A DataArray
// without a type takes the type KVS reads it as (float, uchar or uint).
#include <algorithm>
#include <cmath>

#include "io/kvsml.hpp"
#include "io/readers.hpp"

namespace tsubu::io::kvsml {

namespace {

using vtkxml::fail;

// Per-element colours, or one colour in `single`. Nothing when absent.
Array<glm::u8vec3> colours(Context& c, pugi::xml_node parent, std::uint64_t n,
                           glm::u8vec3& single) {
  const pugi::xml_node e = parent.child("Color");
  if (!e) return {};
  auto byte = [&](double d) {
    if (!(d >= 0 && d <= 255)) fail(c, e, "colours must be 0..255, got " + std::to_string(d));
    return std::uint8_t(std::lround(d));
  };
  if (auto v = data_value(c, e, 3)) {
    single = {byte((*v)[0]), byte((*v)[1]), byte((*v)[2])};
    return {};
  }
  std::string type;
  const ValueArray a = values(c, e, checked_mul(c.in, n, 3, "colours"), type, ScalarKind::U8);
  Array<glm::u8vec3> out(std::size_t(n), Uninitialized{});
  for (std::size_t i = 0; i < out.size(); ++i)
    for (int k = 0; k < 3; ++k) out[i][k] = byte(a.at(3 * i + std::size_t(k)));
  return out;
}

// Per-element scalars (sizes, opacities), or one value in `single`.
Array<float> scalars(Context& c, pugi::xml_node parent, const char* name, std::uint64_t n,
                     ScalarKind fallback, float& single) {
  const pugi::xml_node e = parent.child(name);
  if (!e) return {};
  if (auto v = data_value(c, e, 1)) {
    single = float((*v)[0]);
    return {};
  }
  std::string type;
  const ValueArray a = values(c, e, n, type, fallback);
  Array<float> out(std::size_t(n), Uninitialized{});
  for (std::size_t i = 0; i < out.size(); ++i) {
    out[i] = float(a.at(i));
    if (!std::isfinite(out[i])) fail(c, e, std::string(name) + " values must be finite");
  }
  return out;
}

Array<glm::vec3> normals(Context& c, pugi::xml_node parent, std::uint64_t n) {
  const pugi::xml_node e = parent.child("Normal");
  if (!e) return {};
  std::string type;
  const ValueArray a = values(c, e, checked_mul(c.in, n, 3, "normals"), type, ScalarKind::F32);
  Array<glm::vec3> out(std::size_t(n), Uninitialized{});
  for (std::size_t i = 0; i < out.size(); ++i)
    for (int k = 0; k < 3; ++k) out[i][k] = float(a.at(3 * i + std::size_t(k)));
  return out;
}

// m vertex indices below n.
Array<std::uint32_t> connection(Context& c, pugi::xml_node parent, std::uint64_t m,
                                std::uint64_t n) {
  const pugi::xml_node e = child(c, parent, "Connection");
  std::string type;
  const ValueArray a = values(c, e, m, type, ScalarKind::U32);
  Array<std::uint32_t> out(std::size_t(m), Uninitialized{});
  for (std::size_t i = 0; i < out.size(); ++i) {
    const double d = a.at(i);
    if (!(d >= 0 && d < double(n)) || d != std::floor(d))
      fail(c, e,
           "entry " + std::to_string(i) + " refers to vertex " + number_text(d) +
               ", but there are " + std::to_string(n) + " vertices");
    out[i] = std::uint32_t(d);
  }
  return out;
}

}  // namespace

std::string number_text(double d) {
  if (d == std::floor(d) && std::abs(d) < 1e18) return std::to_string(std::int64_t(d));
  return std::to_string(d);
}

namespace {

std::string attribute(pugi::xml_node n, const char* name, const char* fallback) {
  const char* v = n.attribute(name).value();
  return *v ? v : fallback;
}

std::uint64_t vertex_count(const Context& c, pugi::xml_node vertex) {
  const std::uint64_t n = count(c, vertex, "nvertices");
  if (n > std::numeric_limits<std::uint32_t>::max())
    fail(c, vertex, "more than 2^32-1 vertices are not supported", ErrorKind::Unsupported);
  return n;
}

}  // namespace

Object point_object(Context& c, pugi::xml_node object, ImportReport&) {
  const pugi::xml_node vertex = child(c, object, "Vertex");
  const std::uint64_t n = vertex_count(c, vertex);
  PointObject p;
  p.positions = coords(c, vertex, n);
  p.colors = colours(c, vertex, n, p.color);
  p.normals = normals(c, vertex, n);
  p.sizes = scalars(c, vertex, "Size", n, ScalarKind::F32, p.size);
  return p;
}

Object line_object(Context& c, pugi::xml_node object, ImportReport& report) {
  const std::string type = attribute(object, "line_type", "strip");
  const std::string ctype = attribute(object, "color_type", "line");
  if (type != "strip" && type != "uniline" && type != "polyline" && type != "segment")
    fail(c, object, "line_type: expected strip, uniline, polyline or segment, got '" + type + "'");
  if (ctype != "line" && ctype != "vertex")
    fail(c, object, "color_type: expected line or vertex, got '" + ctype + "'");
  const pugi::xml_node vertex = child(c, object, "Vertex");
  const std::uint64_t n = vertex_count(c, vertex);
  LineObject l;
  l.positions = coords(c, vertex, n);
  if (ctype == "vertex") {
    l.colors = colours(c, vertex, n, l.color);
    if (!l.colors.empty()) l.color_binding = ColorBinding::Vertex;
  }
  l.widths = scalars(c, vertex, "Size", n, ScalarKind::F32, l.width);
  const pugi::xml_node line = object.child("Line");
  if (!line) {
    if (type != "strip") fail(c, object, "a " + type + " line needs a <Line> element");
    l.type = LineType::Strip;
    return l;
  }
  const std::uint64_t m = count(c, line, "nlines");
  // Connections: uniline lists its vertices, polyline (first, last) pairs,
  // segment (a, b) pairs.
  if (type == "strip") {
    l.type = LineType::Strip;
  } else {
    l.type = type == "uniline"    ? LineType::Uniline
             : type == "polyline" ? LineType::Polyline
                                  : LineType::Segment;
    l.connections =
        connection(c, line, type == "uniline" ? m : checked_mul(c.in, m, 2, "lines"), n);
  }
  float line_width = l.width;
  const Array<float> per_line = scalars(c, line, "Size", m, ScalarKind::F32, line_width);
  if (!per_line.empty()) {
    // tsubu holds widths per vertex: per-line sizes must agree.
    for (std::size_t i = 1; i < per_line.size(); ++i)
      if (per_line[i] != per_line[0])
        fail(c, line.child("Size"),
             "per-line sizes that differ are not supported (tsubu holds widths per vertex)",
             ErrorKind::Unsupported);
    if (!per_line.empty()) line_width = per_line[0];
  }
  l.width = line_width;
  if (ctype == "line") {
    // KVS colours a strip and a uniline per segment, a polyline per polyline
    // and a segment set per segment.
    const std::uint64_t segments = type == "strip"     ? (n > 0 ? n - 1 : 0)
                                   : type == "uniline" ? (m > 0 ? m - 1 : 0)
                                                       : m;
    Array<glm::u8vec3> cl = colours(c, line, segments, l.color);
    if (!cl.empty()) {
      if (type == "strip" || type == "uniline") {
        // One colour per segment: the line becomes its segments.
        Array<std::uint32_t> pairs(std::size_t(segments) * 2, Uninitialized{});
        for (std::size_t s = 0; s < segments; ++s) {
          pairs[2 * s] = type == "strip" ? std::uint32_t(s) : l.connections[s];
          pairs[2 * s + 1] = type == "strip" ? std::uint32_t(s + 1) : l.connections[s + 1];
        }
        l.type = LineType::Segment;
        l.connections = pairs;
        report.notes.push_back("per-segment colours: the " + type + " is read as segments");
      }
      l.colors = cl;
      l.color_binding = ColorBinding::Primitive;
    }
  }
  return l;
}

Object polygon_object(Context& c, pugi::xml_node object, ImportReport& report) {
  const std::string ptype = attribute(object, "polygon_type", "triangle");
  const std::string ctype = attribute(object, "color_type", "polygon");
  const std::string ntype = attribute(object, "normal_type", "polygon");
  if (ptype != "triangle" && ptype != "quadrangle")
    fail(c, object, "polygon_type: expected triangle or quadrangle, got '" + ptype + "'");
  if (ctype != "polygon" && ctype != "vertex")
    fail(c, object, "color_type: expected polygon or vertex, got '" + ctype + "'");
  if (ntype != "polygon" && ntype != "vertex")
    fail(c, object, "normal_type: expected polygon or vertex, got '" + ntype + "'");
  const std::uint64_t k = ptype == "triangle" ? 3 : 4;
  const pugi::xml_node vertex = child(c, object, "Vertex");
  const std::uint64_t n = vertex_count(c, vertex);
  PolygonObject p;
  p.positions = coords(c, vertex, n);
  float opacity = 255.0f;
  if (ctype == "vertex") {
    p.colors = colours(c, vertex, n, p.color);
    if (!p.colors.empty()) p.color_binding = ColorBinding::Vertex;
    p.opacities = scalars(c, vertex, "Opacity", n, ScalarKind::U8, opacity);
    if (!p.opacities.empty()) p.opacity_binding = ColorBinding::Vertex;
  }
  if (ntype == "vertex") {
    p.normals = normals(c, vertex, n);
    if (!p.normals.empty()) p.normal_binding = NormalBinding::Vertex;
  }
  // Without <Polygon> or <Connection>, the vertices are taken k at a time.
  const pugi::xml_node poly = object.child("Polygon");
  std::uint64_t m = 0;
  Array<std::uint32_t> ids;
  if (poly && poly.child("Connection")) {
    m = count(c, poly, "npolygons");
    ids = connection(c, poly, checked_mul(c.in, m, k, "polygons"), n);
  } else {
    if (n % k != 0)
      fail(c, vertex,
           std::to_string(n) + " vertices without a <Connection> are not a whole number of " +
               ptype + "s");
    m = n / k;
    ids = Array<std::uint32_t>(std::size_t(n), Uninitialized{});
    for (std::size_t i = 0; i < ids.size(); ++i) ids[i] = std::uint32_t(i);
  }
  // Quadrangles become two triangles (0 1 2, 0 2 3); per-polygon data repeat.
  const std::size_t per = k == 3 ? 1 : 2;
  p.triangles = Array<glm::uvec3>(std::size_t(m) * per, Uninitialized{});
  for (std::size_t f = 0; f < m; ++f) {
    const std::uint32_t* v = ids.data() + f * k;
    p.triangles[f * per] = {v[0], v[1], v[2]};
    if (k == 4) p.triangles[f * per + 1] = {v[0], v[2], v[3]};
  }
  auto repeat = [&](const auto& a) {
    using A = std::decay_t<decltype(a)>;
    if (per == 1 || a.empty()) return a;
    A out(a.size() * per, Uninitialized{});
    for (std::size_t i = 0; i < out.size(); ++i) out[i] = a[i / per];
    return out;
  };
  if (poly && (ctype == "polygon" || ntype == "polygon")) {
    if (ctype == "polygon") {
      Array<glm::u8vec3> cl = colours(c, poly, m, p.color);
      if (!cl.empty()) {
        p.colors = repeat(cl);
        p.color_binding = ColorBinding::Primitive;
      }
      Array<float> op = scalars(c, poly, "Opacity", m, ScalarKind::U8, opacity);
      if (!op.empty()) {
        p.opacities = repeat(op);
        p.opacity_binding = ColorBinding::Primitive;
      }
    }
    if (ntype == "polygon") {
      Array<glm::vec3> nl = normals(c, poly, m);
      if (!nl.empty()) {
        p.normals = repeat(nl);
        p.normal_binding = NormalBinding::Face;
      }
    }
  }
  // Opacities are bytes in KVSML, fractions in tsubu.
  if (!(opacity >= 0 && opacity <= 255))
    fail(c, object, "an opacity must be 0..255, got " + std::to_string(opacity));
  p.opacity = opacity / 255.0f;
  for (auto& o : p.opacities) {
    if (!(o >= 0 && o <= 255)) fail(c, object, "opacities must be 0..255");
    o /= 255.0f;
  }
  if (k == 4) report.notes.push_back("quadrangles split into two triangles each");
  return p;
}

}  // namespace tsubu::io::kvsml
