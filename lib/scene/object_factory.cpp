// Objects a scene file names: generated in code, or given inline.
#include "scene/scene_parts.hpp"
#include "tsubu/filter/analytic_volumes.hpp"

namespace tsubu::detail {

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
  j.at("generate").fail("unknown generator '" + kind + "' (expected one of: marschner_lobb)");
}

std::shared_ptr<const Object> inline_points(const JsonAt& j) {
  j.allow_only({"points", "colors", "color", "normals"});
  PointObject p;
  const JsonAt pos = j.at("points");
  p.positions = Array<glm::vec3>(pos.size());
  for (std::size_t i = 0; i < pos.size(); ++i) p.positions[i] = pos[i].vec<3>();
  auto u8 = [](const JsonAt& c) {
    const glm::vec3 v = c.vec<3>();
    for (int k = 0; k < 3; ++k)
      if (!(v[k] >= 0.0f && v[k] <= 1.0f)) c.fail("colour components must lie in [0, 1]");
    return glm::u8vec3(to_unorm8(v.x), to_unorm8(v.y), to_unorm8(v.z));
  };
  if (auto c = j.find("colors")) {
    if (c->size() != p.positions.size()) c->fail("expected one colour per point");
    p.colors = Array<glm::u8vec3>(c->size());
    for (std::size_t i = 0; i < c->size(); ++i) p.colors[i] = u8((*c)[i]);
  }
  if (auto c = j.find("color")) p.color = u8(*c);
  if (auto n = j.find("normals")) {
    if (n->size() != p.positions.size()) n->fail("expected one normal per point");
    p.normals = Array<glm::vec3>(n->size());
    for (std::size_t i = 0; i < n->size(); ++i) p.normals[i] = (*n)[i].vec<3>();
  }
  return std::make_shared<const Object>(std::move(p));
}

}  // namespace

std::shared_ptr<const Object> make_object(const JsonAt& j, const SceneResources&) {
  if (j.has("generate")) return generated(j);
  if (j.has("points")) return inline_points(j);
  j.fail("an object needs 'generate' (made in code) or 'points' (inline)");
}

}  // namespace tsubu::detail
