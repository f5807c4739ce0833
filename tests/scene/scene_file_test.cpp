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
            "StochasticPointRenderer)");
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
