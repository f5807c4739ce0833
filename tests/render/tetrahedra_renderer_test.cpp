// TetrahedraRenderer (exact) and StochasticTetrahedraRenderer: against
// analytic integrals, against each other (convergence as 1/sqrt(n)),
// determinism, golden images, bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>

#include "render/pre_integration.hpp"
#include "support/image_compare.hpp"
#include "support/test_scenes.hpp"
#include "tet_test_meshes.hpp"
#include "tet_test_scenes.hpp"
#include "tsubu/filter/analytic_volumes.hpp"
#include "tsubu/render/stochastic_tetrahedra_renderer.hpp"
#include "tsubu/render/tetrahedra_renderer.hpp"

namespace tsubu {
namespace {

using test::exact;
using test::linear_extinction_tf;
using test::volume_scene;

// Clips a double-precision ray to a tetrahedron's four half-spaces.
bool clip_to_tet(const glm::dvec3& o, const glm::dvec3& d, const glm::dvec3 v[4], double& t0,
                 double& t1) {
  t0 = 0.0, t1 = INFINITY;
  const int faces[4][4] = {{1, 2, 3, 0}, {0, 2, 3, 1}, {0, 1, 3, 2}, {0, 1, 2, 3}};
  for (const auto& f : faces) {
    glm::dvec3 n = glm::cross(v[f[1]] - v[f[0]], v[f[2]] - v[f[0]]);
    if (glm::dot(n, v[f[3]] - v[f[0]]) < 0.0) n = -n;               // inward
    const double a = glm::dot(n, d), b = glm::dot(n, v[f[0]] - o);  // need n.(o + t d - v0) >= 0
    if (a == 0.0) {
      if (b > 0.0) return false;
      continue;
    }
    const double t = b / a;
    if (a > 0.0)
      t0 = std::max(t0, t);
    else
      t1 = std::min(t1, t);
  }
  return t1 > t0;
}

TEST(TetrahedraRenderer, ExactMatchesAnalyticIntegralThroughSingleTetrahedron) {
  UnstructuredVolumeObject v;
  const glm::vec3 p[4] = {{0, 0, 0}, {1, 0, 0.1f}, {0.2f, 1, 0}, {0.3f, 0.3f, 1}};
  v.positions = Array<glm::vec3>(std::vector<glm::vec3>(p, p + 4));
  v.connectivity = Array<std::uint32_t>({0, 1, 2, 3});
  const glm::dvec3 a(0.3, 0.4, 0.2);
  const double b = 0.1;
  Array<float> vals(4);
  for (int i = 0; i < 4; ++i) vals[std::size_t(i)] = float(glm::dot(a, glm::dvec3(p[i])) + b);
  v.values = vals;
  const float k = 0.2f, unit = 0.1f;
  const Scene s = volume_scene(v, exact(linear_extinction_tf(k), unit), 48);
  const Image img = render(s).image;
  const CameraFrame cam(s.camera);
  glm::dvec3 V[4];
  for (int i = 0; i < 4; ++i) V[i] = glm::dvec3(p[i]);
  double worst = 0.0;
  int inside = 0;
  for (int y = 0; y < 48; ++y)
    for (int x = 0; x < 48; ++x) {
      const Ray r = cam.ray(float(x) + 0.5f, float(y) + 0.5f);
      const glm::dvec3 o(r.origin), d(r.direction);
      double t0, t1, expected = 0.0;
      if (clip_to_tet(o, d, V, t0, t1)) {
        // tau = k u / unit, u linear along the chord: optical depth = L k mean(u) / unit.
        const double u0 = glm::dot(a, o + t0 * d) + b, u1 = glm::dot(a, o + t1 * d) + b;
        expected = 1.0 - std::exp(-(t1 - t0) * k * 0.5 * (u0 + u1) / unit);
        ++inside;
      }
      const glm::vec4 c = img.color[std::size_t(y) * 48 + std::size_t(x)];
      worst = std::max(worst, std::abs(double(c.a) - expected));
      EXPECT_NEAR(c.r, c.a, 1e-5);  // white emission: premultiplied colour = alpha
    }
  EXPECT_GT(inside, 300);
  // Pixels at the silhouette are within 1e-4 of the chord in t.
  EXPECT_LT(worst, 2e-4);
}

TEST(TetrahedraRenderer, ExactMatchesAnalyticIntegralThroughCubeOfTetrahedra) {
  const glm::vec3 a(0.3f, 0.2f, 0.1f);
  const float b = 0.2f, k = 0.3f, unit = 0.2f;
  const Scene s = volume_scene(test::cube_of_tets(6, TetrahedraSplit::Five, a, b),
                               exact(linear_extinction_tf(k), unit), 48);
  const Image img = render(s).image;
  const CameraFrame cam(s.camera);
  double worst = 0.0;
  for (int y = 0; y < 48; ++y)
    for (int x = 0; x < 48; ++x) {
      const Ray r = cam.ray(float(x) + 0.5f, float(y) + 0.5f);
      float t0, t1;
      double expected = 0.0;
      if (clip_ray_to_box(r, Bounds{glm::vec3(0.0f), glm::vec3(1.0f)}, t0, t1)) {
        const double u0 = glm::dot(glm::dvec3(a), glm::dvec3(r.origin + t0 * r.direction)) + b;
        const double u1 = glm::dot(glm::dvec3(a), glm::dvec3(r.origin + t1 * r.direction)) + b;
        expected = 1.0 - std::exp(-(double(t1) - t0) * k * 0.5 * (u0 + u1) / unit);
      }
      worst = std::max(
          worst, std::abs(double(img.color[std::size_t(y) * 48 + std::size_t(x)].a) - expected));
    }
  EXPECT_LT(worst, 2e-4);
}

// Emission-absorption along a chord by fine quadrature: the reference for the colour.
glm::dvec4 quadrature(const TransferFunction& tf, double unit, double L, double u0, double u1) {
  const int n = 2000;
  glm::dvec3 c(0.0);
  double tr = 1.0;
  for (int i = 0; i < n; ++i) {
    const double u = u0 + (u1 - u0) * (i + 0.5) / n;
    const glm::vec4 s = tf.sample_normalized(float(u));
    const double tau = -std::log(1.0 - std::min(double(s.a), 1.0 - 1e-6)) / unit;
    const double al = 1.0 - std::exp(-tau * L / n);
    c += tr * al * glm::dvec3(glm::vec3(s));
    tr *= 1.0 - al;
  }
  return {c, 1.0 - tr};
}

TEST(TetrahedraRenderer, ExactColourMatchesQuadratureWithinTheTableError) {
  const glm::vec3 a(0.4f, 0.3f, 0.2f);
  const float b = 0.05f, unit = 0.05f;
  const TransferFunction tf = linear_extinction_tf(0.15f, false);
  const Scene s =
      volume_scene(test::cube_of_tets(6, TetrahedraSplit::Five, a, b), exact(tf, unit), 32);
  const Image img = render(s).image;
  const CameraFrame cam(s.camera);
  double worst = 0.0;
  const auto m = detail::prepare_tet_mesh(test::cube_of_tets(6, TetrahedraSplit::Five, a, b));
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 32; ++x) {
      const Ray r = cam.ray(float(x) + 0.5f, float(y) + 0.5f);
      float t0, t1;
      if (!clip_ray_to_box(r, Bounds{glm::vec3(0.0f), glm::vec3(1.0f)}, t0, t1)) continue;
      // The exact renderer composites per cell; the quadrature runs per cell too (same chord).
      glm::dvec3 c(0.0);
      double al = 0.0;
      for (const auto& seg : test::walk_ray(*m, r.origin, r.direction).segments) {
        const glm::dvec4 q = quadrature(tf, unit, double(seg.t1) - seg.t0, seg.v0, seg.v1);
        c += (1.0 - al) * glm::dvec3(q);
        al += (1.0 - al) * q.a;
      }
      const glm::vec4 got = img.color[std::size_t(y) * 32 + std::size_t(x)];
      worst =
          std::max({worst, std::abs(got.r - c.r), std::abs(got.g - c.g), std::abs(got.b - c.b)});
      EXPECT_NEAR(got.a, al, 2e-4);
    }
  std::printf("TetrahedraRenderer colour vs quadrature: worst %.2f/255\n", worst * 255.0);
  // The colour's error comes from tabulating it at one reference length
  // (docs/unstructured_volumes.md); measured about 1/255 here.
  EXPECT_LT(worst, 2.0 / 255.0);
}

Scene convergence_scene(std::shared_ptr<const Renderer> r) {
  return volume_scene(test::cube_of_tets(6, TetrahedraSplit::Five, {0.5f, 0.3f, 0.2f}, 0.0f),
                      std::move(r), 32);
}

// For both ways of drawing the passes: one walk per pass (per-segment
// acceptance) and one walk per pixel shared by all passes.
TEST(TetrahedraRenderer, StochasticMeanConvergesToExactAsInverseSqrtPasses) {
  TransferFunction tf = linear_extinction_tf(0.6f, false);
  const float unit = 0.3f;
  const Image ref = render(convergence_scene(exact(tf, unit))).image;
  for (const bool share : {false, true}) {
    StochasticTetrahedraRenderer::Params p;
    p.transfer_function = tf;
    p.opacity_unit_distance = unit;
    p.share_walk = share;
    Scene s = convergence_scene(std::make_shared<StochasticTetrahedraRenderer>(p));
    std::vector<double> lx, ly;
    for (std::uint32_t n : {4u, 16u, 64u, 256u}) {
      double se = 0.0;
      // Average the error over independent seeds so the slope is not one sample's luck.
      for (std::uint64_t seed = 1; seed <= 3; ++seed) {
        s.seed = seed;
        RenderOptions o;
        o.mode = RenderMode::Stochastic;  // the renderers' own passes, not exact fusion
        o.passes = n;
        const Image img = render(s, o).image;
        for (std::size_t i = 0; i < img.color.size(); ++i) {
          const glm::vec4 e = img.color[i] - ref.color[i];
          se += double(glm::dot(e, e));
        }
      }
      lx.push_back(std::log(double(n)));
      ly.push_back(0.5 * std::log(se / 3.0));
    }
    // Least-squares slope of log RMS error against log passes.
    const double mx = (lx[0] + lx[1] + lx[2] + lx[3]) / 4, my = (ly[0] + ly[1] + ly[2] + ly[3]) / 4;
    double sxy = 0.0, sxx = 0.0;
    for (int i = 0; i < 4; ++i)
      sxy += (lx[std::size_t(i)] - mx) * (ly[std::size_t(i)] - my),
          sxx += (lx[std::size_t(i)] - mx) * (lx[std::size_t(i)] - mx);
    const double slope = sxy / sxx;
    RecordProperty(share ? "slope_shared_walk" : "slope", std::to_string(slope));
    std::printf(
        "StochasticTetrahedraRenderer convergence (%s): log-log slope %.3f, RMS at 256 %.5f\n",
        share ? "shared walk" : "walk per pass", slope, std::exp(ly[3]) / 32.0);
    EXPECT_NEAR(slope, -0.5, 0.08) << "log-log slope, share_walk " << share;
  }
}

TEST(TetrahedraRenderer, DeterministicAcrossThreadsAndTiles) {
  TransferFunction tf = linear_extinction_tf(0.6f, false);
  StochasticTetrahedraRenderer::Params p;
  p.transfer_function = tf;
  for (int kind = 0; kind < 3; ++kind) {
    p.share_walk = kind == 2;
    std::shared_ptr<const Renderer> r = kind == 0
                                            ? std::shared_ptr<const Renderer>(exact(tf, 0.0f))
                                            : std::make_shared<StochasticTetrahedraRenderer>(p);
    const Scene s = volume_scene(test::cube_of_tets(6), r, 40);
    RenderOptions a, b;
    a.mode = RenderMode::Stochastic;  // the renderers' own passes, not exact fusion
    b.mode = RenderMode::Stochastic;  // the renderers' own passes, not exact fusion
    a.passes = b.passes = 8;
    a.threading.threads = 1, a.tile_size = 16;
    b.threading.threads = 2, b.tile_size = 7;
    EXPECT_EQ(test::render_bytes(s, a), test::render_bytes(s, b))
        << (kind == 0   ? "exact"
            : kind == 1 ? "stochastic"
                        : "stochastic, shared walk");
  }
}

TEST(TetrahedraRenderer, CameraInsideMeshMatchesAnalytic) {
  const float k = 0.3f, unit = 0.5f;
  const glm::vec3 a(0.3f, 0.2f, 0.1f);
  Scene s = volume_scene(test::cube_of_tets(5, TetrahedraSplit::Five, a, 0.2f),
                         exact(linear_extinction_tf(k), unit), 32);
  // Eye exactly on interior faces, edges and a node of the mesh.
  for (const glm::vec3 eye :
       {glm::vec3(0.4f, 0.6f, 0.3f), glm::vec3(0.5f, 0.6f, 0.4f), glm::vec3(0.5f)}) {
    s.camera.eye = eye;
    s.camera.center = eye + glm::vec3(0.3f, -0.2f, 1.0f);
    s.camera.fov_y_degrees = 90.0f;
    const Image img = render(s).image;
    const CameraFrame cam(s.camera);
    double worst = 0.0;
    for (int y = 0; y < 32; ++y)
      for (int x = 0; x < 32; ++x) {
        const Ray r = cam.ray(float(x) + 0.5f, float(y) + 0.5f);
        float t0, t1;
        ASSERT_TRUE(clip_ray_to_box(r, Bounds{glm::vec3(0.0f), glm::vec3(1.0f)}, t0, t1));
        const double u0 = glm::dot(glm::dvec3(a), glm::dvec3(eye)) + 0.2;
        const double u1 = glm::dot(glm::dvec3(a), glm::dvec3(r.origin + t1 * r.direction)) + 0.2;
        const double expected = 1.0 - std::exp(-double(t1) * k * 0.5 * (u0 + u1) / unit);
        worst = std::max(
            worst, std::abs(double(img.color[std::size_t(y) * 32 + std::size_t(x)].a) - expected));
      }
    EXPECT_LT(worst, 2e-4) << eye.x << " " << eye.y << " " << eye.z;
  }
}

// An orthographic camera whose view plane cuts the mesh: rays start on the
// plane, some inside the mesh (walked from behind the mesh and cut at the
// plane), some outside. Exact: against the analytic integral from the plane;
// stochastic (shared walk and walk per pass): its mean over 256 passes is close.
TEST(TetrahedraRenderer, OrthographicCameraInsideMeshMatchesAnalytic) {
  const float k = 0.6f, unit = 0.5f;
  const glm::vec3 a(0.3f, 0.2f, 0.1f);
  const auto mesh = test::cube_of_tets(5, TetrahedraSplit::Five, a, 0.2f);
  const glm::vec3 eye(0.5f, 0.4f, 0.45f);
  auto place = [&](Scene& s) {
    s.camera.projection = Projection::Orthographic;
    s.camera.ortho_height = 1.6f;
    s.camera.eye = eye;
    s.camera.center = eye + glm::vec3(0.3f, -0.2f, 1.0f);
  };
  Scene s = volume_scene(mesh, exact(linear_extinction_tf(k), unit), 32);
  place(s);
  const Image img = render(s).image;
  const CameraFrame cam(s.camera);
  std::vector<double> expected(32 * 32, 0.0);
  double worst = 0.0;
  int inside = 0;
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 32; ++x) {
      const Ray r = cam.ray(float(x) + 0.5f, float(y) + 0.5f);
      float t0, t1;
      const std::size_t i = std::size_t(y) * 32 + std::size_t(x);
      if (clip_ray_to_box(r, Bounds{glm::vec3(0.0f), glm::vec3(1.0f)}, t0, t1)) {
        inside += t0 == 0.0f;
        const double uo = glm::dot(glm::dvec3(a), glm::dvec3(r.origin)) + 0.2,
                     ad = glm::dot(glm::dvec3(a), glm::dvec3(r.direction));
        const double depth =
            k / unit * (uo * (t1 - t0) + 0.5 * ad * (double(t1) * t1 - double(t0) * t0));
        expected[i] = -std::expm1(-depth);
      }
      worst = std::max(worst, std::abs(double(img.color[i].a) - expected[i]));
    }
  std::printf(
      "orthographic inside the mesh: %d of 1024 rays start inside, worst |alpha error| %.2e\n",
      inside, worst);
  EXPECT_GT(inside, 100) << "rays starting inside the mesh";
  EXPECT_LT(worst, 2e-4);
  for (const bool share : {true, false}) {
    StochasticTetrahedraRenderer::Params p;
    p.transfer_function = linear_extinction_tf(k);
    p.opacity_unit_distance = unit;
    p.share_walk = share;
    Scene st = volume_scene(mesh, std::make_shared<StochasticTetrahedraRenderer>(p), 32);
    place(st);
    RenderOptions o;
    o.mode = RenderMode::Stochastic;  // the renderers' own passes, not exact fusion
    o.passes = 256;
    const Image mean = render(st, o).image;
    double se = 0.0;
    for (std::size_t i = 0; i < mean.color.size(); ++i)
      se += std::pow(double(mean.color[i].a) - expected[i], 2);
    // Binomial noise of 256 passes: at most 0.5 / 16 = 0.031 per pixel.
    EXPECT_LT(std::sqrt(se / double(mean.color.size())), 0.04) << "share_walk " << share;
  }
}

