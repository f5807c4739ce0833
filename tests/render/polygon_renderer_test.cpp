// PolygonRenderer: opaque shading, bindings and the hard geometric cases.
#include "tsubu/render/polygon_renderer.hpp"

#include <gtest/gtest.h>

#include "render/surface_test_scenes.hpp"
#include "support/image_compare.hpp"
#include "support/test_scenes.hpp"

namespace tsubu {
namespace {

using test::add_quad;
using test::pixel;

Scene quad_scene(PolygonObject o, PolygonRenderer::Params p, int n = 16) {
  Scene s;
  s.camera = test::ortho_down(n);
  s.lights = {test::headlight()};
  s.background = {0, 0, 0, 1};
  s.add(make_object(std::move(o)), std::make_shared<PolygonRenderer>(p));
  return s;
}

TEST(PolygonRenderer, LambertQuadMatchesShade) {
  PolygonObject o;
  add_quad(o, -0.5f, -0.5f, 0.5f, 0.5f, 0.0f);
  o.color = {200, 100, 50};
  const Image img = render(quad_scene(o, {})).image;
  const glm::vec3 c = glm::vec3(200, 100, 50) / 255.0f;
  Shading s;
  s.model = ShadingModel::Lambert;
  const Light l = test::headlight();
  const glm::vec3 want = shade(s, c, {0, 0, 1}, {0, 0, 0}, {0, 0, -1}, &l, 1);
  const glm::vec4 got = pixel(img, 8, 8);
  EXPECT_NEAR(got.r, want.r, 1e-6f);
  EXPECT_NEAR(got.g, want.g, 1e-6f);
  EXPECT_NEAR(got.b, want.b, 1e-6f);
  EXPECT_EQ(got.a, 1.0f);
  EXPECT_EQ(pixel(img, 1, 1), glm::vec4(0, 0, 0, 1));  // outside the quad: background
}

TEST(PolygonRenderer, ShadingModelsDiffer) {
  PolygonObject sphere = test::uv_sphere(16, 32, 0.9f);
  std::vector<std::vector<std::uint8_t>> images;
  for (ShadingModel m :
       {ShadingModel::None, ShadingModel::Lambert, ShadingModel::Phong, ShadingModel::BlinnPhong}) {
    PolygonRenderer::Params p;
    p.shading.model = m;
    p.shading.specular = 0.6f;
    Scene s = quad_scene(sphere, p, 48);
    Light l;
    l.direction = glm::normalize(glm::vec3(-1, -1, -2));
    s.lights = {l};
    images.push_back(test::render_bytes(s, {}));
  }
  for (std::size_t i = 0; i < images.size(); ++i)
    for (std::size_t j = i + 1; j < images.size(); ++j)
      EXPECT_NE(images[i], images[j]) << i << " vs " << j;
}

TEST(PolygonRenderer, VertexNormalsAreSmootherThanFaceNormals) {
  PolygonObject smooth = test::uv_sphere(8, 16, 0.9f);
  PolygonObject faceted = smooth;
  faceted.normal_binding = NormalBinding::None;
  const Image a = render(quad_scene(smooth, {}, 64)).image;
  const Image b = render(quad_scene(faceted, {}, 64)).image;
  // Neighbouring pixels along a row jump at facet borders with face normals.
  auto roughness = [](const Image& img) {
    double sum = 0;
    for (int x = 20; x < 44; ++x) sum += std::abs(pixel(img, x + 1, 32).r - pixel(img, x, 32).r);
    return sum;
  };
  EXPECT_NE(test::render_bytes(quad_scene(smooth, {}, 64), {}),
            test::render_bytes(quad_scene(faceted, {}, 64), {}));
  EXPECT_GE(roughness(b), roughness(a));
}

TEST(PolygonRenderer, TwoSidedLightingLightsTheBack) {
  PolygonObject o;
  add_quad(o, -0.5f, -0.5f, 0.5f, 0.5f, 0.0f);
  std::swap(o.triangles[0].y, o.triangles[0].z);  // both faces now point away (-z)
  std::swap(o.triangles[1].y, o.triangles[1].z);
  PolygonRenderer::Params p;
  const float two = pixel(render(quad_scene(o, p)).image, 8, 8).r;
  p.shading.two_sided = false;
  const float one = pixel(render(quad_scene(o, p)).image, 8, 8).r;
  EXPECT_NEAR(two, 1.0f, 1e-6f);  // ambient 0.3 + diffuse 0.7 of white
  EXPECT_NEAR(one, 0.3f, 1e-6f);  // ambient only
}

TEST(PolygonRenderer, PerFaceAndPerVertexColour) {
  PolygonObject o;
  add_quad(o, -1, -1, 1, 1, 0);
  o.color_binding = ColorBinding::Primitive;
  o.colors = Array<glm::u8vec3>{{255, 0, 0}, {0, 255, 0}};
  PolygonRenderer::Params p;
  p.shading.model = ShadingModel::None;
  const Image faces = render(quad_scene(o, p)).image;
  EXPECT_EQ(pixel(faces, 12, 12), glm::vec4(1, 0, 0, 1));  // below the diagonal: triangle 0
  EXPECT_EQ(pixel(faces, 3, 3), glm::vec4(0, 1, 0, 1));    // above: triangle 1
  o.color_binding = ColorBinding::Vertex;
  o.colors = Array<glm::u8vec3>{{0, 0, 0}, {255, 0, 0}, {255, 255, 0}, {0, 255, 0}};
  const Image verts = render(quad_scene(o, p)).image;
  // Vertex colours interpolate: red grows with x, green with y (up).
  const glm::vec4 c = pixel(verts, 12, 4);  // x = 0.5625, y = 0.4375
  EXPECT_NEAR(c.r, 0.5f * (1 + 0.5625f), 1e-5f);
  EXPECT_NEAR(c.g, 0.5f * (1 + 0.4375f), 1e-5f);
}

TEST(PolygonRenderer, CoplanarTrianglesGiveTheSameImageEveryRun) {
  // Two overlapping quads in one plane, red then blue: the tie is decided by
  // primitive id, not by Embree's traversal order.
  PolygonObject o;
  add_quad(o, -0.8f, -0.8f, 0.4f, 0.4f, 0.0f);
  add_quad(o, -0.4f, -0.4f, 0.8f, 0.8f, 0.0f);
  o.color_binding = ColorBinding::Primitive;
  o.colors = Array<glm::u8vec3>{{255, 0, 0}, {255, 0, 0}, {0, 0, 255}, {0, 0, 255}};
  PolygonRenderer::Params p;
  p.shading.model = ShadingModel::None;
  const Scene s = quad_scene(o, p, 40);
  RenderOptions opt;
  opt.threading.threads = 1;
  const auto first = test::render_bytes(s, opt);
  for (int threads : {1, 2})
    for (int tile : {5, 16, 64}) {
      opt.threading.threads = threads;
      opt.tile_size = tile;
      EXPECT_EQ(test::render_bytes(s, opt), first) << threads << " threads, tile " << tile;
    }
  // In the overlap the lower primitive id (red) wins.
  const Image img = render(s, opt).image;
  EXPECT_EQ(pixel(img, 20, 20), glm::vec4(1, 0, 0, 1));
}

TEST(PolygonRenderer, DegenerateTrianglesDrawNothing) {
  PolygonObject clean;
  add_quad(clean, -0.5f, -0.5f, 0.5f, 0.5f, 0.0f);
  PolygonObject dirty = clean.clone();
  dirty.positions.vector().push_back({0.9f, 0.9f, 0.5f});
  dirty.positions.vector().push_back({-0.9f, 0.9f, 0.5f});
  const auto n = std::uint32_t(dirty.positions.size());
  dirty.triangles.vector().push_back({0, 0, 0});              // a point
  dirty.triangles.vector().push_back({n - 2, n - 1, n - 2});  // a segment
  dirty.triangles.vector().push_back({0, 1, 0});              // a repeated vertex
  // Degenerate triangles have no normal: even with face normals computed, no NaN.
  const Image a = render(quad_scene(clean, {}, 32)).image;
  const Image b = render(quad_scene(dirty, {}, 32)).image;
  EXPECT_EQ(a.to_rgba8(), b.to_rgba8());
  for (const glm::vec4& c : b.color) EXPECT_TRUE(std::isfinite(c.r + c.g + c.b + c.a));
}

TEST(PolygonRenderer, TrianglesFarFromTheOrigin) {
  auto covered = [](glm::vec3 offset) {
    PolygonObject o;
    add_quad(o, -0.5f, -0.5f, 0.5f, 0.5f, 0.0f);
    o.xform = glm::translate(glm::mat4(1.0f), offset);
    Scene s;
    s.camera = test::ortho_down(32);
    s.camera.eye += offset;
    s.camera.center += offset;
    s.add(make_object(o), std::make_shared<PolygonRenderer>());
    const Image img = render(s).image;
    int n = 0;
    for (const glm::vec4& c : img.color) n += c.r > 0.0f;
    return n;
  };
  const int at_origin = covered({0, 0, 0});
  EXPECT_EQ(at_origin, 16 * 16);
  EXPECT_EQ(covered({1e4f, -2e4f, 3e4f}), at_origin);
}

TEST(PolygonRenderer, CameraInsideAClosedMesh) {
  Scene s;
  s.camera.eye = {0.1f, 0.2f, 0.05f};
  s.camera.center = {1, 0.3f, 0.2f};
  s.camera.up = {0, 0, 1};
  s.camera.fov_y_degrees = 120.0f;
  s.camera.width = s.camera.height = 32;
  s.lights = {test::headlight()};
  s.add(make_object(test::cube()), std::make_shared<PolygonRenderer>());
  const Image img = render(s).image;
  for (const glm::vec4& c : img.color) {
    EXPECT_EQ(c.a, 1.0f);
    EXPECT_GT(c.r, 0.0f);  // a wall everywhere, lit from inside by two-sided lighting
  }
}

TEST(PolygonRenderer, RejectsWhatItCannotDraw) {
  Scene s;
  s.camera = test::ortho_down(8);
  s.add(make_object(PointObject{}), std::make_shared<PolygonRenderer>());
  EXPECT_THROW(render(s), Error);
  PolygonRenderer::Params p;
  p.edge_factor = -1.0f;
  PolygonObject o;
  add_quad(o, 0, 0, 1, 1, 0);
  EXPECT_THROW(render(quad_scene(o, p)), Error);
}

TEST(PolygonRenderer, SeveralScenesAtOnceShareOneRenderer) {
  auto renderer = std::make_shared<PolygonRenderer>();
  auto object = make_object(test::uv_sphere(16, 32, 0.9f));
  Scene s;
  s.camera = test::ortho_down(48);
  s.lights = {test::headlight()};
  s.add(object, renderer);
  const auto want = test::render_bytes(s, {});
  std::vector<std::thread> threads;
  std::vector<std::vector<std::uint8_t>> got(4);
  for (int i = 0; i < 4; ++i)
    threads.emplace_back([&, i] {
      RenderOptions o;
      o.threading.threads = 1;
      got[i] = test::render_bytes(s, o);
    });
  for (auto& t : threads) t.join();
  for (const auto& g : got) EXPECT_EQ(g, want);
}

// The opaque golden: a smooth sphere with vertex colours and Phong highlights
// beside a flat-shaded cube with face colours, in perspective.
TEST(Golden, PolygonOpaqueShaded) {
  PolygonObject sphere = test::uv_sphere(24, 48, 0.8f);
  sphere.xform = glm::translate(glm::mat4(1.0f), {-0.9f, 0, 0});
  PolygonObject box = test::cube();
  box.color_binding = ColorBinding::Primitive;
  for (int f = 0; f < 12; ++f)
    box.colors.vector().push_back(
        glm::u8vec3(80 + 30 * (f / 2), 200 - 25 * (f / 2), 90 + 20 * (f % 2)));
  box.xform = glm::translate(glm::mat4(1.0f), {1.0f, 0, 0}) *
              glm::rotate(glm::mat4(1.0f), 0.6f, glm::vec3(1, 1, 0)) *
              glm::scale(glm::mat4(1.0f), glm::vec3(0.55f));
  PolygonRenderer::Params p;
  p.shading.model = ShadingModel::Phong;
  p.shading.specular = 0.5f;
  Scene s;
  s.add(make_object(sphere), std::make_shared<PolygonRenderer>(p));
  s.add(make_object(box), std::make_shared<PolygonRenderer>(p));
  s.camera = Camera::look_at_bounds(s.bounds(), {1.0f, -1.6f, 0.9f}, 128, 96);
  s.camera.up = {0, 0, 1};
  Light l;
  l.direction = glm::normalize(glm::vec3(-0.4f, 1.0f, -1.2f));
  s.lights = {l};
  s.background = {0.1f, 0.1f, 0.15f, 1};
  EXPECT_TRUE(test::matches_golden(render(s).image, "polygon_opaque_shaded"));
}

}  // namespace
}  // namespace tsubu
