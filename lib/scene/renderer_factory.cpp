// Renderers a scene file names, by their class name, with their parameters.
// Every renderer tsubu has gets a row in make_renderer().
#include "scene/scene_parts.hpp"
#include "tsubu/render/stochastic_point_renderer.hpp"

namespace tsubu::detail {

namespace {

std::shared_ptr<const Renderer> point_renderer(const JsonAt& j, const SceneResources&) {
  j.allow_only({"type", "point_size", "opacity", "shading"});
  StochasticPointRenderer::Params p;
  if (auto v = j.find("point_size")) p.point_size_px = float(v->number_in(1e-3, 256));
  if (auto v = j.find("opacity")) p.opacity = float(v->number_in(0, 1));
  if (auto v = j.find("shading")) p.shading = parse_shading(*v);
  return std::make_shared<StochasticPointRenderer>(p);
}

using Factory = std::shared_ptr<const Renderer> (*)(const JsonAt&, const SceneResources&);
struct Row {
  const char* type;
  Factory make;
};
constexpr Row kRenderers[] = {
    {"StochasticPointRenderer", point_renderer},
};

}  // namespace

std::shared_ptr<const Renderer> make_renderer(const JsonAt& j, const SceneResources& r) {
  const JsonAt type = j.at("type");
  const std::string name = type.string();
  std::string known;
  for (const Row& row : kRenderers) {
    if (name == row.type) return row.make(j, r);
    known += (known.empty() ? "" : ", ") + std::string(row.type);
  }
  type.fail("unknown renderer '" + name + "' (expected one of: " + known + ")");
}

}  // namespace tsubu::detail
