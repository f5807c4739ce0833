// A scene: nodes of (object, renderer, xform, children), one camera, lights and
// a background. A scene is a value: objects and renderers are shared, immutable
// while rendering, so two threads can render two scenes (or one) with no lock.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "tsubu/object/object.hpp"
#include "tsubu/render/camera.hpp"
#include "tsubu/render/light.hpp"
#include "tsubu/render/renderer.hpp"

namespace tsubu {

struct Node {
  std::string name;
  std::shared_ptr<const Object> object;      // may be null for a pure group node
  std::shared_ptr<const Renderer> renderer;  // null: the node draws nothing itself
  glm::mat4 xform{1.0f};                     // applied to this node and its children
  std::vector<Node> children;
};

struct Scene {
  std::vector<Node> nodes;
  Camera camera;
  std::vector<Light> lights;
  glm::vec4 background{0.0f, 0.0f, 0.0f, 1.0f};
  std::uint64_t seed = 0;

  // Adds a node for an object drawn by a renderer; returns it for xform/children.
  Node& add(std::shared_ptr<const Object> object, std::shared_ptr<const Renderer> renderer,
            std::string name = {});
  // The world-space bounds of every object in the scene.
  Bounds bounds() const;
  Validation validate() const;
};

template <class T>
std::shared_ptr<const Object> make_object(T object) {
  return std::make_shared<const Object>(std::move(object));
}

}  // namespace tsubu
