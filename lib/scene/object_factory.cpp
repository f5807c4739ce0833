// Objects a scene file names: read from a data file, generated in code, or
// given inline.
#include <filesystem>

#include "scene/scene_parts.hpp"
#include "tsubu/filter/analytic_volumes.hpp"
#include "tsubu/filter/structured_to_tetrahedra.hpp"
#include "tsubu/io/importer.hpp"

namespace tsubu::detail {

glm::u8vec3 unit_color(const JsonAt& c) {
  const glm::vec3 v = c.vec<3>();
  for (int k = 0; k < 3; ++k)
    if (!(v[k] >= 0.0f && v[k] <= 1.0f)) c.fail("colour components must lie in [0, 1]");
  return {to_unorm8(v.x), to_unorm8(v.y), to_unorm8(v.z)};
}

namespace {

std::shared_ptr<const Object> generated(const JsonAt& j) {
  const std::string kind = j.at("generate").string();
  if (kind == "marschner_lobb") {
    j.allow_only({"generate", "n", "f_m", "alpha"});
    const unsigned n = j.has("n") ? unsigned(j.at("n").integer_in(2, 2048)) : 64;
    const float f_m = j.has("f_m") ? float(j.at("f_m").number_in(0, 1000)) : 6.0f;
    const float alpha = j.has("alpha") ? float(j.at("alpha").number_in(0, 1000)) : 0.25f;
    return std::make_shared<const Object>(marschner_lobb(n, f_m, alpha));
  }
  if (kind == "marschner_lobb_tetrahedra") {
    // The same field on n^3 nodes, each hexahedral cell cut into 5 tetrahedra.
    j.allow_only({"generate", "n"});
    const unsigned n = j.has("n") ? unsigned(j.at("n").integer_in(2, 512)) : 24;
    return std::make_shared<const Object>(structured_to_tetrahedra(marschner_lobb(n)));
  }
  j.at("generate").fail("unknown generator '" + kind +
                        "' (expected one of: marschner_lobb, marschner_lobb_tetrahedra)");
}

std::shared_ptr<const Object> inline_points(const JsonAt& j) {
  j.allow_only({"points", "colors", "color", "normals"});
  PointObject p;
  const JsonAt pos = j.at("points");
  p.positions = Array<glm::vec3>(pos.size());
  for (std::size_t i = 0; i < pos.size(); ++i) p.positions[i] = pos[i].vec<3>();
  if (auto c = j.find("colors")) {
    if (c->size() != p.positions.size()) c->fail("expected one colour per point");
    p.colors = Array<glm::u8vec3>(c->size());
    for (std::size_t i = 0; i < c->size(); ++i) p.colors[i] = unit_color((*c)[i]);
  }
  if (auto c = j.find("color")) p.color = unit_color(*c);
  if (auto n = j.find("normals")) {
    if (n->size() != p.positions.size()) n->fail("expected one normal per point");
    p.normals = Array<glm::vec3>(n->size());
    for (std::size_t i = 0; i < n->size(); ++i) p.normals[i] = (*n)[i].vec<3>();
  }
  return std::make_shared<const Object>(std::move(p));
}

DataType data_type(const JsonAt& j) {
  return j.choice<DataType>({{"u8", DataType::U8}, {"i16", DataType::I16}, {"u16", DataType::U16},
                             {"i32", DataType::I32}, {"f32", DataType::F32}, {"f64", DataType::F64}});
}

std::shared_ptr<const Object> from_file(const JsonAt& j, const SceneResources& r) {
  j.allow_only({"file", "format", "array", "non_finite", "raw"});
  std::filesystem::path path(j.at("file").string());
  if (path.is_relative() && !r.base_dir.empty()) path = std::filesystem::path(r.base_dir) / path;
  ImportOptions o;
  if (auto v = j.find("format")) {
    try {
      o.format = parse_file_format(v->string());
    } catch (const Error& e) {
      v->fail(e.message());
    }
  }
  if (auto v = j.find("array")) o.array = v->string();
  if (auto v = j.find("non_finite"))
    o.non_finite = v->choice<NonFinitePolicy>({{"keep", NonFinitePolicy::Keep},
                                               {"replace", NonFinitePolicy::Replace},
                                               {"reject", NonFinitePolicy::Reject}});
  if (auto raw = j.find("raw")) {
    raw->allow_only({"dims", "type", "endian", "spacing", "origin", "header_bytes", "veclen"});
    const glm::vec3 d = raw->at("dims").vec<3>();
    for (int a = 0; a < 3; ++a)
      if (!(d[a] >= 1.0f && d[a] <= 1e6f && d[a] == std::floor(d[a])))
        raw->at("dims").fail("dims must be three positive integers");
    o.raw.dims = glm::uvec3(d);
    if (auto v = raw->find("type")) o.raw.type = data_type(*v);
    if (auto v = raw->find("endian"))
      o.raw.endian = v->choice<Endian>({{"little", Endian::Little}, {"big", Endian::Big}});
    if (auto v = raw->find("spacing")) o.raw.spacing = v->vec<3>();
    if (auto v = raw->find("origin")) o.raw.origin = v->vec<3>();
    if (auto v = raw->find("header_bytes")) o.raw.header_bytes = std::uint64_t(v->integer_in(0, 1LL << 50));
    if (auto v = raw->find("veclen")) o.raw.veclen = int(v->integer_in(1, 3));
  }
  // The importer's own error names the file and the byte or line.
  return std::make_shared<const Object>(import_file(path.string(), o).object);
}

}  // namespace

std::shared_ptr<const Object> make_object(const JsonAt& j, const SceneResources& r) {
  if (j.has("file")) return from_file(j, r);
  if (j.has("generate")) return generated(j);
  if (j.has("points")) return inline_points(j);
  j.fail("an object needs 'file' (a data file), 'generate' (made in code) or 'points' (inline)");
}

}  // namespace tsubu::detail
