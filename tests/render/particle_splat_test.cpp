// The particle splat kernel (lib/render/particle_splat.*): the vectorised
// projection gives the bytes of CameraFrame::project and a brute-force disc
// test, on every instruction set it is compiled for.
#include "render/particle_splat.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "tsubu/core/random.hpp"

namespace tsubu {
namespace {

struct Case {
  std::vector<glm::vec3> positions;
  std::vector<float> sizes;
  std::vector<std::uint32_t> order;
  detail::SplatFrame frame;
};

// Particles around the view: some behind the eye, some on exact pixel edges
// and centres, some huge, some NaN or infinite, some of size 0.
Case make_case(Projection proj, int w, int h, std::size_t n, bool sizes, bool order) {
  Camera cam;
  cam.projection = proj;
  cam.eye = {0.3f, -0.2f, 4.0f};
  cam.center = {0.0f, 0.1f, 0.0f};
  cam.width = w;
  cam.height = h;
  Case c;
  c.frame.cam = CameraFrame(cam);
  c.frame.model = glm::mat4(1.0f);
  c.frame.model[0][0] = 1.1f;
  c.frame.model[1][0] = 0.05f;
  c.frame.model[3] = glm::vec4(0.01f, -0.02f, 0.3f, 1.0f);
  c.frame.scale = 1.03f;
  c.frame.pixel_h = 2.0f * c.frame.cam.half_h / float(h);
  c.frame.size = 0.01f;
  const RandomStream rng(7, 0, 0, 0);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  for (std::size_t i = 0; i < n; ++i) {
    glm::vec3 p(rng.uniform(i, 0) * 3.0f - 1.5f, rng.uniform(i, 1) * 3.0f - 1.5f,
                rng.uniform(i, 2) * 9.0f - 5.5f);
    if (i % 97 == 5) p.x = nan;
    if (i % 101 == 7) p.y = inf;
    c.positions.push_back(p);
    float s = rng.uniform(i, 3) * 0.05f;
    if (i % 13 == 0) s = 0.0f;
    if (i % 29 == 0) s = 0.4f;  // many pixels wide
    c.sizes.push_back(s);
  }
  // Particles whose projection lands exactly on pixel edges and centres:
  // found from CameraFrame::project of points on the view axis' plane.
  for (int k = 0; k < 64; ++k) {
    const glm::vec3 target(float(k % 8) * 0.125f - 0.5f, float(k / 8) * 0.125f - 0.5f, 0.0f);
    c.positions.push_back(target);
    c.sizes.push_back(k % 2 ? 0.0f : 0.02f);
  }
  if (order)
    for (std::size_t i = c.positions.size(); i-- > 0;) c.order.push_back(std::uint32_t(i));
  c.frame.positions = c.positions.data();
  c.frame.sizes = sizes ? c.sizes.data() : nullptr;
  c.frame.order = order ? c.order.data() : nullptr;
  return c;
}

// The renderer's rule written out plainly: CameraFrame::project, the
// diameter at the particle's depth (at least one pixel), every pixel centre
// within the radius plus the centre's pixel; keep the nearest, ties to the
// lowest id.
std::vector<std::uint64_t> brute_force(const Case& c) {
  const CameraFrame& cam = c.frame.cam;
  const int w = cam.width, h = cam.height;
  std::vector<std::uint64_t> keys(std::size_t(w) * h, detail::kNoParticle);
  const std::size_t n = c.positions.size();
  for (std::size_t j = 0; j < n; ++j) {
    const std::uint32_t i = c.frame.order ? c.frame.order[j] : std::uint32_t(j);
    const glm::vec3 p(c.frame.model * glm::vec4(c.positions[i], 1.0f));
    const glm::vec3 s = cam.project(p);
    if (!(s.z > 0.0f) || !std::isfinite(s.z) || !std::isfinite(s.x) || !std::isfinite(s.y))
      continue;
    const float world = (c.frame.sizes ? c.frame.sizes[i] : c.frame.size) * c.frame.scale;
    const float d = world / cam.pixel_length_at(s.z);
    const float r = 0.5f * (d > 1.0f ? std::min(d, 4096.0f) : 1.0f);
    const std::uint64_t key = std::uint64_t(std::bit_cast<std::uint32_t>(s.z)) << 32 | i;
    // floor, clamped so that far-off centres stay in int range.
    auto fl = [](float v) { return int(std::floor(std::clamp(v, -2.0f, 1e6f))); };
    const int cx = fl(s.x), cy = fl(s.y);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        // Only pixels whose bounding box the disc reaches, as the renderer
        // clips (floor(x - r) .. floor(x + r)).
        if (x < fl(s.x - r) || x > fl(s.x + r) || y < fl(s.y - r) || y > fl(s.y + r)) continue;
        const float dx = float(x) + 0.5f - s.x, dy = float(y) + 0.5f - s.y;
        if (dx * dx + dy * dy <= r * r || (x == cx && y == cy))
          keys[std::size_t(y) * w + x] = std::min(keys[std::size_t(y) * w + x], key);
      }
  }
  return keys;
}

std::vector<std::uint64_t> splat(const Case& c, detail::SplatIsa isa, std::size_t chunk) {
  const detail::KeyGrid g{c.frame.cam.width, c.frame.cam.height};
  std::vector<std::uint64_t> keys(g.size(), detail::kNoParticle);
  const std::size_t n = c.positions.size();
  for (std::size_t j = 0; j < n; j += chunk)
    detail::splat_range(c.frame, j, std::min(n, j + chunk), keys.data(), isa);
  // The image's pixels (the margin and the pad slots mean nothing).
  std::vector<std::uint64_t> image;
  for (int y = 0; y < g.height; ++y)
    for (int x = 0; x < g.width; ++x) image.push_back(keys[g.at(x, y)]);
  return image;
}

std::vector<detail::SplatIsa> every_isa() {
  std::vector<detail::SplatIsa> isas{detail::SplatIsa::Scalar};
  if (detail::best_splat_isa() == detail::SplatIsa::Avx2) isas.push_back(detail::SplatIsa::Avx2);
  return isas;
}

TEST(ParticleSplat, KeysAreCameraProjectAndTheDiscRuleOnEveryIsa) {
  const std::vector<detail::SplatIsa> isas = every_isa();
  for (Projection proj : {Projection::Perspective, Projection::Orthographic})
    for (bool sizes : {false, true})
      for (bool order : {false, true})
        for (bool identity : {false, true}) {
          Case c = make_case(proj, 61, 47, 3000, sizes, order);
          // The identity model takes its own path (no matrix product).
          if (identity) c.frame.model = glm::mat4(1.0f);
          const std::vector<std::uint64_t> want = brute_force(c);
          std::size_t covered = 0;
          for (std::uint64_t k : want) covered += k != detail::kNoParticle;
          EXPECT_GT(covered, 200u);  // the case draws something
          for (detail::SplatIsa isa : isas)
            for (std::size_t chunk : {std::size_t(3000), std::size_t(37)})
              EXPECT_EQ(splat(c, isa, chunk), want)
                  << "projection " << int(proj) << " sizes " << sizes << " order " << order
                  << " identity " << identity << " isa " << int(isa) << " chunk " << chunk;
        }
}

// Discs of radius 0.5 to 1.25 pixels (near kNearRadius: the vector code
// tests only the 2 x 2 pixels around the centre below it), centres on a
// grid of 1/32 pixel across two pixels, exact edges and centres included,
// around the image's centre and across each of its four borders and corners
// (the key buffer's margin takes what falls outside): every pixel the rule
// covers, no other. Each disc is splatted alone (in lane i mod 8 of eight
// particles, the seven others NaN), so that no nearer or lower-id disc hides
// a pixel it should or should not cover.
TEST(ParticleSplat, NearDiscsCoverWhatTheRuleCovers) {
  Camera cam;
  cam.projection = Projection::Orthographic;
  cam.eye = {0.0f, 0.0f, 4.0f};
  cam.center = {0.0f, 0.0f, 0.0f};
  cam.width = 16;
  cam.height = 12;
  Case c;
  c.frame.cam = CameraFrame(cam);
  c.frame.pixel_h = 2.0f * c.frame.cam.half_h / float(cam.height);
  const float px = c.frame.pixel_h;  // one pixel in world units (square pixels)
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const std::vector<detail::SplatIsa> isas = every_isa();
  std::size_t near = 0, general = 0, discs = 0, covered = 0, mismatched = 0;
  for (float radius : {0.5f, 0.55f, 0.7f, 0.7072f, 0.75f, 0.85f, 0.8999f, 0.9f, 0.95f, 1.0f, 1.25f})
    for (int i = 0; i <= 64; ++i)
      for (int j = 0; j <= 64; j += 3)
        for (float ox : {0.0f, -8.0f * px, 8.0f * px})
          for (float oy : {0.0f, -6.0f * px, 6.0f * px}) {
            const std::size_t lane = discs++ % 8;
            c.positions.assign(8, glm::vec3(nan));
            c.sizes.assign(8, 2.0f * radius * px);
            c.positions[lane] = {(float(i) / 32.0f - 1.0f) * px + ox,
                                 (float(j) / 32.0f - 1.0f) * px + oy, 0.0f};
            (radius < detail::kNearRadius ? near : general)++;
            c.frame.positions = c.positions.data();
            c.frame.sizes = c.sizes.data();
            const std::vector<std::uint64_t> want = brute_force(c);
            for (std::uint64_t k : want) covered += k != detail::kNoParticle;
            for (detail::SplatIsa isa : isas)
              if (splat(c, isa, 8) != want && ++mismatched <= 5)
                ADD_FAILURE() << "radius " << radius << " centre " << i << ", " << j << " offset "
                              << ox / px << ", " << oy / px << " isa " << int(isa);
          }
  EXPECT_EQ(mismatched, 0u);
  EXPECT_GT(covered, discs);  // most discs cover pixels of the image, some more than one
  EXPECT_GT(near, 0u);
  EXPECT_GT(general, 0u);
}

TEST(ParticleSplat, ScalarAndAvx2ProjectionsGiveTheSameBytes) {
  if (detail::best_splat_isa() != detail::SplatIsa::Avx2) GTEST_SKIP() << "no AVX2 here";
  for (Projection proj : {Projection::Perspective, Projection::Orthographic}) {
    const Case c = make_case(proj, 640, 480, 2000, true, false);
    // Blocks of 197: whole groups of eight and a partial last group.
    constexpr int kN = 197;
    for (std::size_t j = 0; j + kN <= c.positions.size(); j += kN) {
      detail::ProjectedBlock a, b;
      std::memset(&a, 0, sizeof a);
      std::memset(&b, 0, sizeof b);
      detail::project_block(c.frame, c.positions.data() + j, c.sizes.data() + j, kN, a,
                            detail::SplatIsa::Scalar);
      detail::project_block(c.frame, c.positions.data() + j, c.sizes.data() + j, kN, b,
                            detail::SplatIsa::Avx2);
      EXPECT_EQ(std::memcmp(&a, &b, sizeof a), 0) << "block at " << j;
    }
  }
}

}  // namespace
}  // namespace tsubu
