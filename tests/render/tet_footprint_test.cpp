// The mesh's footprint on the screen (render/tet_footprint.hpp): the
// renderers skip the pixels and tiles outside it, so no pixel whose ray meets
// the mesh may lie outside it. Checked against the renderers' own per-pixel
// walk (and Embree's entry query) for perspective and orthographic cameras,
// rays through boundary faces' edges and corners, grazing rays, the camera
// inside the mesh or beside it, a model transform and a non-convex mesh.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <utility>

#include "render/tet_footprint.hpp"
#include "render/tet_pass_fragments.hpp"
#include "render/tet_volume_frame.hpp"
#include "tet_test_meshes.hpp"

namespace tsubu {
namespace {

struct FootprintCounts {
  int meets = 0;       // pixels whose ray meets the mesh
  int silhouette = 0;  // ... next to one whose ray does not
  int dropped = 0;     // ... that the footprint leaves out (must be 0)
  int rejected = 0;    // pixels whose ray misses the mesh, left out
  bool everywhere = false;
};

// Every pixel of `camera`'s image: does its ray meet the mesh (a segment of
// the renderers' walk, or an entry Embree finds anywhere on its line), and
// does the footprint keep it, alone and in each tile of three sizes?
FootprintCounts check_footprint(const UnstructuredVolumeObject& volume, const Camera& camera,
                                const glm::mat4& model = glm::mat4(1.0f)) {
  const CameraFrame cam(camera);
  FrameContext fc;
  fc.camera = &cam;
  fc.model = model;
  TetrahedraParams params;
  detail::TetVolumeCache cache;
  const detail::TetVolumeFrame f =
      detail::make_tet_volume_frame(Object(volume), fc, params, cache, "test");
  const detail::TetMeshFootprint footprint(*f.mesh, f.inv_model, f.cam);
  const int w = cam.width, h = cam.height;
  std::vector<char> meets(std::size_t(w) * std::size_t(h), 0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      Ray world;
      glm::vec3 o, d;
      f.pixel_ray(x, y, world, o, d);
      bool met = false;
      f.walk_pixel(o, d, INFINITY, [&](const detail::TetSegment&) { return !(met = true); });
      detail::TetRayStart r;
      float back = 0.0f;
      f.ray_start(o, d, INFINITY, r, back);
      std::uint32_t b;
      float t;
      met = met || f.mesh->next_entry(r.o - 4.0f * f.mesh->bounds.diagonal() * r.d, r.d, 0.0f,
                                      INFINITY, detail::kNoNeighbor, b, t);
      meets[std::size_t(y) * std::size_t(w) + std::size_t(x)] = met;
    }
  FootprintCounts c;
  c.everywhere = footprint.everywhere();
  auto at = [&](int x, int y) {
    return x >= 0 && y >= 0 && x < w && y < h &&
           meets[std::size_t(y) * std::size_t(w) + std::size_t(x)];
  };
  using Cover = detail::TetMeshFootprint::Cover;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      if (!at(x, y)) {
        c.rejected += !footprint.may_meet(x, y);
        continue;
      }
      ++c.meets;
      c.silhouette += !at(x - 1, y) || !at(x + 1, y) || !at(x, y - 1) || !at(x, y + 1);
      bool kept = footprint.may_meet(x, y) && footprint.cover(x, y, x + 1, y + 1) != Cover::None;
      for (const glm::ivec2 tile : {glm::ivec2(16, 16), glm::ivec2(5, 3), glm::ivec2(7, 11)}) {
        const int x0 = x / tile.x * tile.x, y0 = y / tile.y * tile.y;
        kept = kept && footprint.cover(x0, y0, std::min(x0 + tile.x, w),
                                       std::min(y0 + tile.y, h)) != Cover::None;
      }
      c.dropped += !kept;
    }
  return c;
}

TEST(TetFootprint, PerspectiveViewsKeepEveryPixelThatMeetsTheMesh) {
  const auto cube = test::cube_of_tets(4);
  for (std::uint64_t i = 0; i < 6; ++i) {
    SCOPED_TRACE(i);
    // A tight frame (the bounds' corners near the image's edges) in a wide image.
    Camera camera = Camera::look_at_bounds(Bounds{glm::vec3(0.0f), glm::vec3(1.0f)},
                                           test::random_direction(i), 61, 47, 25.0f);
    const FootprintCounts c = check_footprint(cube, camera);
    EXPECT_FALSE(c.everywhere);
    EXPECT_GT(c.meets, 500);
    EXPECT_GT(c.silhouette, 60);
    EXPECT_GT(c.rejected, 200);
    EXPECT_EQ(c.dropped, 0);
  }
}

// Pixel centres exactly on the cube's faces' planes, edges and corners
// (x and y multiples of 1/32 in float): rays along the side faces, through
// the silhouette's edges and corners; then a view tilted by a hair (rays that
// graze the faces), and one whose rays start inside the bounds.
TEST(TetFootprint, OrthographicRaysThroughEdgesAndCornersAreKept) {
  const auto cube = test::cube_of_tets(5);
  struct View {
    glm::vec3 eye, center;
  };
  const View views[] = {
      {{15.5f / 32.0f, 15.5f / 32.0f, 3.0f}, {15.5f / 32.0f, 15.5f / 32.0f, 0.0f}},
      {{15.5f / 32.0f, 15.5f / 32.0f, 3.0f}, {15.5f / 32.0f, 15.5f / 32.0f + 1e-4f, 0.0f}},
      {{0.5f, 3.0f, 15.5f / 32.0f}, {0.5f, 0.0f, 15.5f / 32.0f + 3e-5f}},
      {{0.4f, 0.45f, 0.5f}, {0.5f, 0.4f, -1.0f}},
  };
  for (const View& v : views) {
    SCOPED_TRACE(v.center.y);
    Camera camera;
    camera.projection = Projection::Orthographic;
    camera.eye = v.eye, camera.center = v.center;
    camera.up = {0.0f, 0.0f, 1.0f};
    if (std::abs(v.eye.z - v.center.z) > 1.0f) camera.up = {0.0f, 1.0f, 0.0f};
    camera.ortho_height = 2.0f;
    camera.width = 64, camera.height = 64;
    const FootprintCounts c = check_footprint(cube, camera);
    EXPECT_FALSE(c.everywhere);
    EXPECT_GT(c.meets, 900);
    EXPECT_GT(c.rejected, 1500);
    EXPECT_EQ(c.dropped, 0);
  }
}

// The eye inside the mesh, and beside it with the bounds reaching behind the
// eye's plane: the projection is no polygon, every pixel is kept.
TEST(TetFootprint, CameraInsideOrBesideTheMeshKeepsEveryPixel) {
  const auto cube = test::cube_of_tets(4);
  for (const glm::vec3 eye : {glm::vec3(0.5f, 0.4f, 0.6f), glm::vec3(0.5f, 0.5f, 1.05f)}) {
    Camera camera;
    camera.eye = eye;
    camera.center = eye + glm::vec3(0.3f, 0.2f, -0.05f);
    camera.up = {0.0f, 0.0f, 1.0f};
    camera.fov_y_degrees = 70.0f;
    camera.width = 40, camera.height = 30;
    const FootprintCounts c = check_footprint(cube, camera);
    EXPECT_TRUE(c.everywhere);
    EXPECT_GT(c.meets, 300);
    EXPECT_EQ(c.dropped, 0);
  }
}

// Two cubes with a gap between them (rays that leave the mesh and enter it
// again, rays through the gap that miss it), under a rotation, a non-uniform
// scale and a translation, in perspective and orthographic views.
TEST(TetFootprint, NonConvexMeshUnderAModelTransformIsKept) {
  auto two = test::cube_of_tets(4);
  const auto other = test::cube_of_tets(4, TetrahedraSplit::Five, {1, 2, 3}, 0.5f,
                                        glm::vec3(1.6f, 0.2f, 0.0f), 1.0f);
  const std::uint32_t n0 = std::uint32_t(two.positions.size());
  std::vector<glm::vec3> p(two.positions.begin(), two.positions.end());
  p.insert(p.end(), other.positions.begin(), other.positions.end());
  std::vector<std::uint32_t> conn(two.connectivity.begin(), two.connectivity.end());
  for (std::uint32_t i : other.connectivity) conn.push_back(i + n0);
  std::vector<float> values;
  for (const ValueArray* v : {&std::as_const(two.values), &other.values})
    for (std::size_t i = 0; i < v->size(); ++i) values.push_back(float(v->at(i)));
  two.positions = Array<glm::vec3>(p);
  two.connectivity = Array<std::uint32_t>(conn);
  two.values = Array<float>(values);
  ASSERT_FALSE(detail::prepare_tet_mesh(two)->convex);
  const glm::mat4 model =
      glm::translate(glm::mat4(1.0f), glm::vec3(3.0f, -2.0f, 1.0f)) *
      glm::rotate(glm::mat4(1.0f), 0.7f, glm::normalize(glm::vec3(1.0f, 2.0f, 0.5f))) *
      glm::scale(glm::mat4(1.0f), glm::vec3(1.0f, 2.5f, 0.6f));
  const Bounds world = Bounds{glm::vec3(0.0f), glm::vec3(2.6f, 1.2f, 1.0f)}.transformed(model);
  for (std::uint64_t i = 0; i < 4; ++i) {
    SCOPED_TRACE(i);
    Camera camera = Camera::look_at_bounds(world, test::random_direction(100 + i), 56, 56);
    if (i % 2 == 1) {
      camera.projection = Projection::Orthographic;
      camera.ortho_height = world.diagonal();
    }
    const FootprintCounts c = check_footprint(two, camera, model);
    EXPECT_FALSE(c.everywhere);
    EXPECT_GT(c.meets, 300);
    EXPECT_GT(c.silhouette, 40);
    EXPECT_EQ(c.dropped, 0);
  }
}

// The shared walk of several passes (gather_pass_fragments) skips the pixels
// outside the footprint: they get no fragment in any pass, as their walk
// gives, even in arrays reused from another frame: the same bytes as a walk
// of every pixel.
TEST(TetFootprint, SharedWalkGivesTheFragmentsOfEveryPixelsWalk) {
  const auto cube = test::cube_of_tets(4);
  detail::TetVolumeCache cache;
  TetrahedraParams params;
  const std::uint32_t passes = 5;
  detail::TetPassFragments reused;
  for (std::uint64_t i = 0; i < 4; ++i) {
    SCOPED_TRACE(i);
    const CameraFrame cam(Camera::look_at_bounds(Bounds{glm::vec3(0.0f), glm::vec3(1.0f)},
                                                 test::random_direction(20 + i), 53, 41, 25.0f));
    FrameContext fc;
    fc.camera = &cam;
    const detail::TetVolumeFrame f =
        detail::make_tet_volume_frame(Object(cube), fc, params, cache, "test");
    const detail::TetMeshFootprint footprint(*f.mesh, f.inv_model, f.cam);
    ASSERT_FALSE(footprint.everywhere());
    const auto every = detail::gather_pass_fragments(f, detail::TetMeshFootprint(), 7, 1, passes,
                                                     true, Threading{2});
    // Arrays of the previous camera's frame (and the first time new ones).
    reused = detail::gather_pass_fragments(f, footprint, 7, 1, passes, true, Threading{2},
                                           std::move(reused));
    const std::size_t n = every.pixels * passes;
    ASSERT_EQ(reused.pixels * passes, n);
    std::size_t none = 0, differ = 0;
    for (std::size_t k = 0; k < n; ++k) {
      none += std::isinf(every.fragments[k].t);
      differ += std::memcmp(&every.fragments[k], &reused.fragments[k],
                            sizeof(detail::TetFragment)) != 0 ||
                (std::isfinite(every.fragments[k].t) && every.cells[k] != reused.cells[k]);
    }
    EXPECT_GT(none, n / 4);
    EXPECT_LT(none, n);
    EXPECT_EQ(differ, 0u);
  }
}

}  // namespace
}  // namespace tsubu
