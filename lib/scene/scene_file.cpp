#include "tsubu/scene/scene_file.hpp"

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "scene/scene_parts.hpp"

namespace tsubu {

namespace {

using detail::JsonAt;

Node parse_node(const JsonAt& j,
                const std::map<std::string, std::shared_ptr<const Object>>& objects,
                const detail::SceneResources& res) {
  j.allow_only({"name", "object", "renderer", "xform", "children"});
  Node n;
  if (auto v = j.find("name")) n.name = v->string();
  if (auto v = j.find("object")) {
    auto it = objects.find(v->string());
    if (it == objects.end()) v->fail("no object named '" + v->string() + "' in objects");
    n.object = it->second;  // shared, not copied, between nodes
  }
  if (auto v = j.find("renderer")) {
    if (!n.object) v->fail("a node with a renderer needs an object");
    n.renderer = detail::make_renderer(*v, res);
  }
  if (auto v = j.find("xform")) n.xform = detail::parse_xform(*v);
  if (auto c = j.find("children"))
    for (std::size_t i = 0; i < c->size(); ++i)
      n.children.push_back(parse_node((*c)[i], objects, res));
  return n;
}

// The named objects of a scene file. An object made "from" another is made
// after it, whatever the order of the keys; a mapper's particles wait for the
// camera (see parse_scene).
struct ObjectTable {
  struct Mapped {
    JsonAt spec;
    std::shared_ptr<const Object> source, stand_in;
  };
  explicit ObjectTable(const detail::SceneResources& r) : res(r) {}
  const detail::SceneResources& res;
  std::map<std::string, JsonAt> specs;
  std::map<std::string, std::shared_ptr<const Object>> objects;
  std::map<std::string, Mapped> mapped;
  std::set<std::string> in_progress;

  std::shared_ptr<const Object> resolve(const std::string& name, const JsonAt& spec) {
    if (auto it = objects.find(name); it != objects.end()) return it->second;
    if (!spec.has("from")) return objects[name] = detail::make_object(spec, res);
    const JsonAt from = spec.at("from");
    const std::string source_name = from.string();
    auto it = specs.find(source_name);
    if (it == specs.end()) from.fail("no object named '" + source_name + "' in objects");
    if (!in_progress.insert(name).second) from.fail("objects are made from each other in a cycle");
    if (mapped.count(source_name) || (it->second.has("mapper")))
      from.fail("'" + source_name +
                "' is a mapper's particles; filters and mappers take a volume or a mesh");
    const auto src = resolve(source_name, it->second);
    in_progress.erase(name);
    if (spec.has("mapper")) {
      // A distinct shallow copy (arrays shared) so the nodes that use the
      // particles can be told from those that use the volume itself.
      auto stand_in = std::make_shared<const Object>(*src);
      mapped.emplace(name, Mapped{spec, src, stand_in});
      return objects[name] = stand_in;
    }
    if (!spec.has("filter"))
      spec.fail("an object made 'from' another needs a 'filter' or a 'mapper'");
    return objects[name] = detail::make_filtered(spec, *src, res);
  }
};

void replace_object(Node& n, const Object* old, const std::shared_ptr<const Object>& now) {
  if (n.object.get() == old) n.object = now;
  for (Node& c : n.children) replace_object(c, old, now);
}

void parse_camera(const JsonAt& j, Scene& scene, bool& fit, glm::vec3& fit_direction) {
  j.allow_only({"projection", "eye", "center", "up", "fov", "ortho_height", "fit"});
  Camera& c = scene.camera;
  if (auto v = j.find("projection"))
    c.projection = v->choice<Projection>(
        {{"perspective", Projection::Perspective}, {"orthographic", Projection::Orthographic}});
  if (auto v = j.find("fit")) {
    fit = true;
    fit_direction = v->vec<3>();
    if (!(glm::length(fit_direction) > 0.0f)) v->fail("fit direction must not be zero");
    if (j.has("eye") || j.has("center")) j.fail("give either fit or eye/center, not both");
  }
  if (auto v = j.find("eye")) c.eye = v->vec<3>();
  if (auto v = j.find("center")) c.center = v->vec<3>();
  if (auto v = j.find("up")) c.up = v->vec<3>();
  if (auto v = j.find("fov")) c.fov_y_degrees = float(v->number_in(1e-3, 179.9));
  if (auto v = j.find("ortho_height")) c.ortho_height = float(v->number_in(1e-9, 1e9));
}

}  // namespace

SceneFile parse_scene(const std::string& text, const std::string& base_dir,
                      const std::string& source) {
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    // Turn nlohmann's byte position into a line for the message.
    const std::size_t byte = std::min<std::size_t>(e.byte, text.size());
    const std::uint64_t line =
        1 + std::count(text.begin(), text.begin() + std::ptrdiff_t(byte), '\n');
    std::string what = e.what();
    if (auto p = what.find("syntax error"); p != std::string::npos) what = what.substr(p);
    throw Error(ErrorKind::Parse, "invalid JSON: " + what,
                ErrorLocation{.file = source, .line = line, .byte_offset = byte, .key = {}});
  }
  const JsonAt root(doc, "", source);
  root.allow_only({"size", "background", "seed", "passes", "mode", "tile_size", "camera", "lights",
                   "transfer_functions", "objects", "nodes"});
  SceneFile out;
  Scene& scene = out.scene;
  detail::SceneResources res;
  res.base_dir = base_dir;

