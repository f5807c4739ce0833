// The pieces a scene file is made of, each parsed from its JSON value. Internal.
#pragma once

#include <map>
#include <memory>
#include <string>

#include "scene/json_at.hpp"
#include "tsubu/object/object.hpp"
#include "tsubu/render/camera.hpp"
#include "tsubu/render/light.hpp"
#include "tsubu/render/renderer.hpp"
#include "tsubu/render/transfer_function.hpp"

namespace tsubu::detail {

// What renderers may refer to by name.
struct SceneResources {
  std::map<std::string, TransferFunction> transfer_functions;
  std::string base_dir;
};

TransferFunction parse_transfer_function(const JsonAt& j);
Shading parse_shading(const JsonAt& j);
Light parse_light(const JsonAt& j);
glm::mat4 parse_xform(const JsonAt& j);
// A TransferFunction given inline or by name from resources.
TransferFunction transfer_function_ref(const JsonAt& j, const SceneResources& r);

// [r, g, b] with components in [0, 1], as 8-bit colour.
glm::u8vec3 unit_color(const JsonAt& c);
// {"generate": ...} or {"file": ...}.
std::shared_ptr<const Object> make_object(const JsonAt& j, const SceneResources& r);
// {"from": name, "filter": "external_faces" | "tetrahedra", ...}: a filter's
// output from an object already made.
std::shared_ptr<const Object> make_filtered(const JsonAt& j, const Object& source,
                                            const SceneResources& r);
// {"from": name, "mapper": "uniform" | "metropolis" | "rejection" | "layered",
// "transfer_function": ..., ...}: particles from a volume, for this camera;
// `passes` particle sets unless "repetitions" says otherwise.
std::shared_ptr<const Object> make_mapped(const JsonAt& j, const Object& source,
                                          const SceneResources& r, const Camera& camera,
                                          std::uint32_t passes, std::uint64_t seed,
                                          std::uint32_t object);
// {"type": "StochasticPointRenderer", ...}.
std::shared_ptr<const Renderer> make_renderer(const JsonAt& j, const SceneResources& r);

}  // namespace tsubu::detail
