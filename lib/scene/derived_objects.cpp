// Objects a scene file makes from other objects: a filter's output
// ({"from": name, "filter": ...}) or a mapper's particles ({"from": name,
// "mapper": ...}, which need the scene's camera).
#include <algorithm>

#include "scene/scene_parts.hpp"
#include "tsubu/filter/external_faces.hpp"
#include "tsubu/filter/structured_to_tetrahedra.hpp"
#include "tsubu/mapper/cell_by_cell_sampling.hpp"

namespace tsubu::detail {

namespace {

const UnstructuredVolumeObject& unstructured_source(const JsonAt& j, const Object& source) {
  const auto* v = std::get_if<UnstructuredVolumeObject>(&source);
  if (!v)
    j.at("from").fail("this filter takes an unstructured volume, and '" + j.at("from").string() +
                      "' is a " + std::string(type_name(source)));
  return *v;
}

// The default step of particle generation is the distance the transfer
// function's opacity refers to in the ray casters: one grid spacing (the
// finest), or for cells the bounds' longest side over 255 (the tetrahedra
// renderers' default opacity unit). Then particles and ray casting of the
// same volume and transfer function converge to the same image.
float default_step(const Object& source) {
  if (const auto* g = std::get_if<StructuredVolumeObject>(&source)) {
    const Bounds b = g->bounds();
    const glm::vec3 n = glm::max(glm::vec3(g->dims) - 1.0f, glm::vec3(1.0f));
    const glm::vec3 s = (b.max - b.min) / n;
    return std::max(1e-6f, std::min({s.x, s.y, s.z}));
  }
  const Bounds b = bounds_of(source);
  const glm::vec3 e = b.max - b.min;
  return std::max(1e-6f, std::max({e.x, e.y, e.z}) / 255.0f);
}

}  // namespace

std::shared_ptr<const Object> make_filtered(const JsonAt& j, const Object& source,
                                            const SceneResources& r) {
  const std::string kind = j.at("filter").string();
  if (kind == "external_faces") {
    j.allow_only({"from", "filter", "opacity", "color", "transfer_function"});
    ExternalFacesOptions o;
    if (auto v = j.find("opacity")) o.opacity = float(v->number_in(0, 1));
    if (auto v = j.find("color")) o.color = unit_color(*v);
    if (auto v = j.find("transfer_function")) o.transfer_function = transfer_function_ref(*v, r);
    return std::make_shared<const Object>(external_faces(unstructured_source(j, source), o));
  }
  if (kind == "tetrahedra") {
    j.allow_only({"from", "filter", "split"});
    const auto* g = std::get_if<StructuredVolumeObject>(&source);
    if (!g) j.at("from").fail("the tetrahedra filter takes a structured volume");
    TetrahedraSplit split = TetrahedraSplit::Five;
    if (auto v = j.find("split"))
      split = v->choice<TetrahedraSplit>(
          {{"five", TetrahedraSplit::Five}, {"six", TetrahedraSplit::Six}});
    return std::make_shared<const Object>(structured_to_tetrahedra(*g, split));
  }
  j.at("filter").fail("unknown filter '" + kind +
                      "' (expected one of: external_faces, tetrahedra)");
}

std::shared_ptr<const Object> make_mapped(const JsonAt& j, const Object& source,
                                          const SceneResources& r, const Camera& camera,
                                          std::uint32_t passes, std::uint64_t seed,
                                          std::uint32_t object) {
  j.allow_only({"from", "mapper", "transfer_function", "repetitions", "step", "subpixel_level",
                "shading", "seed", "max_particles"});
  const ParticleSampler sampler =
      j.at("mapper").choice<ParticleSampler>({{"uniform", ParticleSampler::Uniform},
                                              {"metropolis", ParticleSampler::Metropolis},
                                              {"rejection", ParticleSampler::Rejection},
                                              {"layered", ParticleSampler::Layered}});
  ParticleSamplingParams p;
  p.repetitions = passes;  // one particle set per pass, unless told otherwise
  p.seed = seed;
  p.object = object;
  p.step = default_step(source);
  if (auto v = j.find("repetitions")) p.repetitions = std::uint32_t(v->integer_in(1, 4096));
  if (auto v = j.find("step")) p.step = float(v->number_in(1e-9, 1e9));
  if (auto v = j.find("subpixel_level")) p.subpixel_level = float(v->number_in(1, 64));
  if (auto v = j.find("shading")) p.shading = v->boolean();
  if (auto v = j.find("seed")) p.seed = std::uint64_t(v->integer_in(0, 1LL << 53));
  if (auto v = j.find("max_particles"))
    p.max_particles = std::uint64_t(v->integer_in(1, 1LL << 40));
  const TransferFunction tf = transfer_function_ref(j.at("transfer_function"), r);
  try {
    if (const auto* g = std::get_if<StructuredVolumeObject>(&source))
      return std::make_shared<const Object>(cell_by_cell_sampling(sampler, *g, tf, camera, p));
    if (const auto* u = std::get_if<UnstructuredVolumeObject>(&source))
      return std::make_shared<const Object>(cell_by_cell_sampling(sampler, *u, tf, camera, p));
  } catch (const Error& e) {
    j.fail(e.message());  // e.g. the layered sampler on a grid, or too many particles
  }
  j.at("from").fail("a mapper takes a volume, and '" + j.at("from").string() + "' is a " +
                    std::string(type_name(source)));
}

}  // namespace tsubu::detail
