// Renderers a scene file names, by their class name, with their parameters.
// Every renderer tsubu has gets a row in kRenderers; docs/scene_files.md lists
// the keys of each.
#include "scene/scene_parts.hpp"
#include "tsubu/render/line_renderer.hpp"
#include "tsubu/render/particle_based_renderer.hpp"
#include "tsubu/render/polygon_renderer.hpp"
#include "tsubu/render/ray_casting_renderer.hpp"
#include "tsubu/render/stochastic_point_renderer.hpp"
#include "tsubu/render/stochastic_polygon_renderer.hpp"
#include "tsubu/render/stochastic_tetrahedra_renderer.hpp"
#include "tsubu/render/stochastic_uniform_grid_renderer.hpp"
#include "tsubu/render/tetrahedra_renderer.hpp"

namespace tsubu::detail {

namespace {

using Made = std::shared_ptr<const Renderer>;

Made point_renderer(const JsonAt& j, const SceneResources&) {
  j.allow_only({"type", "point_size", "opacity", "shading"});
  StochasticPointRenderer::Params p;
  if (auto v = j.find("point_size")) p.point_size_px = float(v->number_in(1e-3, 256));
  if (auto v = j.find("opacity")) p.opacity = float(v->number_in(0, 1));
  if (auto v = j.find("shading")) p.shading = parse_shading(*v);
  return std::make_shared<StochasticPointRenderer>(p);
}

Made particle_renderer(const JsonAt& j, const SceneResources&) {
  j.allow_only({"type", "subpixel_level", "size_scale", "shading"});
  ParticleBasedRenderer::Params p;
  if (auto v = j.find("subpixel_level")) p.subpixel_level = int(v->integer_in(1, 16));
  if (auto v = j.find("size_scale")) p.size_scale = float(v->number_in(1e-6, 1e6));
  if (auto v = j.find("shading")) p.shading = parse_shading(*v);
  return std::make_shared<ParticleBasedRenderer>(p);
}

VolumeRenderParams volume_params(const JsonAt& j, const SceneResources& r) {
  j.allow_only({"type", "step", "transfer_function", "termination", "shading",
                "empty_space_skipping", "macro_cell_voxels"});
  VolumeRenderParams p;
  if (auto v = j.find("step")) p.step_voxels = float(v->number_in(1e-4, 1e4));
  if (auto v = j.find("transfer_function")) p.transfer_function = transfer_function_ref(*v, r);
  if (auto v = j.find("termination")) p.termination_alpha = float(v->number_in(0, 1));
  if (auto v = j.find("shading")) p.shading = parse_shading(*v);
  if (auto v = j.find("empty_space_skipping")) p.empty_space_skipping = v->boolean();
  if (auto v = j.find("macro_cell_voxels")) p.macro_cell_voxels = int(v->integer_in(0, 1024));
  return p;
}
Made ray_casting(const JsonAt& j, const SceneResources& r) {
  return std::make_shared<RayCastingRenderer>(volume_params(j, r));
}
Made stochastic_grid(const JsonAt& j, const SceneResources& r) {
  return std::make_shared<StochasticUniformGridRenderer>(volume_params(j, r));
}

void tetrahedra_params(const JsonAt& j, const SceneResources& r, TetrahedraParams& p) {
  if (auto v = j.find("transfer_function")) p.transfer_function = transfer_function_ref(*v, r);
  if (auto v = j.find("opacity_unit_distance"))
    p.opacity_unit_distance = float(v->number_in(0, 1e9));
  if (auto v = j.find("morton_order")) p.morton_order = v->boolean();
  if (auto v = j.find("shading")) p.shading = parse_shading(*v);
}
Made tetrahedra(const JsonAt& j, const SceneResources& r) {
  j.allow_only({"type", "transfer_function", "opacity_unit_distance", "morton_order", "shading",
                "early_termination"});
  TetrahedraRenderer::Params p;
  tetrahedra_params(j, r, p);
  if (auto v = j.find("early_termination")) p.early_termination = float(v->number_in(0, 1));
  return std::make_shared<TetrahedraRenderer>(p);
}
Made stochastic_tetrahedra(const JsonAt& j, const SceneResources& r) {
  j.allow_only({"type", "transfer_function", "opacity_unit_distance", "morton_order", "shading",
                "share_walk"});
  StochasticTetrahedraRenderer::Params p;
  tetrahedra_params(j, r, p);
  if (auto v = j.find("share_walk")) p.share_walk = v->boolean();
  return std::make_shared<StochasticTetrahedraRenderer>(p);
}

Made polygon(const JsonAt& j, const SceneResources&) {
  j.allow_only({"type", "shading", "termination", "edge_factor"});
  PolygonRenderer::Params p;
  if (auto v = j.find("shading")) p.shading = parse_shading(*v);
  if (auto v = j.find("termination")) p.termination = float(v->number_in(0, 1));
  if (auto v = j.find("edge_factor")) p.edge_factor = float(v->number_in(0, 16));
  return std::make_shared<PolygonRenderer>(p);
}
Made stochastic_polygon(const JsonAt& j, const SceneResources&) {
  j.allow_only({"type", "shading", "depth_offset", "edge_factor", "reuse_layers"});
  StochasticPolygonRenderer::Params p;
  if (auto v = j.find("shading")) p.shading = parse_shading(*v);
  if (auto v = j.find("depth_offset")) p.depth_offset = float(v->number_in(-1e9, 1e9));
  if (auto v = j.find("edge_factor")) p.edge_factor = float(v->number_in(0, 16));
  if (auto v = j.find("reuse_layers")) p.reuse_layers = v->boolean();
  return std::make_shared<StochasticPolygonRenderer>(p);
}

LineStyle line_style(const JsonAt& j) {
  return j.choice<LineStyle>({{"flat", LineStyle::Flat}, {"round", LineStyle::Round}});
}
Made line(const JsonAt& j, const SceneResources&) {
  j.allow_only({"type", "style", "shading", "termination"});
  LineRenderer::Params p;
  if (auto v = j.find("style")) p.style = line_style(*v);
  if (auto v = j.find("shading")) p.shading = parse_shading(*v);
  if (auto v = j.find("termination")) p.termination = float(v->number_in(0, 1));
  return std::make_shared<LineRenderer>(p);
}
Made stochastic_line(const JsonAt& j, const SceneResources&) {
  j.allow_only({"type", "style", "shading", "depth_offset", "reuse_layers"});
  StochasticLineRenderer::Params p;
  if (auto v = j.find("style")) p.style = line_style(*v);
  if (auto v = j.find("shading")) p.shading = parse_shading(*v);
  if (auto v = j.find("depth_offset")) p.depth_offset = float(v->number_in(-1e9, 1e9));
  if (auto v = j.find("reuse_layers")) p.reuse_layers = v->boolean();
  return std::make_shared<StochasticLineRenderer>(p);
}

using Factory = Made (*)(const JsonAt&, const SceneResources&);
struct Row {
  const char* type;
  Factory make;
};
constexpr Row kRenderers[] = {
    {"StochasticPointRenderer", point_renderer},
    {"ParticleBasedRenderer", particle_renderer},
    {"RayCastingRenderer", ray_casting},
    {"StochasticUniformGridRenderer", stochastic_grid},
    {"TetrahedraRenderer", tetrahedra},
    {"StochasticTetrahedraRenderer", stochastic_tetrahedra},
    {"PolygonRenderer", polygon},
    {"StochasticPolygonRenderer", stochastic_polygon},
    {"LineRenderer", line},
    {"StochasticLineRenderer", stochastic_line},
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
