// TetGen's .node / .ele / .face files (TetGen 1.5 manual, section 5.2): given
// any of them, the siblings with the same base name are read. Indices start at
// the first node's number (0 or 1). TetGen orients its tetrahedra as VTK does
// (positive volume), so they are copied as they are.
#include <cstring>
#include <filesystem>
#include <sstream>

#include "io/import_support.hpp"
#include "io/readers.hpp"

namespace tsubu::io {

namespace {

// The numbers of the next non-empty line ('#' starts a comment).
bool numbers(InputStream& in, std::string& line, std::vector<double>& out) {
  while (in.next_line(line)) {
    const std::size_t hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    out.clear();
    std::istringstream ss(line);
    for (std::string w; ss >> w;) {
      double d = 0;
      if (!parse_number(std::string_view(w), d) || !std::isfinite(d))
        in.fail_at_token("expected numbers, got '" + w.substr(0, 40) + "'");
      out.push_back(d);
    }
    if (!out.empty()) return true;
  }
  return false;
}

std::uint64_t count_of(const InputStream& in, double d, const char* what) {
  if (!(d >= 0 && d <= 4294967295.0) || d != std::floor(d))
    in.fail_at_token(std::string(what) + " must be a non-negative integer");
  return std::uint64_t(d);
}

struct Nodes {
  Array<glm::vec3> positions;
  std::int64_t base = 0;
  std::vector<DataArray> arrays;
};

Nodes read_nodes(InputStream& in) {
  std::string line;
  std::vector<double> v;
  if (!numbers(in, line, v) || v.size() < 2)
    in.fail("expected '<#points> <dimension> [<#attributes> <boundary markers 0|1>]'");
  const std::uint64_t n = count_of(in, v[0], "the point count");
  if (v[1] != 3) in.fail_at_token("expected dimension 3", ErrorKind::Unsupported);
  const std::uint64_t attrs = v.size() > 2 ? count_of(in, v[2], "the attribute count") : 0;
  const bool marker = v.size() > 3 && v[3] != 0;
  if (attrs > 64) in.fail_at_token("more than 64 attributes per point");
  in.require_tokens(n * (4 + attrs), "point values");
  Nodes out;
  out.positions = Array<glm::vec3>(std::size_t(n), Uninitialized{});
  // One array each: copies of one Array would share its storage.
  std::vector<Array<float>> a;
  for (std::uint64_t k = 0; k < attrs + (marker ? 1 : 0); ++k)
    a.emplace_back(std::size_t(n), Uninitialized{});
  for (std::uint64_t i = 0; i < n; ++i) {
    if (!numbers(in, line, v))
      in.fail("unexpected end of file: expected point " + std::to_string(i));
    if (v.size() < 4 + attrs + (marker ? 1 : 0))
      in.fail_at_token("expected '<index> x y z' and " + std::to_string(attrs) + " attributes" +
                       (marker ? " and a marker" : ""));
    if (i == 0) out.base = std::int64_t(v[0]);
    if (v[0] != double(out.base + std::int64_t(i)))
      in.fail_at_token("expected point number " + std::to_string(out.base + std::int64_t(i)));
    out.positions[i] = glm::vec3(float(v[1]), float(v[2]), float(v[3]));
    for (std::size_t k = 0; k < a.size(); ++k) a[k][i] = float(v[4 + k]);
  }
  check_finite_positions(out.positions, in.where(), "point");
  for (std::size_t k = 0; k < a.size(); ++k) {
    DataArray d;
    d.name = k < attrs ? "attribute_" + std::to_string(k) : "boundary_marker";
    d.file_type = "double";
    d.values = a[k];
    out.arrays.push_back(std::move(d));
  }
  return out;
}

// .ele (k = 4 or 10 nodes, attributes) or .face (3 nodes, marker).
ArrayStorage<std::uint32_t> read_cells(InputStream& in, const Nodes& nodes, bool faces, int& per,
                                       std::vector<DataArray>& arrays) {
  std::string line;
  std::vector<double> v;
  if (!numbers(in, line, v) || v.empty()) in.fail("expected the header line");
  const std::uint64_t n = count_of(in, v[0], "the count");
  per = faces ? 3 : (v.size() > 1 ? int(v[1]) : 4);
  if (per != 3 && per != 4 && per != 10) in.fail_at_token("expected 4 or 10 nodes per tetrahedron");
  if (per == 10)
    in.fail_at_token("10-node (second-order) TetGen tetrahedra are not supported",
                     ErrorKind::Unsupported);
  const std::uint64_t extra = faces
                                  ? (v.size() > 1 && v[1] != 0 ? 1 : 0)
                                  : (v.size() > 2 ? count_of(in, v[2], "the attribute count") : 0);
  if (extra > 64) in.fail_at_token("more than 64 attributes per cell");
  in.require_tokens(n * (1 + std::uint64_t(per) + extra), "cell values");
  ArrayStorage<std::uint32_t> conn(std::size_t(n) * std::size_t(per));
  std::vector<Array<float>> a;  // one array each (copies would share storage)
  for (std::uint64_t k = 0; k < extra; ++k) a.emplace_back(std::size_t(n), Uninitialized{});
  const std::size_t points = nodes.positions.size();
  for (std::uint64_t c = 0; c < n; ++c) {
    if (!numbers(in, line, v))
      in.fail("unexpected end of file: expected cell " + std::to_string(c));
    if (v.size() < 1 + std::size_t(per) + extra)
      in.fail_at_token("expected '<index>' and " + std::to_string(per) + " node numbers");
    for (int j = 0; j < per; ++j) {
      const double id = v[std::size_t(j) + 1] - double(nodes.base);
      if (!(id >= 0 && id < double(points)) || id != std::floor(id))
        in.fail_at_token("cell " + std::to_string(c) + " refers to point " +
                         std::to_string(std::int64_t(v[std::size_t(j) + 1])) +
                         ", but the points are " + std::to_string(nodes.base) + ".." +
                         std::to_string(nodes.base + std::int64_t(points) - 1));
      conn[std::size_t(c) * std::size_t(per) + std::size_t(j)] = std::uint32_t(id);
    }
    for (std::size_t k = 0; k < extra; ++k) a[k][c] = float(v[1 + std::size_t(per) + k]);
  }
  for (std::size_t k = 0; k < extra; ++k) {
    DataArray d;
    d.name = faces ? "boundary_marker" : (k == 0 ? "region" : "attribute_" + std::to_string(k));
    d.association = Association::Cell;
    d.file_type = "double";
    d.values = a[k];
    arrays.push_back(std::move(d));
  }
  return conn;
}

}  // namespace

ImportResult read_tetgen(InputStream& in, const ImportOptions& o) {
  const std::filesystem::path p(in.name());
  const std::string ext = p.extension().string();
  const std::filesystem::path base = p.parent_path() / p.stem();
  auto sibling = [&](const char* e) { return base.string() + e; };
  ImportReport report;
  // The .node file: this stream when it is one, else the sibling.
  std::optional<InputStream> node_file;
  if (ext != ".node") node_file.emplace(InputStream::open_file(sibling(".node")));
  InputStream& nin = ext == ".node" ? in : *node_file;
  Nodes nodes = read_nodes(nin);
  std::vector<DataArray> arrays = std::move(nodes.arrays);
  const ErrorLocation where = file_location(in.name(), 0);
  Object obj;
  std::optional<InputStream> cell_file;
  InputStream* cin = nullptr;
  bool faces = false;
  if (ext == ".ele" || ext == ".face") {
    cin = &in;
    faces = ext == ".face";
  } else if (std::filesystem::exists(sibling(".ele"))) {
    cell_file.emplace(InputStream::open_file(sibling(".ele")));
    cin = &*cell_file;
  } else if (std::filesystem::exists(sibling(".face"))) {
    cell_file.emplace(InputStream::open_file(sibling(".face")));
    cin = &*cell_file;
    faces = true;
  }
  if (!cin) {
    PointObject pts;
    pts.positions = nodes.positions;
    report.notes.push_back("no .ele or .face beside the .node: read as points");
    obj = std::move(pts);
  } else {
    int per = 0;
    ArrayStorage<std::uint32_t> conn = read_cells(*cin, nodes, faces, per, arrays);
    report.notes.push_back(std::string("cells from ") + cin->name() + ", points numbered from " +
                           std::to_string(nodes.base));
    if (faces) {
      PolygonObject m;
      m.positions = nodes.positions;
      m.triangles = Array<glm::uvec3>(conn.size() / 3, Uninitialized{});
      if (!conn.empty())
        std::memcpy(m.triangles.data(), conn.data(), conn.size() * sizeof(std::uint32_t));
      obj = std::move(m);
    } else {
      UnstructuredVolumeObject u;
      u.cell_type = CellType::Tetrahedra;
      u.positions = nodes.positions;
      u.connectivity = Array<std::uint32_t>(std::move(conn));
      obj = std::move(u);
    }
  }
  attach_arrays(obj, arrays, o, report, where);
  return finish_import(std::move(obj), std::move(report), where);
}

}  // namespace tsubu::io
