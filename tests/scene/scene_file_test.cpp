#include "tsubu/scene/scene_file.hpp"

#include <gtest/gtest.h>

namespace tsubu {
namespace {

const char* kMinimal = R"({
  "size": [64, 48], "seed": 5, "passes": 9,
  "objects": {"p": {"points": [[0, 0, 0], [1, 0, 0]], "color": [1, 0, 0]}},
  "nodes": [{"object": "p", "renderer": {"type": "StochasticPointRenderer", "opacity": 0.5}},
            {"object": "p", "xform": {"translate": [0, 1, 0]},
             "renderer": {"type": "StochasticPointRenderer"}}]
})";

// The error message a scene text gives, or "" when it parses.
std::string error_of(const std::string& text) {
  try {
    parse_scene(text, ".", "test.json");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(SceneFile, ParsesAMinimalScene) {
  const SceneFile f = parse_scene(kMinimal, ".", "test.json");
  EXPECT_EQ(f.scene.camera.width, 64);
  EXPECT_EQ(f.scene.camera.height, 48);
  EXPECT_EQ(f.scene.seed, 5u);
  EXPECT_EQ(f.options.passes, 9u);
  ASSERT_EQ(f.scene.nodes.size(), 2u);
  // Both nodes share one object: no copy.
  EXPECT_EQ(f.scene.nodes[0].object.get(), f.scene.nodes[1].object.get());
  EXPECT_EQ(f.scene.nodes[1].xform[3], glm::vec4(0, 1, 0, 1));
  const RenderResult r = render(f.scene, f.options);
  EXPECT_EQ(r.stats.passes, 9u);
}

TEST(SceneFile, ErrorsNameTheKeyPath) {
  EXPECT_EQ(error_of(R"({"nodes": [{"object": "missing"}]})"),
            "test.json: nodes[0].object: no object named 'missing' in objects");
  EXPECT_EQ(error_of(R"({"objects": {"p": {"points": [[0,0,0]]}}, "nodes": [{"object": "p",
      "renderer": {"type": "StochasticPointRenderer", "opacity": 2}}]})"),
            "test.json: nodes[0].renderer.opacity: expected a number in [0, 1], got 2");
  EXPECT_EQ(error_of(R"({"objects": {"p": {"points": [[0,0,0]]}}, "nodes": [{"object": "p",
      "renderer": {"type": "StochasticPointRenderer", "opactiy": 0.5}}]})"),
            "test.json: nodes[0].renderer.opactiy: unknown key (expected one of: type, point_size, "
            "opacity, shading)");
  EXPECT_EQ(error_of(R"({"objects": {"p": {"points": [[0,0,0]]}}, "nodes": [{"object": "p",
      "renderer": {"type": "NoSuchRenderer"}}]})"),
            "test.json: nodes[0].renderer.type: unknown renderer 'NoSuchRenderer' (expected one of: "
            "StochasticPointRenderer, ParticleBasedRenderer, RayCastingRenderer, "
            "StochasticUniformGridRenderer, TetrahedraRenderer, StochasticTetrahedraRenderer, "
            "PolygonRenderer, StochasticPolygonRenderer, LineRenderer, StochasticLineRenderer)");
  EXPECT_EQ(error_of(R"({"size": [0, 10], "nodes": []})"),
            "test.json: size[0]: expected an integer in [1, 32768], got 0");
  EXPECT_EQ(error_of(R"({"objects": {"p": {"points": [[0,0]]}}, "nodes": []})"),
            "test.json: objects.p.points[0]: expected an array of 3 numbers");
  EXPECT_EQ(error_of(R"({})"), "test.json: missing required key 'nodes'");
}

TEST(SceneFile, JsonSyntaxErrorsNameTheLine) {
  const std::string e = error_of("{\n  \"nodes\": [\n    {,}\n  ]\n}");
  EXPECT_EQ(e.rfind("test.json:3: byte ", 0), 0u) << e;
  EXPECT_NE(e.find("invalid JSON: syntax error"), std::string::npos) << e;
}

