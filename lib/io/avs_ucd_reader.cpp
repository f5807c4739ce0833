// AVS UCD (.inp, ASCII): nodes with arbitrary ids, cells of type pt, line, tri,
// quad, tet, pyr, prism, hex, then optional node and cell data. UCD numbers the
// nodes of a cell differently from VTK for tet, pyr, prism and hex: the hex lists
// its top face first, the prism its top face first with both faces turned the other
// way, the tet swaps its last two nodes, the pyramid puts its apex first. They are
// permuted into tsubu's (VTK's) order as meshio does (meshio/_avsucd.py, after the
// LaGriT read_avs documentation). Checked against hybrid.inp, which meshio wrote
// from gmsh's hybrid.vtk; no file written by AVS itself is on hand to check against.
#include <map>
#include <sstream>
#include <unordered_map>

#include "io/import_support.hpp"
#include "io/readers.hpp"

namespace tsubu::io {

namespace {

struct UcdType {
  const char* name;
  int nodes;
  int dim;
  std::optional<CellType> cell;
  int to_vtk[8];  // vtk node i = ucd node to_vtk[i]
};

const UcdType kTypes[] = {
    {"pt", 1, 0, std::nullopt, {0}},
    {"line", 2, 1, std::nullopt, {0, 1}},
    {"tri", 3, 2, std::nullopt, {0, 1, 2}},
    {"quad", 4, 2, std::nullopt, {0, 1, 2, 3}},
    {"tet", 4, 3, CellType::Tetrahedra, {0, 1, 3, 2}},
    {"pyr", 5, 3, CellType::Pyramid, {1, 2, 3, 4, 0}},
    {"prism", 6, 3, CellType::Prism, {3, 5, 4, 0, 2, 1}},
    {"hex", 8, 3, CellType::Hexahedra, {4, 5, 6, 7, 0, 1, 2, 3}},
};

bool data_line(InputStream& in, std::string& line) {
  while (in.next_line(line)) {
    const std::size_t s = line.find_first_not_of(" \t\r");
    if (s == std::string::npos || line[s] == '#') continue;
    return true;
  }
  return false;
}

std::vector<std::string> words(const std::string& line) {
  std::vector<std::string> w;
  std::istringstream ss(line);
  for (std::string s; ss >> s;) w.push_back(s);
  return w;
}

template <class T>
T number(const InputStream& in, const std::string& w, const char* what) {
  T v{};
  if (!parse_number(std::string_view(w), v))
    in.fail_at_token(std::string("expected ") + what + ", got '" + w.substr(0, 40) + "'");
  return v;
}

// "ncomp c1 c2 ..", ncomp label lines, then one line per item: id v1 .. vN.
void read_data(InputStream& in, std::size_t items,
               const std::unordered_map<std::int64_t, std::uint32_t>* ids, Association assoc,
               std::vector<DataArray>& out) {
  std::string line;
  if (!data_line(in, line)) in.fail("unexpected end of file: expected the data component counts");
  auto w = words(line);
  const int n = number<int>(in, w[0], "the number of data components");
  if (n < 1 || n > 64 || w.size() < std::size_t(n) + 1)
    in.fail_at_token("expected 'n c1 .. cn' with 1 <= n <= 64");
  std::vector<int> comps;
  int total = 0;
  for (int i = 0; i < n; ++i) {
    comps.push_back(number<int>(in, w[std::size_t(i) + 1], "a component count"));
    if (comps.back() < 1 || comps.back() > 9) in.fail_at_token("component counts must be 1 to 9");
    total += comps.back();
  }
  std::vector<std::string> names;
  for (int i = 0; i < n; ++i) {
    if (!data_line(in, line)) in.fail("unexpected end of file: expected a 'label, unit' line");
    names.push_back(words(line.substr(0, line.find(','))).empty()
                        ? "data"
                        : words(line.substr(0, line.find(',')))[0]);
  }
  in.require_tokens(items * std::size_t(total + 1), "data values");
  std::vector<Array<float>> values;
  for (int c : comps) values.emplace_back(items * std::size_t(c));
  std::vector<bool> seen(items, false);
  for (std::size_t k = 0; k < items; ++k) {
    if (!data_line(in, line))
      in.fail("unexpected end of file: expected data for item " + std::to_string(k));
    w = words(line);
    if (w.size() < std::size_t(total) + 1)
      in.fail_at_token("expected an id and " + std::to_string(total) + " values");
    const auto id = number<std::int64_t>(in, w[0], "an id");
    std::size_t at = k;
    if (ids) {
      const auto it = ids->find(id);
      if (it == ids->end()) in.fail_at_token("data for node " + w[0] + ", which is not defined");
      at = it->second;
    }
    if (at >= items || seen[at])
      in.fail_at_token("data for item " + w[0] + " given twice or out of range");
    seen[at] = true;
    std::size_t col = 1;
    for (std::size_t a = 0; a < comps.size(); ++a)
      for (int c = 0; c < comps[a]; ++c)
        values[a][at * std::size_t(comps[a]) + std::size_t(c)] =
            number<float>(in, w[col++], "a data value");
  }
  for (std::size_t a = 0; a < comps.size(); ++a) {
    DataArray d;
    d.name = names[a];
    d.association = assoc;
    d.components = comps[a];
    d.file_type = "float";
    d.values = values[a];
    out.push_back(std::move(d));
  }
}

}  // namespace

ImportResult read_avs_ucd(InputStream& in, const ImportOptions& o) {
  std::string line;
  if (!data_line(in, line))
    in.fail("expected '<nodes> <cells> <node data> <cell data> <model data>'");
  auto w = words(line);
  if (w.size() < 5)
    in.fail_at_token("expected '<nodes> <cells> <node data> <cell data> <model data>'");
  const auto nn = number<std::uint32_t>(in, w[0], "the node count");
  const auto nc = number<std::uint32_t>(in, w[1], "the cell count");
  const auto nd = number<std::uint32_t>(in, w[2], "the node data count");
  const auto cd = number<std::uint32_t>(in, w[3], "the cell data count");
  in.require_tokens(std::uint64_t(nn) * 4 + std::uint64_t(nc) * 4, "nodes and cells");
  const ErrorLocation where = in.token_where();
  Array<glm::vec3> pos(nn);
  std::unordered_map<std::int64_t, std::uint32_t> ids;
  for (std::uint32_t i = 0; i < nn; ++i) {
    if (!data_line(in, line)) in.fail("unexpected end of file: expected node " + std::to_string(i));
    w = words(line);
    if (w.size() < 4) in.fail_at_token("expected '<id> x y z'");
    if (!ids.emplace(number<std::int64_t>(in, w[0], "a node id"), i).second)
      in.fail_at_token("node id " + w[0] + " is defined twice");
    for (int a = 0; a < 3; ++a)
      pos[i][a] = number<float>(in, w[std::size_t(a) + 1], "a coordinate");
  }
  check_finite_positions(pos, where, "node");
  std::vector<const UcdType*> types(nc);
  ArrayStorage<std::uint32_t> conn;
  std::map<std::string, std::size_t> skipped;
  std::vector<std::uint32_t> keep;
  std::optional<CellType> single;
  bool mixed = false;
  int max_dim = 0;
  std::vector<std::uint32_t> nodes;
  ArrayStorage<glm::uvec3> tris;  // tri and quad cells, for a surface-only file
  std::vector<std::uint32_t> tri_cell;
  for (std::uint32_t c = 0; c < nc; ++c) {
    if (!data_line(in, line)) in.fail("unexpected end of file: expected cell " + std::to_string(c));
    w = words(line);
    if (w.size() < 3) in.fail_at_token("expected '<id> <material> <type> <nodes>'");
    const UcdType* t = nullptr;
    for (const auto& k : kTypes)
      if (w[2] == k.name) t = &k;
    if (!t)
      in.fail_at_token(
          "unknown cell type '" + w[2] + "'; expected pt, line, tri, quad, tet, pyr, prism or hex",
          ErrorKind::Unsupported);
    if (w.size() != 3 + std::size_t(t->nodes))
      in.fail_at_token(std::string("a ") + t->name + " needs " + std::to_string(t->nodes) +
                       " nodes");
    nodes.clear();
    for (int j = 0; j < t->nodes; ++j) {
      const auto it = ids.find(number<std::int64_t>(in, w[3 + std::size_t(j)], "a node id"));
      if (it == ids.end())
        in.fail_at_token("cell " + w[0] + " refers to node " + w[3 + std::size_t(j)] +
                         ", which is not defined");
      nodes.push_back(it->second);
    }
    max_dim = std::max(max_dim, t->dim);
    types[c] = t;
    if (t->dim == 2) triangulate_fan(nodes.data(), nodes.size(), c, tris, tri_cell);
    if (!t->cell) continue;
    for (int j = 0; j < t->nodes; ++j) conn.push_back(nodes[std::size_t(t->to_vtk[j])]);
    if (single && *single != *t->cell) mixed = true;
    single = t->cell;
    keep.push_back(c);
  }
  for (std::uint32_t c = 0; c < nc; ++c)
    if (!types[c]->cell) ++skipped[types[c]->name];
  std::vector<DataArray> arrays;
  if (nd > 0) read_data(in, nn, &ids, Association::Point, arrays);
  if (cd > 0) read_data(in, nc, nullptr, Association::Cell, arrays);
  ImportReport report;
  report.cells = nc;
  if (keep.empty()) {
    // No volume cells: the surface cells as a triangle mesh.
    if (tris.empty())
      throw Error(ErrorKind::Unsupported, "no volume or surface cells to read", where);
    PolygonObject p;
    p.positions = pos;
    p.triangles = Array<glm::uvec3>(std::move(tris));
    for (auto& a : arrays)
      if (a.association == Association::Cell)
        a.values = gather_tuples(a.values, a.components, tri_cell);
    report.notes.push_back("no volume cells: tri and quad cells are read as triangles");
    Object obj = std::move(p);
    attach_arrays(obj, arrays, o, report, where);
    return finish_import(std::move(obj), std::move(report), where);
  }
  if (!skipped.empty()) {
    std::string s;
    for (const auto& [k, n] : skipped) s += (s.empty() ? "" : ", ") + std::to_string(n) + " " + k;
    report.notes.push_back("skipped cells of lower dimension: " + s);
  }
  UnstructuredVolumeObject u;
  u.positions = pos;
  u.connectivity = Array<std::uint32_t>(std::move(conn));
  if (mixed) {
    u.cell_type = CellType::Mixed;
    u.cell_types = Array<CellType>(keep.size());
    u.cell_offsets = Array<std::uint64_t>(keep.size() + 1);
    u.cell_offsets[0] = 0;
    for (std::size_t i = 0; i < keep.size(); ++i) {
      u.cell_types[i] = *types[keep[i]]->cell;
      u.cell_offsets[i + 1] = u.cell_offsets[i] + std::uint64_t(types[keep[i]]->nodes);
    }
  } else {
    u.cell_type = *single;
  }
  for (auto& a : arrays)
    if (a.association == Association::Cell) a.values = gather_tuples(a.values, a.components, keep);
  Object obj = std::move(u);
  attach_arrays(obj, arrays, o, report, where);
  return finish_import(std::move(obj), std::move(report), where);
}

}  // namespace tsubu::io
