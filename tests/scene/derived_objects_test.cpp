// Objects made from other objects in scene files: filters and mappers.
#include <gtest/gtest.h>

#include "tsubu/scene/scene_file.hpp"

namespace tsubu {
namespace {

std::string scene_with(const std::string& objects, const std::string& nodes) {
  return R"({"size": [48, 48], "seed": 2, "passes": 4,
    "transfer_functions": {"band": {"preset": "rainbow",
                                    "opacities": [[0, 0], [0.4, 0], [0.5, 0.5], [0.6, 0]]}},
    "objects": {)" +
         objects + R"(}, "nodes": [)" + nodes + "]}";
}

std::string error_of(const std::string& text) {
  try {
    parse_scene(text, ".", "test.json");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

// Keys in alphabetical order would make "a_faces" before "z_mesh": the table
// resolves a source first whatever the order.
const std::string kObjects = R"(
  "a_faces": {"from": "z_mesh", "filter": "external_faces", "opacity": 0.2},
  "a_particles": {"from": "grid", "mapper": "metropolis", "transfer_function": "band"},
  "grid": {"generate": "marschner_lobb", "n": 12},
  "z_mesh": {"generate": "marschner_lobb_tetrahedra", "n": 6})";

TEST(SceneFileDerived, FiltersAndMappersMakeTheirObjects) {
  const SceneFile f = parse_scene(scene_with(kObjects, R"(
        {"object": "a_faces", "renderer": {"type": "StochasticPolygonRenderer"}},
        {"object": "a_particles", "renderer": {"type": "ParticleBasedRenderer"}},
        {"object": "grid", "renderer": {"type": "StochasticUniformGridRenderer",
                                        "transfer_function": "band"}})"),
                                  ".", "test.json");
  ASSERT_EQ(f.scene.nodes.size(), 3u);
  const auto* faces = std::get_if<PolygonObject>(f.scene.nodes[0].object.get());
  ASSERT_NE(faces, nullptr);
  EXPECT_EQ(faces->triangle_count(), 6u * 5 * 5 * 2) << "the 6^3-node box's boundary";
  EXPECT_FLOAT_EQ(faces->opacity, 0.2f);
  const auto* points = std::get_if<PointObject>(f.scene.nodes[1].object.get());
  ASSERT_NE(points, nullptr) << "the mapper's particles replace the stand-in";
  EXPECT_GT(points->positions.size(), 0u);
  EXPECT_EQ(points->set_count(), 4u) << "one particle set per pass by default";
  // The volume node still draws the volume itself.
  EXPECT_NE(std::get_if<StructuredVolumeObject>(f.scene.nodes[2].object.get()), nullptr);
  const RenderResult r = render(f.scene, f.options);
  EXPECT_EQ(r.stats.passes, 4u);
}

TEST(SceneFileDerived, ParticlesDependOnTheCameraAndRepetitions) {
  auto count = [](const std::string& size, const std::string& reps) {
    std::string text = scene_with(
        R"("grid": {"generate": "marschner_lobb", "n": 12},
           "p": {"from": "grid", "mapper": "uniform", "transfer_function": "band")" +
            reps + "}",
        R"({"object": "p", "renderer": {"type": "ParticleBasedRenderer"}})");
    text.replace(text.find("[48, 48]"), 8, size);
    const SceneFile f = parse_scene(text, ".", "t.json");
    const auto& p = std::get<PointObject>(*f.scene.nodes[0].object);
    return std::make_pair(p.positions.size(), p.set_count());
  };
  const auto small = count("[48, 48]", "");
  const auto large = count("[96, 96]", "");
  // Density follows 1/l^2 (l the pixel length): four times the pixels, about
  // four times the particles.
  EXPECT_GT(double(large.first), 3.0 * double(small.first));
  EXPECT_EQ(count("[48, 48]", R"(, "repetitions": 2)").second, 2u);
}

TEST(SceneFileDerived, ErrorsNameTheKeyPath) {
  const std::string tets = R"("m": {"generate": "marschner_lobb_tetrahedra", "n": 4}, )";
  const std::string node = R"({"object": "x", "renderer": {"type": "StochasticPolygonRenderer"}})";
  EXPECT_NE(
      error_of(scene_with(tets + R"("x": {"from": "nope", "filter": "external_faces"})", node))
          .find("objects.x.from: no object named 'nope'"),
      std::string::npos);
  EXPECT_NE(error_of(scene_with(tets + R"("x": {"from": "m", "filter": "blur"})", node))
                .find("objects.x.filter: unknown filter 'blur'"),
            std::string::npos);
  EXPECT_NE(error_of(scene_with(tets + R"("x": {"from": "m"})", node))
                .find("needs a 'filter' or a 'mapper'"),
            std::string::npos);
  EXPECT_NE(error_of(scene_with(R"("x": {"from": "y", "filter": "external_faces"},
                                  "y": {"from": "x", "filter": "external_faces"})",
                                node))
                .find("cycle"),
            std::string::npos);
  EXPECT_NE(error_of(scene_with(R"("g": {"generate": "marschner_lobb", "n": 4},
                                  "x": {"from": "g", "filter": "external_faces"})",
                                node))
                .find("objects.x.from: this filter takes an unstructured volume"),
            std::string::npos);
  EXPECT_NE(
      error_of(
          scene_with(tets + R"("p": {"from": "m", "mapper": "uniform", "transfer_function": "band"},
                                  "x": {"from": "p", "filter": "external_faces"})",
                     node))
          .find("is a mapper's particles"),
      std::string::npos);
  EXPECT_NE(error_of(scene_with(R"("g": {"generate": "marschner_lobb", "n": 4},
                                  "x": {"from": "g", "mapper": "layered", "transfer_function": "band"})",
                                node))
                .find("objects.x"),
            std::string::npos);
  EXPECT_NE(error_of(scene_with(tets + R"("x": {"from": "m", "mapper": "metropolis"})", node))
                .find("objects.x: missing required key 'transfer_function'"),
            std::string::npos);
}

}  // namespace
}  // namespace tsubu