  if (auto v = root.find("size")) {
    if (v->size() != 2) v->fail("expected [width, height]");
    const JsonAt w = (*v)[0], h = (*v)[1];
    scene.camera.width = int(w.integer_in(1, 32768));
    scene.camera.height = int(h.integer_in(1, 32768));
  }
  if (auto v = root.find("background")) {
    if (v->size() == 3)
      scene.background = glm::vec4(v->vec<3>(), 1.0f);
    else
      scene.background = v->vec<4>();
  }
  if (auto v = root.find("seed")) scene.seed = std::uint64_t(v->integer_in(0, (1LL << 53)));
  if (auto v = root.find("passes")) out.options.passes = std::uint32_t(v->integer_in(1, 1000000));
  if (auto v = root.find("mode"))
    out.options.mode = v->choice<RenderMode>({{"auto", RenderMode::Auto},
                                              {"stochastic", RenderMode::Stochastic},
                                              {"exact", RenderMode::Exact},
                                              {"hybrid", RenderMode::Hybrid}});
  if (auto v = root.find("tile_size")) out.options.tile_size = int(v->integer_in(1, 4096));
  if (auto v = root.find("lights"))
    for (std::size_t i = 0; i < v->size(); ++i)
      scene.lights.push_back(detail::parse_light((*v)[i]));
  if (auto v = root.find("transfer_functions")) {
    if (!v->is_object()) v->fail("expected an object of named transfer functions");
    for (auto it = v->value().begin(); it != v->value().end(); ++it)
      res.transfer_functions.emplace(
          it.key(),
          detail::parse_transfer_function(JsonAt(it.value(), v->path() + "." + it.key(), source)));
  }
  ObjectTable table(res);
  if (auto v = root.find("objects")) {
    if (!v->is_object()) v->fail("expected an object of named objects");
    for (auto it = v->value().begin(); it != v->value().end(); ++it)
      table.specs.emplace(it.key(), JsonAt(it.value(), v->path() + "." + it.key(), source));
    for (const auto& [name, spec] : table.specs) table.resolve(name, spec);
  }
  const JsonAt nodes = root.at("nodes");
  for (std::size_t i = 0; i < nodes.size(); ++i)
    scene.nodes.push_back(parse_node(nodes[i], table.objects, res));

  bool fit = !root.has("camera");
  glm::vec3 fit_direction(0.3f, 0.45f, 1.0f);
  if (auto v = root.find("camera")) parse_camera(*v, scene, fit, fit_direction);
  if (fit) {
    Camera c = Camera::look_at_bounds(scene.bounds(), fit_direction, scene.camera.width,
                                      scene.camera.height, scene.camera.fov_y_degrees);
    c.projection = scene.camera.projection;
    // A given up vector wins over the fitted default, unless it is parallel to
    // the view (validate() would reject that).
    if (root.has("camera") && root.at("camera").has("up") &&
        glm::length(glm::cross(c.center - c.eye, scene.camera.up)) > 0.0f)
      c.up = scene.camera.up;
    scene.camera = c;
  }
  // Mappers run last: particle density depends on the camera. Until now their
  // nodes held a stand-in (the source volume, same bounds, so the camera fits).
  std::uint32_t mapped_id = 0;
  for (const auto& [name, m] : table.mapped) {
    const auto particles = detail::make_mapped(m.spec, *m.source, res, scene.camera,
                                               out.options.passes, scene.seed, mapped_id++);
    for (Node& n : scene.nodes) replace_object(n, m.stand_in.get(), particles);
  }
  if (auto e = scene.validate())
    throw Error(
        ErrorKind::Parse, e->message(),
        ErrorLocation{.file = source, .line = {}, .byte_offset = {}, .key = e->where().key});
  return out;
}

SceneFile load_scene_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw Error(ErrorKind::Io, "cannot open scene file",
                ErrorLocation{.file = path, .line = {}, .byte_offset = {}, .key = {}});
  std::ostringstream s;
  s << in.rdbuf();
  const std::filesystem::path base = std::filesystem::path(path).parent_path();
  return parse_scene(s.str(), base.string(), path);
}

}  // namespace tsubu
