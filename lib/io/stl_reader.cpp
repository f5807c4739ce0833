// STL, binary and ascii. Binary is recognised by its size (84 + 50 bytes per
// triangle), not by the "solid" prefix, which some binary writers also put in
// their 80-byte header. STL stores every triangle's corners: vertices are not
// shared, so the mesh has 3 vertices per triangle.
#include <cstring>

#include "io/import_support.hpp"
#include "io/readers.hpp"
#include "io/scalar_reader.hpp"

namespace tsubu::io {

namespace {

ImportResult read_binary(InputStream& in, const ImportOptions& o) {
  unsigned char header[84];
  in.read_bytes(header, 84, "the 84-byte binary STL header");
  const std::uint32_t n =
      detail::load<std::uint32_t>(header + 80, std::endian::native == std::endian::big);
  const ErrorLocation where = file_location(in.name(), 80);
  if (84 + 50 * std::uint64_t(n) != in.size()) {
    throw Error(ErrorKind::Parse,
                "binary STL header claims " + std::to_string(n) + " triangles (" +
                    std::to_string(84 + 50 * std::uint64_t(n)) + " bytes), but the file has " +
                    std::to_string(in.size()) + " bytes",
                where);
  }
  if (std::uint64_t(n) * 3 > std::numeric_limits<std::uint32_t>::max())
    throw Error(ErrorKind::Unsupported, "too many triangles for 32-bit vertex indices", where);
  PolygonObject p;
  p.positions = Array<glm::vec3>(std::size_t(n) * 3, Uninitialized{});
  p.triangles = Array<glm::uvec3>(n, Uninitialized{});
  const bool swap = std::endian::native == std::endian::big;
  for (std::uint32_t t = 0; t < n; ++t) {
    const unsigned char* rec = in.ensure(50);
    if (!rec) in.fail("truncated binary STL: triangle " + std::to_string(t));
    for (int v = 0; v < 3; ++v)
      for (int a = 0; a < 3; ++a)
        p.positions[std::size_t(t) * 3 + std::size_t(v)][a] =
            detail::load<float>(rec + 12 + 12 * v + 4 * a, swap);
    p.triangles[t] = glm::uvec3(3 * t, 3 * t + 1, 3 * t + 2);
    in.advance(50);
  }
  check_finite_positions(p.positions, where, "vertex");
  ImportReport r;
  r.cells = n;
  r.notes.push_back("binary STL: 3 unshared vertices per triangle");
  std::vector<DataArray> none;
  Object obj = std::move(p);
  attach_arrays(obj, none, o, r, where);
  return finish_import(std::move(obj), std::move(r), where);
}

void expect(InputStream& in, std::string_view word) {
  const std::string_view t = in.expect_token(std::string("'") + std::string(word) + "'");
  if (t != word)
    in.fail_at_token("expected '" + std::string(word) + "', got '" + std::string(t.substr(0, 40)) +
                     "'");
}

ImportResult read_ascii(InputStream& in, const ImportOptions& o) {
  const ErrorLocation where = in.where();
  expect(in, "solid");
  std::string name;
  in.next_line(name);  // the solid's name, maybe empty
  ArrayStorage<glm::vec3> pos;
  ArrayStorage<glm::uvec3> tris;
  std::size_t facets = 0;
  while (true) {
    const std::string_view t = in.expect_token("'facet' or 'endsolid'");
    if (t == "endsolid") break;
    if (t != "facet")
      in.fail_at_token("expected 'facet' or 'endsolid', got '" + std::string(t.substr(0, 40)) +
                       "'");
    expect(in, "normal");
    for (int a = 0; a < 3; ++a) in.next_number<float>("a facet normal component");
    expect(in, "outer");
    expect(in, "loop");
    const std::size_t first = pos.size();
    while (true) {
      const std::string_view w = in.expect_token("'vertex' or 'endloop'");
      if (w == "endloop") break;
      if (w != "vertex")
        in.fail_at_token("expected 'vertex' or 'endloop', got '" + std::string(w.substr(0, 40)) +
                         "'");
      glm::vec3 v;
      for (int a = 0; a < 3; ++a) v[a] = in.next_number<float>("a vertex coordinate");
      if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z))
        in.fail_at_token("vertex coordinates must be finite");
      pos.push_back(v);
      if (pos.size() > std::numeric_limits<std::uint32_t>::max())
        in.fail("too many vertices", ErrorKind::Unsupported);
    }
    const std::size_t k = pos.size() - first;
    if (k < 3)
      in.fail_at_token("a facet's loop needs at least 3 vertices, got " + std::to_string(k));
    for (std::size_t i = 2; i < k; ++i) tris.emplace_back(first, first + i - 1, first + i);
    expect(in, "endfacet");
    ++facets;
  }
  PolygonObject p;
  p.positions = Array<glm::vec3>(std::move(pos));
  p.triangles = Array<glm::uvec3>(std::move(tris));
  ImportReport r;
  r.cells = facets;
  r.notes.push_back("ascii STL: 3 unshared vertices per triangle");
  std::vector<DataArray> none;
  Object obj = std::move(p);
  attach_arrays(obj, none, o, r, where);
  return finish_import(std::move(obj), std::move(r), where);
}

}  // namespace

ImportResult read_stl(InputStream& in, const ImportOptions& o) {
  if (in.size() >= 84) {
    unsigned char head[84];
    in.read_bytes(head, 84, "the STL header");
    const std::uint32_t n =
        detail::load<std::uint32_t>(head + 80, std::endian::native == std::endian::big);
    const bool binary_size = 84 + 50 * std::uint64_t(n) == in.size();
    const bool solid = std::memcmp(head, "solid", 5) == 0;
    in.rewind();
    if (binary_size || !solid) return read_binary(in, o);
  }
  return read_ascii(in, o);
}

}  // namespace tsubu::io
