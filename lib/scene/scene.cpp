#include "tsubu/scene/scene.hpp"

namespace tsubu {

Node& Scene::add(std::shared_ptr<const Object> object, std::shared_ptr<const Renderer> renderer,
                 std::string name) {
  Node n;
  n.name = std::move(name);
  n.object = std::move(object);
  n.renderer = std::move(renderer);
  nodes.push_back(std::move(n));
  return nodes.back();
}

namespace {
void extend_bounds(const Node& node, const glm::mat4& parent, Bounds& out) {
  const glm::mat4 m = parent * node.xform;
  if (node.object) out.extend(bounds_of(*node.object).transformed(m));
  for (const Node& c : node.children) extend_bounds(c, m, out);
}

Validation validate_node(const Node& node, const std::string& path) {
  if (node.object) {
    if (auto e = validate(*node.object))
      return Error(e->kind(), e->message(),
                   ErrorLocation{.file = {}, .line = {}, .byte_offset = {}, .key = path});
  } else if (node.renderer) {
    return Error(ErrorKind::InvalidObject, "a node with a renderer needs an object",
                 ErrorLocation{.file = {}, .line = {}, .byte_offset = {}, .key = path});
  }
  for (std::size_t i = 0; i < node.children.size(); ++i)
    if (auto e = validate_node(node.children[i], path + ".children[" + std::to_string(i) + "]"))
      return e;
  return std::nullopt;
}
}  // namespace

Bounds Scene::bounds() const {
  Bounds b;
  for (const Node& n : nodes) extend_bounds(n, glm::mat4(1.0f), b);
  return b;
}

Validation Scene::validate() const {
  if (auto e = camera.validate()) return e;
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const std::string path = "nodes[" + std::to_string(i) + "]" +
                             (nodes[i].name.empty() ? "" : "(" + nodes[i].name + ")");
    if (auto e = validate_node(nodes[i], path)) return e;
  }
  return std::nullopt;
}

}  // namespace tsubu