TEST(TetrahedraRenderer, SmallMeshFarFromOriginLooksTheSame) {
  // Cells of 1e-3 placed at 1e6 by the node's xform: rays are taken to
  // object space in double, so the image matches the mesh at the origin.
  const float h = 1e-3f;
  // Centred on its object-space origin, values in [0, 1].
  auto v = test::cube_of_tets(9, TetrahedraSplit::Five, glm::vec3(1.0f / (24 * h)), 0.5f,
                              glm::vec3(-4 * h), 8 * h);
  TransferFunction tf = linear_extinction_tf(0.5f, false);
  Scene near = volume_scene(v, exact(tf, 2 * h), 48);
  Scene far = near;
  const glm::vec3 offset(1e6f);
  far.nodes[0].xform = glm::translate(glm::mat4(1.0f), offset);
  // 1e6 + 0.0625 k is exact in float: keep the eye representable.
  const glm::vec3 c(0.0f), e(0.0625f, -0.0625f, 0.0625f);
  near.camera.center = c, near.camera.eye = e;
  far.camera.center = c + offset, far.camera.eye = e + offset;
  near.camera.fov_y_degrees = far.camera.fov_y_degrees = 8.0f;
  const Image a = render(near).image, b = render(far).image;
  EXPECT_TRUE(test::compare_images(b, a).matches) << test::compare_images(b, a).summary();
  double sum = 0.0;
  for (const auto& c4 : a.color) sum += c4.a;
  EXPECT_GT(sum, 100.0);  // the mesh is in view
}

