#include "scene/scene_parts.hpp"

#include <glm/gtc/matrix_transform.hpp>

namespace tsubu::detail {

TransferFunction parse_transfer_function(const JsonAt& j) {
  j.allow_only({"preset", "colors", "opacities", "range", "resolution"});
  const int resolution = j.has("resolution") ? int(j.at("resolution").integer_in(2, 65536)) : 256;
  TransferFunction tf = TransferFunction::preset(
      j.has("preset") ? j.at("preset").choice<ColorMapPreset>({{"rainbow", ColorMapPreset::Rainbow},
                                                               {"coolwarm", ColorMapPreset::CoolWarm},
                                                               {"viridis", ColorMapPreset::Viridis},
                                                               {"grayscale", ColorMapPreset::Grayscale}})
                      : ColorMapPreset::Rainbow,
      resolution);
  if (auto c = j.find("colors")) {
    std::vector<ColorPoint> pts;
    for (std::size_t i = 0; i < c->size(); ++i) {
      const glm::vec4 v = (*c)[i].vec<4>();  // [value, r, g, b]
      pts.push_back({v.x, {v.y, v.z, v.w}});
    }
    if (pts.empty()) c->fail("expected at least one colour point [value, r, g, b]");
    tf.set_colors(std::move(pts));
  }
  if (auto o = j.find("opacities")) {
    std::vector<OpacityPoint> pts;
    for (std::size_t i = 0; i < o->size(); ++i) {
      const glm::vec2 v = (*o)[i].vec<2>();  // [value, opacity]
      if (!(v.y >= 0.0f && v.y <= 1.0f)) (*o)[i].fail("opacity must lie in [0, 1]");
      pts.push_back({v.x, v.y});
    }
    if (pts.empty()) o->fail("expected at least one opacity point [value, opacity]");
    tf.set_opacities(std::move(pts));
  }
  if (auto r = j.find("range")) {
    const glm::vec2 v = r->vec<2>();
    if (!(v.x < v.y)) r->fail("range must be [min, max] with min < max");
    tf.set_range(v.x, v.y);
  }
  return tf;
}

TransferFunction transfer_function_ref(const JsonAt& j, const SceneResources& r) {
  if (j.is_string()) {
    auto it = r.transfer_functions.find(j.string());
    if (it == r.transfer_functions.end())
      j.fail("no transfer function named '" + j.string() + "' in transfer_functions");
    return it->second;
  }
  return parse_transfer_function(j);
}

Shading parse_shading(const JsonAt& j) {
  j.allow_only({"model", "ambient", "diffuse", "specular", "shininess", "two_sided"});
  Shading s;
  s.model = j.has("model") ? j.at("model").choice<ShadingModel>({{"none", ShadingModel::None},
                                                                 {"lambert", ShadingModel::Lambert},
                                                                 {"phong", ShadingModel::Phong},
                                                                 {"blinn_phong", ShadingModel::BlinnPhong}})
                           : ShadingModel::Lambert;
  if (auto v = j.find("ambient")) s.ambient = float(v->number_in(0, 1));
  if (auto v = j.find("diffuse")) s.diffuse = float(v->number_in(0, 1));
  if (auto v = j.find("specular")) s.specular = float(v->number_in(0, 1));
  if (auto v = j.find("shininess")) s.shininess = float(v->number_in(0, 10000));
  if (auto v = j.find("two_sided")) s.two_sided = v->boolean();
  return s;
}

Light parse_light(const JsonAt& j) {
  j.allow_only({"type", "position", "direction", "color", "intensity"});
  Light l;
  l.type = j.has("type") ? j.at("type").choice<LightType>({{"directional", LightType::Directional},
                                                           {"point", LightType::Point}})
                         : LightType::Directional;
  if (auto v = j.find("position")) l.position = v->vec<3>();
  if (auto v = j.find("direction")) {
    l.direction = v->vec<3>();
    if (!(glm::length(l.direction) > 0.0f)) v->fail("direction must not be zero");
    l.direction = glm::normalize(l.direction);
  }
  if (auto v = j.find("color")) l.color = v->vec<3>();
  if (auto v = j.find("intensity")) l.intensity = float(v->number_in(0, 1e6));
  return l;
}

glm::mat4 parse_xform(const JsonAt& j) {
  j.allow_only({"translate", "rotate", "scale", "matrix"});
  if (auto m = j.find("matrix")) {
    // Row-major, 16 numbers, as written on paper.
    if (m->size() != 16) m->fail("expected 16 numbers (row-major 4x4)");
    glm::mat4 out;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) out[c][r] = float((*m)[std::size_t(r * 4 + c)].number());
    if (j.has("translate") || j.has("rotate") || j.has("scale"))
      j.fail("give either matrix or translate/rotate/scale, not both");
    return out;
  }
  // Applied to points as scale, then rotate, then translate.
  glm::mat4 out(1.0f);
  if (auto t = j.find("translate")) out = glm::translate(out, t->vec<3>());
  if (auto r = j.find("rotate")) {
    const glm::vec4 v = r->vec<4>();  // [degrees, axis x, y, z]
    const glm::vec3 axis(v.y, v.z, v.w);
    if (!(glm::length(axis) > 0.0f)) r->fail("rotation axis must not be zero");
    out = glm::rotate(out, glm::radians(v.x), glm::normalize(axis));
  }
  if (auto s = j.find("scale")) {
    const glm::vec3 v = s->value().is_number() ? glm::vec3(float(s->number())) : s->vec<3>();
    if (!(v.x != 0.0f && v.y != 0.0f && v.z != 0.0f)) s->fail("scale must not be zero");
    out = glm::scale(out, v);
  }
  return out;
}

}  // namespace tsubu::detail
