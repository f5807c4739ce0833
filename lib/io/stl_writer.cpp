// STL for triangle meshes; each facet's normal is computed from its corners
// (zero for a degenerate triangle rather than a division by zero).
#include "io/output_file.hpp"
#include "tsubu/io/exporter.hpp"

namespace tsubu {

namespace {
glm::vec3 facet_normal(const glm::vec3& a, const glm::vec3& b, const glm::vec3& c) {
  const glm::vec3 n = glm::cross(b - a, c - a);
  const float len = glm::length(n);
  return len > 0.0f ? n / len : glm::vec3(0.0f);
}
}  // namespace

void write_stl(const std::string& path, const PolygonObject& m, WriteEncoding encoding) {
  if (auto e = m.validate())
    throw Error(ErrorKind::InvalidObject, "cannot write an invalid mesh: " + e->message());
  if (m.triangles.size() > std::numeric_limits<std::uint32_t>::max())
    throw Error(ErrorKind::Unsupported, "binary STL holds at most 2^32-1 triangles");
  io::OutputFile f(path);
  if (encoding == WriteEncoding::Ascii) {
    f.text("solid tsubu\n");
    for (const auto& t : m.triangles) {
      const glm::vec3 p[3] = {m.positions[t.x], m.positions[t.y], m.positions[t.z]};
      const glm::vec3 n = facet_normal(p[0], p[1], p[2]);
      std::string s = " facet normal " + io::format_number(n.x) + " " + io::format_number(n.y) +
                      " " + io::format_number(n.z) + "\n  outer loop\n";
      for (const auto& v : p)
        s += "   vertex " + io::format_number(v.x) + " " + io::format_number(v.y) + " " +
             io::format_number(v.z) + "\n";
      f.text(s + "  endloop\n endfacet\n");
    }
    f.text("endsolid tsubu\n");
  } else {
    std::string header = "tsubu binary STL";
    header.resize(80, ' ');
    f.text(header);
    f.put(std::uint32_t(m.triangles.size()), false);
    for (const auto& t : m.triangles) {
      const glm::vec3 p[3] = {m.positions[t.x], m.positions[t.y], m.positions[t.z]};
      const glm::vec3 n = facet_normal(p[0], p[1], p[2]);
      for (int a = 0; a < 3; ++a) f.put(n[a], false);
      for (const auto& v : p)
        for (int a = 0; a < 3; ++a) f.put(v[a], false);
      f.put(std::uint16_t(0), false);
    }
  }
  f.commit();
}

}  // namespace tsubu
