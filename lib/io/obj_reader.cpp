// Wavefront OBJ: v (with optional r g b), vn, vt, f with v, v/vt, v//vn and
// v/vt/vn corners, negative (relative) indices, polygons fan-triangulated, l
// polylines. Materials, groups and smoothing are noted and skipped.
#include <charconv>
#include <set>

#include "io/import_support.hpp"
#include "io/readers.hpp"

namespace tsubu::io {

namespace {

std::string_view next_word(std::string_view& s) {
  std::size_t i = 0;
  while (i < s.size() && (s[i] == ' ' || s[i] == '\t')) ++i;
  std::size_t j = i;
  while (j < s.size() && s[j] != ' ' && s[j] != '\t') ++j;
  const std::string_view w = s.substr(i, j - i);
  s.remove_prefix(j);
  return w;
}

class ObjReader {
 public:
  ObjReader(InputStream& in, const ImportOptions& o) : in_(in), opt_(o) {}
  ImportResult read();

 private:
  [[noreturn]] void fail(const std::string& m) const { in_.fail_at_token(m); }
  float number(std::string_view& rest, const char* what) {
    const std::string_view w = next_word(rest);
    float v = 0.0f;
    if (w.empty() || !parse_number(w, v))
      fail(std::string("expected ") + what + ", got '" + std::string(w.substr(0, 40)) + "'");
    return v;
  }
  // A 1-based or negative (relative) index into a list of `count` items.
  std::uint32_t resolve(std::string_view w, std::size_t count, const char* what) const {
    std::int64_t i = 0;
    if (!parse_number(w, i) || i == 0)
      fail(std::string("expected a non-zero ") + what + " index, got '" +
           std::string(w.substr(0, 40)) + "'");
    const std::int64_t r = i > 0 ? i - 1 : std::int64_t(count) + i;
    if (r < 0 || r >= std::int64_t(count))
      fail(std::string(what) + " index " + std::string(w) +
           " is out of range: " + std::to_string(count) + " defined so far");
    return std::uint32_t(r);
  }