TEST(TetrahedraRenderer, CellValuesAndBadInput) {
  auto v = test::cube_of_tets(4);
  v.values = ValueArray();
  Array<float> cv(v.cell_count());
  for (std::size_t c = 0; c < cv.size(); ++c) cv[c] = float(c % 7) / 6.0f;
  v.cell_values = cv;
  const Image img =
      render(volume_scene(v, exact(linear_extinction_tf(0.5f, false), 0.0f), 24)).image;
  double sum = 0.0;
  for (const auto& c : img.color) sum += c.a;
  EXPECT_GT(sum, 10.0);
  const auto r = exact(TransferFunction(), 0.0f);
  CameraFrame cam(Camera{});
  FrameContext fc;
  fc.camera = &cam;
  EXPECT_THROW(r->prepare(Object(PointObject{}), fc), Error);
  UnstructuredVolumeObject empty_values = test::cube_of_tets(3);
  empty_values.values = ValueArray();
  EXPECT_THROW(r->prepare(Object(empty_values), fc), Error);
  TetrahedraRenderer::Params bad;
  bad.opacity_unit_distance = -1.0f;
  EXPECT_THROW(TetrahedraRenderer(bad).prepare(Object(test::cube_of_tets(3)), fc), Error);
}

UnstructuredVolumeObject ml_mesh(unsigned n) {
  return structured_to_tetrahedra(marschner_lobb(n));
}