TEST(SceneFile, MissingFileIsAnIoError) {
  try {
    load_scene_file("/nonexistent/scene.json");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::Io);
    EXPECT_STREQ(e.what(), "/nonexistent/scene.json: cannot open scene file");
  }
}

TEST(SceneFile, ExampleScenesLoad) {
  const SceneFile f = load_scene_file(std::string(TSUBU_DOCS_DIR) + "/examples/points.json");
  EXPECT_EQ(f.scene.nodes.size(), 2u);
  EXPECT_FALSE(f.scene.validate().has_value());
}

}  // namespace
}  // namespace tsubu

namespace tsubu {
namespace {

// Every renderer type a scene file can name parses and renders on a small object.
TEST(SceneFile, EveryRendererTypeRenders) {
  const char* objects = R"("objects": {
      "grid": {"generate": "marschner_lobb", "n": 8},
      "tets": {"generate": "marschner_lobb_tetrahedra", "n": 4},
      "pts": {"points": [[0, 0, 0], [0.5, 0.5, 0]]}})";
  const std::pair<const char*, const char*> cases[] = {
      {"grid", R"({"type": "RayCastingRenderer", "step": 0.5, "transfer_function": {"preset": "viridis"}})"},
      {"grid", R"({"type": "StochasticUniformGridRenderer", "termination": 0.9})"},
      {"tets", R"({"type": "TetrahedraRenderer", "early_termination": 0.9})"},
      {"tets", R"({"type": "StochasticTetrahedraRenderer", "morton_order": true})"},
      {"pts", R"({"type": "StochasticPointRenderer", "point_size": 3})"},
      {"pts", R"({"type": "ParticleBasedRenderer", "subpixel_level": 2})"},
  };
  for (const auto& [object, renderer] : cases) {
    const std::string text = std::string("{\"size\": [24, 24], ") + objects +
                             ", \"nodes\": [{\"object\": \"" + object + "\", \"renderer\": " +
                             renderer + "}]}";
    SceneFile f = parse_scene(text, ".", "test.json");
    f.options.passes = 2;
    EXPECT_NO_THROW(render(f.scene, f.options)) << renderer;
  }
}

TEST(SceneFile, SurfaceAndLineRenderersParse) {
  for (const char* r : {R"({"type": "PolygonRenderer", "edge_factor": 2})",
                        R"({"type": "StochasticPolygonRenderer", "depth_offset": 0.1})",
                        R"({"type": "LineRenderer", "style": "round"})",
                        R"({"type": "StochasticLineRenderer", "reuse_layers": false})"}) {
    const std::string text = std::string(R"({"objects": {"p": {"points": [[0,0,0]]}},
        "nodes": [{"object": "p", "renderer": )") + r + "}]}";
    EXPECT_NO_THROW(parse_scene(text, ".", "test.json")) << r;
  }
  EXPECT_EQ(error_of(R"({"objects": {"p": {"points": [[0,0,0]]}}, "nodes": [{"object": "p",
      "renderer": {"type": "LineRenderer", "style": "dotted"}}]})"),
            "test.json: nodes[0].renderer.style: unknown value 'dotted' (expected one of: flat, round)");
}

TEST(SceneFile, DataFilesComeThroughTheImporters) {
  const std::string dir = std::string(TSUBU_TEST_DATA_DIR) + "/io";
  const SceneFile f = parse_scene(R"({"objects": {"m": {"file": "t5_coarse.vtk"}},
      "nodes": [{"object": "m", "renderer": {"type": "TetrahedraRenderer"}}]})",
                                  dir, "test.json");
  EXPECT_EQ(type_name(*f.scene.nodes[0].object), "UnstructuredVolumeObject");
  // The importer's error names the data file; the scene's key path is not lost.
  const std::string e = error_of(R"({"objects": {"m": {"file": "/nonexistent/x.vtk"}}, "nodes": []})");
  EXPECT_NE(e.find("/nonexistent/x.vtk"), std::string::npos) << e;
  EXPECT_EQ(error_of(R"({"objects": {"m": {"file": "x.vtk", "format": "gif"}}, "nodes": []})")
                .rfind("test.json: objects.m.format: unknown format 'gif'", 0),
            0u);
}

}  // namespace
}  // namespace tsubu