  InputStream& in_;
  const ImportOptions& opt_;
  ArrayStorage<glm::vec3> pos_;
  std::vector<glm::vec3> normals_;
  ArrayStorage<glm::u8vec3> colours_;
  std::size_t texcoords_ = 0;
  ArrayStorage<glm::uvec3> tris_;
  ArrayStorage<std::uint32_t> segments_;
  // The normal each position was given by the faces; a position given two
  // different normals drops per-vertex normals (OBJ indexes them separately).
  std::vector<std::uint32_t> vertex_normal_;
  bool normals_consistent_ = true;
  std::set<std::string> skipped_;
};

ImportResult ObjReader::read() {
  const ErrorLocation where = in_.where();
  std::string line;
  std::vector<std::uint32_t> face;
  constexpr std::uint32_t kNone = ~0u;
  while (in_.next_line(line)) {
    std::string_view rest = line;
    const std::string_view key = next_word(rest);
    if (key.empty() || key[0] == '#') continue;
    if (key == "v") {
      glm::vec3 p;
      for (int a = 0; a < 3; ++a) p[a] = number(rest, "a vertex coordinate");
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
        fail("vertex coordinates must be finite");
      std::string_view probe = rest;
      const std::string_view w4 = next_word(probe);
      if (!w4.empty()) {
        // "v x y z w" or "v x y z r g b" (colours in [0, 1], a common extension).
        const float a = number(rest, "w or a colour");
        if (!next_word(probe).empty()) {
          const float g = number(rest, "a colour"), b = number(rest, "a colour");
          colours_.resize(pos_.size(), glm::u8vec3(255));
          auto to8 = [](float c) {
            return std::uint8_t(
                std::lround(std::isfinite(c) ? std::clamp(c, 0.0f, 1.0f) * 255.0f : 0.0f));
          };
          colours_.push_back({to8(a), to8(g), to8(b)});
        }
      }
      pos_.push_back(p);
      if (pos_.size() > std::numeric_limits<std::uint32_t>::max() - 1) fail("too many vertices");
    } else if (key == "vn") {
      glm::vec3 n;
      for (int a = 0; a < 3; ++a) n[a] = number(rest, "a normal component");
      normals_.push_back(n);
    } else if (key == "vt") {
      ++texcoords_;
    } else if (key == "f" || key == "l") {
      face.clear();
      for (std::string_view w = next_word(rest); !w.empty(); w = next_word(rest)) {
        const std::size_t s1 = w.find('/');
        const std::uint32_t v = resolve(w.substr(0, s1), pos_.size(), "vertex");
        face.push_back(v);
        if (s1 == std::string_view::npos) continue;
        const std::string_view after = w.substr(s1 + 1);
        const std::size_t s2 = after.find('/');
        const std::string_view vt = after.substr(0, s2);
        if (!vt.empty()) resolve(vt, texcoords_, "texture coordinate");
        if (s2 == std::string_view::npos || key == "l") continue;
        const std::uint32_t n = resolve(after.substr(s2 + 1), normals_.size(), "normal");
        vertex_normal_.resize(pos_.size(), kNone);
        if (vertex_normal_[v] == kNone)
          vertex_normal_[v] = n;
        else if (vertex_normal_[v] != n && normals_[vertex_normal_[v]] != normals_[n])
          normals_consistent_ = false;
      }
      if (key == "l") {
        for (std::size_t i = 1; i < face.size(); ++i) {
          segments_.push_back(face[i - 1]);
          segments_.push_back(face[i]);
        }
        continue;
      }
      if (face.size() < 3)
        fail("a face needs at least 3 vertices, got " + std::to_string(face.size()));
      for (std::size_t i = 2; i < face.size(); ++i)
        tris_.emplace_back(face[0], face[i - 1], face[i]);
    } else if (key == "o" || key == "g" || key == "s" || key == "usemtl" || key == "mtllib" ||
               key == "vp" || key == "p" || key == "cstype" || key == "deg" || key == "curv" ||
               key == "surf" || key == "parm" || key == "end") {
      skipped_.insert(std::string(key));
    } else {
      fail("unknown statement '" + std::string(key.substr(0, 40)) +
           "'; expected v, vn, vt, f, l, o, g, s, usemtl or mtllib");
    }
  }
  ImportReport r;
  if (!skipped_.empty()) {
    std::string s;
    for (const auto& k : skipped_) s += (s.empty() ? "" : " ") + k;
    r.notes.push_back("statements not read: " + s);
  }
  Object obj;
  Array<glm::vec3> positions(std::move(pos_));
  if (!colours_.empty()) colours_.resize(positions.size(), glm::u8vec3(255));
  if (!tris_.empty()) {
    PolygonObject p;
    p.positions = positions;
    r.cells = tris_.size();
    p.triangles = Array<glm::uvec3>(std::move(tris_));
    if (!vertex_normal_.empty()) {
      bool all = normals_consistent_;
      vertex_normal_.resize(positions.size(), kNone);
      for (auto n : vertex_normal_) all &= n != kNone;
      if (all) {
        p.normals = Array<glm::vec3>(positions.size(), Uninitialized{});
        for (std::size_t i = 0; i < positions.size(); ++i)
          p.normals[i] = normals_[vertex_normal_[i]];
        p.normal_binding = NormalBinding::Vertex;
      } else {
        r.notes.push_back("normals are not one per vertex: face normals are used");
      }
    }
    if (!colours_.empty()) {
      p.colors = Array<glm::u8vec3>(std::move(colours_));
      p.color_binding = ColorBinding::Vertex;
    }
    obj = std::move(p);
  } else if (!segments_.empty()) {
    LineObject l;
    l.type = LineType::Segment;
    l.positions = positions;
    l.connections = Array<std::uint32_t>(std::move(segments_));
    obj = std::move(l);
  } else {
    PointObject p;
    p.positions = positions;
    if (!colours_.empty()) p.colors = Array<glm::u8vec3>(std::move(colours_));
    obj = std::move(p);
  }
  std::vector<DataArray> none;
  attach_arrays(obj, none, opt_, r, where);
  return finish_import(std::move(obj), std::move(r), where);
}

}  // namespace

ImportResult read_obj(InputStream& in, const ImportOptions& options) {
  ObjReader r(in, options);
  return r.read();
}

}  // namespace tsubu::io