TransferFunction ml_tf() {
  // The VTK peers' transfer function (bench/peers/vtk_common.py).
  TransferFunction tf(
      {{0.0f, {0.0f, 0.0f, 0.6f}}, {0.5f, {0.1f, 0.9f, 0.2f}}, {1.0f, {1.0f, 0.1f, 0.0f}}},
      {{0.0f, 0.0f}, {0.4f, 0.0f}, {0.5f, 0.08f}, {0.6f, 0.0f}, {0.8f, 0.0f}, {1.0f, 0.5f}});
  return tf;
}

TEST(GoldenTetrahedra, ExactMarschnerLobb) {
  TetrahedraRenderer::Params p;
  p.transfer_function = ml_tf();
  Scene s = volume_scene(ml_mesh(24), std::make_shared<TetrahedraRenderer>(p), 128);
  s.camera.up = {0, 0, 1};
  s.background = {0.1f, 0.1f, 0.15f, 1.0f};
  EXPECT_TRUE(test::matches_golden(render(s).image, "tetrahedra_exact_ml24_128"));
}

#if defined(__x86_64__)
// The exact frame's segments composited with glibc's expf inline (FmaExp,
// where the CPU takes glibc's FMA form) and with std::exp: the same bytes.
TEST(TetrahedraRenderer, InlineExpGivesTheSameImage) {
  if (!detail::fma_exp()) GTEST_SKIP() << "the CPU has no FMA and AVX2";
  TetrahedraRenderer::Params p;
  p.transfer_function = ml_tf();
  p.opacity_unit_distance = 0.02f;  // opaque enough for early termination
  Scene s = volume_scene(ml_mesh(24), std::make_shared<TetrahedraRenderer>(p), 128);
  RenderOptions o;
  o.mode = RenderMode::Stochastic;  // the renderer's own tiles, not the fused compositor's rays
  o.passes = 1;
  const Image inline_exp = render(s, o).image;
  detail::set_fma_exp(false);
  const Image std_exp = render(s, o).image;
  detail::set_fma_exp(true);
  ASSERT_EQ(inline_exp.color.size(), std_exp.color.size());
  std::size_t differ = 0, lit = 0;
  for (std::size_t i = 0; i < std_exp.color.size(); ++i) {
    differ += std::memcmp(&inline_exp.color[i], &std_exp.color[i], sizeof(glm::vec4)) != 0;
    lit += std_exp.color[i].a > 0.0f;
  }
  EXPECT_EQ(differ, 0u);
  EXPECT_GT(lit, 5000u);
}
#endif

