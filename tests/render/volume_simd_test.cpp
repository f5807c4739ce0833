// The SIMD march (lib/render/volume_simd_march.hpp) gives the scalar march's
// bytes: each case renders with the SIMD path forced off and on and compares
// colour and depth exactly. Skipped on a CPU without AVX2 (the scalar path is
// then the only one, and the goldens check it).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "render/volume_simd.hpp"
#include "render/volume_simd_march.hpp"
#include "render/volume_test_util.hpp"
#include "tsubu/filter/analytic_volumes.hpp"

namespace tsubu {
namespace {

using test::make_volume;

// Restores the default (SIMD on where available) when a test ends.
struct SimdDefault {
  ~SimdDefault() { detail::set_volume_simd(true); }
};

TransferFunction peer_tf() {
  return TransferFunction(
      {{0.0f, {0.0f, 0.0f, 0.6f}}, {0.5f, {0.1f, 0.9f, 0.2f}}, {1.0f, {1.0f, 0.1f, 0.0f}}},
      {{0.0f, 0.0f}, {0.4f, 0.0f}, {0.5f, 0.3f}, {0.6f, 0.0f}, {0.8f, 0.0f}, {1.0f, 0.9f}});
}

VolumeRenderParams params(float step, bool shaded, bool skip = true, float term = 0.99f) {
  VolumeRenderParams p;
  p.transfer_function = peer_tf();
  p.step_voxels = step;
  p.empty_space_skipping = skip;
  p.macro_cell_voxels = 4;
  p.termination_alpha = term;
  if (shaded) {
    p.shading.model = ShadingModel::BlinnPhong;
    p.shading.specular = 0.4f;
  }
  return p;
}

// Shaded cases run with both gradients (VolumeGradient).
constexpr VolumeGradient kGradients[] = {VolumeGradient::SampleDifferences,
                                         VolumeGradient::NodeDifferences};
VolumeRenderParams with_gradient(VolumeRenderParams p, VolumeGradient g) {
  p.gradient = g;
  return p;
}

Scene scene_of(const StructuredVolumeObject& v, const VolumeRenderParams& p, const Camera& cam,
               const glm::mat4& xform = glm::mat4(1.0f)) {
  Scene s = test::volume_scene(v, std::make_shared<RayCastingRenderer>(p), cam);
  s.nodes.back().xform = xform;
  Light head;
  head.direction = glm::normalize(cam.center - cam.eye);
  Light point;
  point.type = LightType::Point;
  point.position = cam.eye + glm::vec3(3, 1, 2);
  s.lights = {head, point};
  return s;
}

Camera oblique(const Bounds& box, int px) {
  Camera c = Camera::look_at_bounds(box, {1.0f, -1.6f, 0.9f}, px, px, 30.0f);
  c.up = {0, 0, 1};
  return c;
}

// Renders `s` scalar and SIMD; expects the same bytes and a visible image.
void expect_same_bytes(const Scene& s, int threads = 1, int tile = 16) {
  if (!detail::volume_simd_available()) GTEST_SKIP() << "no AVX2: the scalar march only";
  SimdDefault restore;
  detail::set_volume_simd(false);
  ASSERT_FALSE(detail::volume_simd_enabled());
  const Image a = test::render_once(s, 1, threads, tile).image;
  detail::set_volume_simd(true);
  ASSERT_TRUE(detail::volume_simd_enabled());
  const Image b = test::render_once(s, 1, threads, tile).image;
  ASSERT_EQ(a.color.size(), b.color.size());
  double sum = 0.0;
  std::size_t diff = 0;
  for (std::size_t i = 0; i < a.color.size(); ++i) {
    sum += a.color[i].a;
    if (std::memcmp(&a.color[i], &b.color[i], sizeof(glm::vec4)) != 0 ||
        std::memcmp(&a.depth[i], &b.depth[i], sizeof(float)) != 0)
      ++diff;
  }
  EXPECT_EQ(diff, 0u) << "pixels differing between the scalar and the SIMD march";
  EXPECT_GT(sum, 0.0) << "nothing drawn: the comparison would prove nothing";
}

bool same_bits(float a, float b) {
  return std::memcmp(&a, &b, sizeof(float)) == 0;
}
bool same_bits(const glm::vec3& a, const glm::vec3& b) {
  return same_bits(a.x, b.x) && same_bits(a.y, b.y) && same_bits(a.z, b.z);
}

struct StartCounts {
  int lanes = 0, scalar = 0, misses = 0;
};

// The lanes' ray set-up (simd_start_rays) against the scalar one
// (start_volume_ray, RayMarch::begin) for every pixel of the camera's image,
// 8 pixels of a row at a time (the last group of a row partial): the same
// lanes taken and the same bits in every value.
StartCounts expect_same_starts(const Camera& c, const glm::mat4& model, const Bounds& box,
                               const detail::UniformMap& map, float ds) {
  StartCounts n;
  const CameraFrame cam(c);
  const glm::mat4 inv_model = glm::inverse(model);
  const glm::mat3 inv_lin(inv_model);
  detail::VolumeView<float, detail::UniformMap> view;
  view.map = map;
  view.ds = ds;
  int failed = 0;
  for (int y = 0; y < c.height; ++y)
    for (int x0 = 0; x0 < c.width; x0 += 8) {
      alignas(32) std::int32_t px[8] = {}, py[8] = {};
      int want = 0;
      for (int l = 0; l < 8 && x0 + l < c.width; ++l) {
        px[l] = x0 + l, py[l] = y;
        want |= 1 << l;
      }
      detail::SimdRayStarts s;
      int lanes = 0, scalar = 0;
      detail::simd_start_rays(cam, inv_model, box, map, ds, px, py, want, s, lanes, scalar);
      EXPECT_EQ(lanes & scalar, 0);
      EXPECT_EQ((lanes | scalar) & ~want, 0);
      for (int l = 0; l < 8 && x0 + l < c.width; ++l) {
        Ray w;
        detail::VolumeRay r;
        float scale = 0.0f;
        detail::RayMarch<float, detail::UniformMap> m;
        const bool met =
            detail::start_volume_ray(cam, inv_model, inv_lin, box, px[l], y, w, r, scale);
        if (met) m.begin(view, r);
        const bool has = met && m.count() > 0;
        const bool in_lanes = has && m.full_steps() < (std::int64_t(1) << 30);
        const bool lane = (lanes >> l & 1) != 0, sc = (scalar >> l & 1) != 0;
        n.lanes += lane, n.scalar += sc, n.misses += !has;
        if (lane != in_lanes || sc != (has && !in_lanes)) {
          ADD_FAILURE() << "pixel (" << px[l] << ", " << y << "): lane " << lane << " scalar " << sc
                        << ", expected " << in_lanes << " " << (has && !in_lanes);
          if (++failed > 5) return n;
          continue;
        }
        if (!lane) continue;
        const auto& mr = m.map_ray();
        const bool same =
            same_bits(w.origin, {s.wox[l], s.woy[l], s.woz[l]}) &&
            same_bits(w.direction, {s.wdx[l], s.wdy[l], s.wdz[l]}) &&
            same_bits(r.origin, {s.ox[l], s.oy[l], s.oz[l]}) &&
            same_bits(r.direction, {s.dx[l], s.dy[l], s.dz[l]}) && same_bits(scale, s.scale[l]) &&
            same_bits(r.s0, s.s0[l]) && same_bits(r.s1, s.s1[l]) && m.full_steps() == s.n_full[l] &&
            same_bits(m.remainder(), s.rem[l]) && same_bits(mr.o, {s.mox[l], s.moy[l], s.moz[l]}) &&
            same_bits(mr.d, {s.mdx[l], s.mdy[l], s.mdz[l]}) &&
            same_bits(mr.inv_d, {s.mix[l], s.miy[l], s.miz[l]});
        if (!same) {
          ADD_FAILURE() << "pixel (" << px[l] << ", " << y << "): the lanes' set-up differs";
          if (++failed > 5) return n;
        }
      }
    }
  return n;
}

TEST(VolumeSimd, RaySetUpInLanes) {
  if (!detail::volume_simd_available()) GTEST_SKIP() << "no AVX2: the scalar set-up only";
  // A uniform grid's box and map: origin, spacing, dims.
  const glm::vec3 org(-1.3f, 0.2f, 0.7f), sp(0.5f, 0.75f, 1.25f);
  const glm::vec3 ext = sp * glm::vec3(20 - 1, 11 - 1, 7 - 1);
  const Bounds box{org, org + ext};
  detail::UniformMap map;
  map.origin = org;
  map.inv_spacing = 1.0f / sp;
  map.dims = {20, 11, 7};
  const glm::mat4 id(1.0f);
  const glm::mat4 node = glm::scale(glm::rotate(glm::translate(id, glm::vec3(0.4f, -0.2f, 1.1f)),
                                                0.7f, glm::vec3(0.3f, 1.0f, 0.2f)),
                                    glm::vec3(1.3f, 0.6f, 2.1f));
  const auto expect_some = [](const StartCounts& n, bool misses, int line) {
    EXPECT_GT(n.lanes, 20) << "case at line " << line;
    if (misses) {
      EXPECT_GT(n.misses, 0) << "case at line " << line;
    }
  };
  // Perspective from outside, the image's width not a multiple of 8.
  Camera persp = oblique(box, 37);
  persp.height = 29;
  expect_some(expect_same_starts(persp, id, box, map, 0.37f), true, __LINE__);
  expect_some(expect_same_starts(persp, id, box, map, 1.0f), true, __LINE__);
  // Inside the box, and the eye on its face (x = min.x).
  Camera inside = persp;
  inside.eye = box.center() + glm::vec3(0.3f, -0.2f, 0.1f);
  expect_some(expect_same_starts(inside, id, box, map, 0.5f), false, __LINE__);
  Camera face = persp;
  face.eye = glm::vec3(box.min.x, box.center().y, box.center().z);
  face.center = face.eye + glm::vec3(0.05f, 1.0f, -0.1f);  // rays out of it and into it
  expect_some(expect_same_starts(face, id, box, map, 0.5f), true, __LINE__);
  // Orthographic along -z, 8 x 8 pixels 0.25 apart: pixel centres at
  // ±0.125, ±0.375, ..., so rays run in the planes x = -0.375 and y = 0.125
  // (the box's faces, parallel to the rays) and along their edge.
  Camera ortho;
  ortho.projection = Projection::Orthographic;
  ortho.width = ortho.height = 8;
  ortho.eye = {0.0f, 0.0f, 5.0f};
  ortho.center = {0.0f, 0.0f, 0.0f};
  ortho.up = {0.0f, 1.0f, 0.0f};
  ortho.ortho_height = 2.0f;
  const Bounds graze{{-0.375f, -0.625f, -1.0f}, {0.625f, 0.125f, 1.0f}};
  detail::UniformMap gmap;
  gmap.origin = graze.min;
  gmap.inv_spacing = glm::vec3(4.0f);
  gmap.dims = {5, 4, 9};
  const StartCounts g = expect_same_starts(ortho, id, graze, gmap, 0.25f);
  EXPECT_GT(g.lanes, 10);
  EXPECT_GT(g.misses, 10);
  // Along -y: a row of rays in the face plane z = max.z, two of them on its
  // edges x = -0.375 and x = 0.625.
  Camera edge = ortho;
  edge.eye = {0.0f, 5.0f, 1.125f};
  edge.center = {0.0f, 0.0f, 1.125f};
  edge.up = {0.0f, 0.0f, 1.0f};
  const StartCounts e = expect_same_starts(edge, id, graze, gmap, 0.25f);
  EXPECT_GT(e.lanes, 10);
  EXPECT_GT(e.misses, 10);
  // A rotated, scaled and moved node, perspective and orthographic.
  Camera far = oblique({{-4, -4, -4}, {6, 6, 6}}, 40);
  expect_some(expect_same_starts(far, node, box, map, 0.3f), true, __LINE__);
  Camera far_ortho = far;
  far_ortho.projection = Projection::Orthographic;
  far_ortho.ortho_height = 9.0f;
  expect_some(expect_same_starts(far_ortho, node, box, map, 0.3f), true, __LINE__);
  // Steps so short that the sample counts pass 2^30: the scalar set-up's.
  const StartCounts tiny = expect_same_starts(persp, id, box, map, 1e-9f);
  EXPECT_GT(tiny.scalar, 20);
}

// One leap of a ray's march: the ray, the sample k it leaps from (in cell
// `cell`, radius r), past_brick's answer, and how many samples its check of
// the last sample skipped brought the leap back (`back`).
struct LeapCase {
  glm::vec3 o, d, inv_d;
  float s0;
  std::int32_t nf;
  glm::ivec3 cell;
  int r;
  std::int32_t k, scalar, back;
};

// simd_past_brick for eight leaps in its lanes, the lanes in `skip` (bits)
// asked; out[l] its answer for lane l.
TSUBU_AVX2 void leaps_in_lanes(const detail::VolumeView<float, detail::UniformMap>& view,
                               const LeapCase* const c[8], int skip, std::int32_t out[8]) {
  detail::SimdLanes L{};
  alignas(32) std::int32_t ix[8], iy[8], iz[8], r[8], k[8], sk[8], kn[8];
  for (int l = 0; l < 8; ++l) {
    const LeapCase& e = *c[l];
    L.ox[l] = e.o.x, L.oy[l] = e.o.y, L.oz[l] = e.o.z;
    L.dx[l] = e.d.x, L.dy[l] = e.d.y, L.dz[l] = e.d.z;
    L.ivx[l] = e.inv_d.x, L.ivy[l] = e.inv_d.y, L.ivz[l] = e.inv_d.z;
    L.s0[l] = e.s0;
    L.nf[l] = e.nf;
    ix[l] = e.cell.x, iy[l] = e.cell.y, iz[l] = e.cell.z, r[l] = e.r, k[l] = e.k;
    sk[l] = (skip >> l & 1) ? -1 : 0;
  }
  const detail::SimdGridLanes G = detail::simd_grid_lanes(view);
  detail::simd_sti(kn, detail::simd_past_brick(L, G, detail::simd_ldi(ix), detail::simd_ldi(iy),
                                               detail::simd_ldi(iz), detail::simd_ldi(r),
                                               detail::simd_ldi(k), detail::simd_ldi(sk)));
  for (int l = 0; l < 8; ++l) out[l] = kn[l];
}

// The leaps in lanes land where RayMarch::past_brick does, its check of the
// last sample skipped included: rays from far away through bricks of 2,
// where rounding of the exit makes the check shorten some leaps: 80 times
// the framing distance at a step of 0.011 voxel (by one sample), 10,000
// times at 0.002 (by one or two). The leaps go eight at a time, each lane
// its own ray: in each group two lanes are left out of `skip` (holding
// shortened leaps), two asked lanes hold shortened leaps (from both ends of
// the list sorted by how far they step back) and four leaps the check
// keeps, the roles turning with the group, so that a lane steps back only
// where its own last sample skipped is outside, as often as its own needs
// (a decrement of every lane while one is outside fails it).
TEST(VolumeSimd, LeapsMatchTheScalarLeaps) {
  if (!detail::volume_simd_available()) GTEST_SKIP() << "no AVX2";
  const auto v = marschner_lobb(27);
  const glm::ivec3 dims(v.dims);
  const Bounds box = v.bounds();
  const glm::vec3 mid = box.center();
  const glm::mat4 id(1.0f);
  struct Setting {
    float far, ds;
    int pixels;
  };
  int one_and_two = 0;  // groups whose asked lanes step back by 0, 1 and 2
  for (const Setting set : {Setting{80.0f, 0.011f, 96}, Setting{10000.0f, 0.002f, 48}}) {
    SCOPED_TRACE(testing::Message() << "far " << set.far << " step " << set.ds);
    const detail::VolumeClassifier cls(peer_tf(), 0.0, 1.0, set.ds);
    detail::MacroCellCache cache;
    const auto cells = cache.get(v, 2, cls, {});
    const auto view = test::uniform_view(v, cls, cells, set.ds);
    Camera cam = Camera::look_at_bounds(box, {0.8f, -0.5f, 0.6f}, set.pixels, set.pixels);
    cam.eye = mid + set.far * (cam.eye - mid);
    cam.fov_y_degrees = 0.35f * 80.0f / set.far;
    const CameraFrame cf(cam);
    std::vector<LeapCase> kept, shortened;
    for (int y = 0; y < set.pixels; ++y)
      for (int x = 0; x < set.pixels; ++x) {
        Ray world;
        detail::VolumeRay ray;
        float scale;
        if (!detail::start_volume_ray(cf, id, glm::mat3(id), box, x, y, world, ray, scale))
          continue;
        detail::RayMarch<float, detail::UniformMap> m;
        m.begin(view, ray);
        detail::VolumeSample smp;
        while (m.k() < m.count()) {
          const std::int64_t k = m.k();
          if (k == m.full_steps()) break;  // the partial step: no leap to compare
          const float s = m.s0() + (float(k) + 0.5f) * view.ds;
          const detail::GridCell c = view.grid.locate(m.map_ray().index_at(s));
          const glm::ivec3 b = c.i >> view.cells->shift;
          const int r = view.empty[view.cells->index(b)];
          if (r == 0) {
            m.step(view, smp);
            continue;
          }
          const std::int64_t scalar = m.past_brick(view, b, r);
          glm::ivec3 lo, hi;
          view.cells->node_range(b, r, dims, lo, hi);
          const double next =
              std::floor(double(m.map_ray().exit(lo, hi) - m.s0()) / double(view.ds) - 0.5) + 1.0;
          const double unchecked = std::max(double(k + 1), std::min(next, double(m.full_steps())));
          const auto& mr = m.map_ray();
          const LeapCase e{mr.o,
                           mr.d,
                           mr.inv_d,
                           m.s0(),
                           std::int32_t(m.full_steps()),
                           c.i,
                           r,
                           std::int32_t(k),
                           std::int32_t(scalar),
                           std::int32_t(unchecked - double(scalar))};
          (e.back > 0 ? shortened : kept).push_back(e);
          m.set_k(scalar);
        }
      }
    ASSERT_GT(kept.size(), 2000u);
    ASSERT_GT(shortened.size(), 4u);
    std::stable_sort(shortened.begin(), shortened.end(),
                     [](const LeapCase& a, const LeapCase& b) { return a.back < b.back; });
    const std::size_t n = shortened.size();
    const std::size_t groups = std::max((kept.size() + 3) / 4, n);
    for (std::size_t g = 0; g < groups; ++g) {
      const LeapCase* c[8];
      int skip = 0, asked_short = 0, out = 0;
      std::size_t next_kept = 4 * g;
      for (int l = 0; l < 8; ++l) {
        const std::size_t role = (std::size_t(l) + g) % 4;
        if (role == 0) {  // left out: a shortened leap
          c[l] = &shortened[(g + n / 2 + std::size_t(out++)) % n];
          continue;
        }
        skip |= 1 << l;
        if (role == 1)  // from the front and from the back of the sorted list
          c[l] = &shortened[asked_short++ == 0 ? g % n : n - 1 - g % n];
        else
          c[l] = &kept[next_kept++ % kept.size()];
      }
      std::int32_t lanes[8];
      leaps_in_lanes(view, c, skip, lanes);
      bool back[3] = {};
      for (int l = 0; l < 8; ++l) {
        if (!(skip >> l & 1)) continue;  // not asked: the result is not used
        ASSERT_EQ(lanes[l], c[l]->scalar)
            << "group " << g << " lane " << l << " stepped back " << c[l]->back;
        if (c[l]->back < 3) back[c[l]->back] = true;
      }
      one_and_two += back[0] && back[1] && back[2];
    }
  }
  EXPECT_GT(one_and_two, 0);
}

TEST(VolumeSimd, MarschnerLobbUnshadedAndShaded) {
  const StructuredVolumeObject v = marschner_lobb(33);
  for (bool shaded : {false, true})
    for (float step : {1.0f, 0.37f})
      for (VolumeGradient g : kGradients) {
        if (!shaded && g != kGradients[0]) continue;
        SCOPED_TRACE(testing::Message()
                     << "shaded " << shaded << " step " << step << " gradient " << int(g));
        expect_same_bytes(
            scene_of(v, with_gradient(params(step, shaded), g), oblique(v.bounds(), 48)));
      }
}

TEST(VolumeSimd, EveryShadingModel) {
  const StructuredVolumeObject v = marschner_lobb(24);
  for (ShadingModel m : {ShadingModel::Lambert, ShadingModel::Phong, ShadingModel::BlinnPhong})
    for (bool two_sided : {true, false})
      for (VolumeGradient g : kGradients) {
        SCOPED_TRACE(testing::Message()
                     << "model " << int(m) << " two-sided " << two_sided << " gradient " << int(g));
        VolumeRenderParams p = with_gradient(params(0.6f, true), g);
        p.shading.model = m;
        p.shading.two_sided = two_sided;
        p.shading.shininess = m == ShadingModel::Phong ? 7.5f : 20.0f;
        expect_same_bytes(scene_of(v, p, oblique(v.bounds(), 32)));
      }
}

// The specular power by squaring (integer shininess up to 128) and by
// std::pow (a fraction, or above 128), with the headlight alone (its
// direction computed once per round, no world position) and with the point
// light as well.
TEST(VolumeSimd, ShininessAndADirectionalLightAlone) {
  const StructuredVolumeObject v = marschner_lobb(24);
  for (float shininess : {0.0f, 1.0f, 2.0f, 7.0f, 20.0f, 128.0f, 129.0f, 7.5f})
    for (bool headlight_only : {true, false})
      for (VolumeGradient g : kGradients) {
        SCOPED_TRACE(testing::Message() << "shininess " << shininess << " headlight only "
                                        << headlight_only << " gradient " << int(g));
        VolumeRenderParams p = with_gradient(params(0.6f, true), g);
        p.shading.shininess = shininess;
        p.shading.specular = 0.8f;
        Scene s = scene_of(v, p, oblique(v.bounds(), 32));
        if (headlight_only) s.lights.resize(1);
        expect_same_bytes(s);
      }
}

// With node gradients the hits are queued and shaded 8 at a time, w c added
// to each ray in sample order when the queue flushes: many hits per ray (a
// dense opacity, with and without termination), rays ending at different
// depths, and a point light alone inside the volume's box (its direction
// differs per sample, so each queued sample must keep its own ray and
// position).
TEST(VolumeSimd, QueuedHitsWithAPointLightAlone) {
  const StructuredVolumeObject v = marschner_lobb(24);
  const Bounds box = v.bounds();
  for (float term : {1.0f, 0.9f}) {
    SCOPED_TRACE(testing::Message() << "termination " << term);
    VolumeRenderParams p =
        with_gradient(params(0.45f, true, true, term), VolumeGradient::NodeDifferences);
    p.transfer_function = TransferFunction({{0.0f, {0.2f, 0.3f, 0.9f}}, {1.0f, {0.9f, 0.6f, 0.1f}}},
                                           {{0.0f, 0.04f}, {1.0f, 0.3f}});
    p.shading.shininess = 9.0f;
    Scene s = scene_of(v, p, oblique(box, 40));
    Light point;
    point.type = LightType::Point;
    point.position = box.center() + glm::vec3(0.3f, -0.2f, 0.1f) * box.extent();
    s.lights = {point};
    expect_same_bytes(s);
    expect_same_bytes(s, 2, 8);
  }
}

// The unshaded march takes two consecutive samples of each lane's ray per
// round (march_exact_simd_pairs): the second only where the first was not
// skipped and did not end the ray; a skip at either jumps past that sample's
// macro-cell; either can be the partial last step. Small macro-cells (many
// jumps from the second sample), steps with odd and even sample counts, and
// terminations low enough that the first sample of a round often ends its ray.
void expect_two_samples_per_round(bool shaded) {
  const StructuredVolumeObject v = marschner_lobb(26);
  for (int brick : {2, 8})
    for (float step : {0.5f, 0.93f, 1.7f})
      for (float term : {1.0f, 0.6f, 0.25f}) {
        SCOPED_TRACE(testing::Message()
                     << "brick " << brick << " step " << step << " term " << term);
        VolumeRenderParams p = params(step, shaded, true, term);
        if (shaded) p = with_gradient(p, VolumeGradient::NodeDifferences);
        p.macro_cell_voxels = brick;
        p.transfer_function =
            TransferFunction({{0.0f, {0.2f, 0.3f, 0.9f}}, {1.0f, {0.9f, 0.6f, 0.1f}}},
                             {{0.0f, 0.0f}, {0.55f, 0.0f}, {0.6f, 0.7f}, {1.0f, 0.95f}});
        expect_same_bytes(scene_of(v, p, oblique(v.bounds(), 36)));
      }
}

TEST(VolumeSimd, TwoSamplesPerRoundUnshaded) {
  expect_two_samples_per_round(false);
}

// The same with shading and node gradients of float values (the shaded
// frame's pair march): both samples' hits go to the queue, k's before k1's,
// flushed 8 at a time and before a ray ends, also when k ends it.
TEST(VolumeSimd, TwoSamplesPerRoundShaded) {
  expect_two_samples_per_round(true);
}

TEST(VolumeSimd, NoSkippingNoTerminationAndThreads) {
  const StructuredVolumeObject v = marschner_lobb(24);
  expect_same_bytes(scene_of(v, params(0.8f, false, false, 1.0f), oblique(v.bounds(), 40)));
  for (VolumeGradient g : kGradients)
    expect_same_bytes(
        scene_of(v, with_gradient(params(0.5f, true, true, 0.9f), g), oblique(v.bounds(), 40)), 2,
        7);
}

TEST(VolumeSimd, IntegerAndDoubleValues) {
  const auto fn = [](int i, int j, int k) {
    return 100.0 + 80.0 * std::sin(0.5 * i) * std::cos(0.4 * j) + 10.0 * std::sin(0.7 * k);
  };
  const glm::uvec3 d(17, 13, 21);
  for (bool shaded : {false, true})
    for (VolumeGradient g : kGradients) {
      if (!shaded && g != kGradients[0]) continue;
      const VolumeRenderParams p = with_gradient(params(0.6f, shaded), g);
      const Camera c = oblique({{0, 0, 0}, {16, 12, 20}}, 32);
      expect_same_bytes(scene_of(make_volume<std::uint8_t>(d, fn), p, c));
      expect_same_bytes(scene_of(make_volume<std::int16_t>(d, fn), p, c));
      expect_same_bytes(scene_of(make_volume<double>(d, fn), p, c));
    }
}

TEST(VolumeSimd, NanAndInfiniteVoxels) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  const auto v = make_volume({12, 12, 12}, [&](int i, int j, int k) {
    if (i == 5 && j == 6) return double(nan);
    if (k == 3 && i == 2) return double(inf);
    if (k == 7 && j == 2) return -double(inf);
    return 0.1 * (i + j + k);
  });
  for (bool shaded : {false, true})
    for (VolumeGradient g : kGradients)
      expect_same_bytes(
          scene_of(v, with_gradient(params(0.5f, shaded), g), oblique(v.bounds(), 32)));
}

TEST(VolumeSimd, TinyVolumesAndSingleNodeAxes) {
  const auto ramp = [](int i, int j, int k) { return 0.3 + 0.2 * i + 0.1 * j + 0.05 * k; };
  for (glm::uvec3 d : {glm::uvec3(2, 2, 2), glm::uvec3(1, 1, 9), glm::uvec3(5, 1, 4)}) {
    SCOPED_TRACE(testing::Message() << d.x << "x" << d.y << "x" << d.z);
    const auto v = make_volume(d, ramp);
    Bounds b = v.bounds();
    b.min -= glm::vec3(0.5f);
    b.max += glm::vec3(0.5f);
    for (bool shaded : {false, true})
      for (VolumeGradient g : kGradients)
        expect_same_bytes(scene_of(v, with_gradient(params(0.3f, shaded), g), oblique(b, 24)));
  }
}

TEST(VolumeSimd, CameraInsideAndATransformedNode) {
  const StructuredVolumeObject v = marschner_lobb(20);
  Camera c = oblique(v.bounds(), 32);
  c.eye = v.bounds().center() + glm::vec3(0.05f, -0.1f, 0.02f);
  const glm::mat4 m = glm::scale(glm::rotate(glm::mat4(1.0f), 0.6f, glm::vec3(0.3f, 1.0f, 0.2f)),
                                 glm::vec3(1.0f, 0.5f, 2.0f));
  const Camera far = oblique({{-2, -2, -2}, {2, 2, 2}}, 32);
  for (VolumeGradient g : kGradients) {
    expect_same_bytes(scene_of(v, with_gradient(params(0.5f, true), g), c));
    expect_same_bytes(scene_of(v, with_gradient(params(0.7f, true), g), far, m));
  }
}

// Rays of 2^30 samples or more go to the scalar march (start_ray, then
// integrate_exact) in the same tiles as rays the lanes start and fill:
// opacity 1 ends each ray at its first sample. A 2 x 128 x 128 grid 1e-4
// thin in x, stretched by the node to a 127-unit cube, seen along (0, 1, 1):
// step 1e-7, so rays longer than 107.4 (around the diagonal) have 2^30
// samples or more, the others fewer.
TEST(VolumeSimd, RaysTooLongForTheLanesAmongLaneRays) {
  const auto ramp = [](int i, int j, int k) { return 0.2 * i + 0.004 * j + 0.003 * k; };
  const auto v = make_volume({2, 128, 128}, ramp, {1e-4f, 1.0f, 1.0f});
  VolumeRenderParams p = params(1e-3f, false);
  p.transfer_function = TransferFunction(
      {{0.0f, {0.0f, 0.0f, 0.6f}}, {0.5f, {0.1f, 0.9f, 0.2f}}, {1.0f, {1.0f, 0.1f, 0.0f}}},
      {{0.0f, 1.0f}, {1.0f, 1.0f}});
  const glm::mat4 stretch = glm::scale(glm::mat4(1.0f), glm::vec3(1.27e6f, 1.0f, 1.0f));
  Camera c;
  c.projection = Projection::Orthographic;
  c.width = c.height = 40;
  c.center = {63.5f, 63.5f, 63.5f};
  c.eye = c.center - 150.0f * glm::normalize(glm::vec3(0.0f, 1.0f, 1.0f));
  c.up = {0.0f, -1.0f, 1.0f};
  c.ortho_height = 190.0f;
  // The rays' lengths in the box: both kinds present (else the case proves
  // nothing about the mix).
  {
    const CameraFrame cam(c);
    const glm::mat4 inv = glm::inverse(stretch);
    const Bounds box{{0.0f, 0.0f, 0.0f}, {1e-4f, 127.0f, 127.0f}};
    int longer = 0, shorter = 0;
    for (int y = 0; y < c.height; ++y)
      for (int x = 0; x < c.width; ++x) {
        Ray w;
        detail::VolumeRay r;
        float scale = 1.0f;
        if (!detail::start_volume_ray(cam, inv, glm::mat3(inv), box, x, y, w, r, scale)) continue;
        const double steps = double(r.s1 - r.s0) / 1e-7;
        (steps >= double(1 << 30) ? longer : shorter) += 1;
      }
    EXPECT_GT(longer, 50);
    EXPECT_GT(shorter, 50);
  }
  expect_same_bytes(scene_of(v, p, c, stretch));
  expect_same_bytes(scene_of(v, p, c, stretch), 2, 8);
}

}  // namespace
}  // namespace tsubu