Scene ml_stochastic_scene(bool share_walk) {
  StochasticTetrahedraRenderer::Params p;
  p.transfer_function = ml_tf();
  p.share_walk = share_walk;
  Scene s = volume_scene(ml_mesh(24), std::make_shared<StochasticTetrahedraRenderer>(p), 128);
  s.camera.up = {0, 0, 1};
  s.background = {0.1f, 0.1f, 0.15f, 1.0f};
  s.seed = 3;
  return s;
}

// Every pass walks its rays alone (per-segment acceptance keyed by cell).
TEST(GoldenTetrahedra, StochasticMarschnerLobb) {
  RenderOptions o;
  o.mode = RenderMode::Stochastic;  // the renderers' own passes, not exact fusion
  o.passes = 64;
  EXPECT_TRUE(test::matches_golden(render(ml_stochastic_scene(false), o).image,
                                   "tetrahedra_stochastic_ml24_128"));
}

// The default: one walk per pixel for all 64 passes (keyed by order
// statistic): the same picture, other noise.
TEST(GoldenTetrahedra, StochasticSharedWalkMarschnerLobb) {
  RenderOptions o;
  o.mode = RenderMode::Stochastic;  // the renderers' own passes, not exact fusion
  o.passes = 64;
  EXPECT_TRUE(test::matches_golden(render(ml_stochastic_scene(true), o).image,
                                   "tetrahedra_stochastic_shared_ml24_128"));
}

}  // namespace
}  // namespace tsubu
