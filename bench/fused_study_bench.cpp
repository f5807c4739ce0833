// What accuracy costs in time, on fused scenes (docs/fused.md): error (PSNR
// against a converged image) against time, for each compositing mode as passes
// grow, and for the step size, the pre-integration resolution and the particle
// density; then ms per pass of a large fused scene (~1M tetrahedra, a 256³
// grid, ~1M triangles and ~1M particles at 512²) with 1 and 2 threads.
//
// Run:  build/bench/tsubu_fused_study_bench [--svg-dir docs] [--size 128]
//                                           [--max-passes 256] [--skip-large]
// It prints Markdown tables and writes fused_accuracy_modes.svg and
// fused_accuracy_parameters.svg (PSNR against log time) into --svg-dir.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "support/bench_util.hpp"
#include "tsubu/core/random.hpp"
#include "tsubu/filter/analytic_volumes.hpp"
#include "tsubu/filter/structured_to_tetrahedra.hpp"
#include "tsubu/mapper/cell_by_cell_sampling.hpp"
#include "tsubu/render/particle_based_renderer.hpp"
#include "tsubu/render/ray_casting_renderer.hpp"
#include "tsubu/render/stochastic_point_renderer.hpp"
#include "tsubu/render/stochastic_polygon_renderer.hpp"
#include "tsubu/render/stochastic_tetrahedra_renderer.hpp"
#include "tsubu/render/stochastic_uniform_grid_renderer.hpp"
#include "tsubu/scene/demo_scene.hpp"
#include "tsubu/scene/stochastic_rendering_compositor.hpp"

namespace {

using namespace tsubu;
using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// ---------------------------------------------------------------- scenes

struct VolumeKnobs {
  float grid_step_voxels = 1.0f;
  int preintegration_resolution = 256;  // the tetrahedra's transfer-function table
};

TransferFunction band(ColorMapPreset colors, std::vector<OpacityPoint> opacities) {
  TransferFunction tf = TransferFunction::preset(colors);
  tf.set_opacities(std::move(opacities));
  return tf;
}

// Scene A: a grid volume, an overlapping tetrahedral volume and a
// semi-transparent quad through both; nothing needs particles.
Scene volumes_scene(int size, const VolumeKnobs& k) {
  Scene s;
  VolumeRenderParams vp;
  vp.step_voxels = k.grid_step_voxels;
  vp.transfer_function = band(ColorMapPreset::CoolWarm,
                              {{0.0f, 0.0f}, {0.45f, 0.0f}, {0.5f, 0.2f}, {0.55f, 0.0f}, {1.0f, 0.2f}});
  s.add(make_object(marschner_lobb(48)), std::make_shared<StochasticUniformGridRenderer>(vp), "grid");

  TetrahedraParams tp;
  tp.transfer_function = band(ColorMapPreset::Rainbow, {{0.0f, 0.0f}, {0.6f, 0.05f}, {1.0f, 0.3f}});
  tp.transfer_function.set_resolution(k.preintegration_resolution);
  Node& t = s.add(make_object(structured_to_tetrahedra(marschner_lobb(14))),
                  std::make_shared<StochasticTetrahedraRenderer>(tp), "tets");
  t.xform = glm::scale(glm::translate(glm::mat4(1.0f), glm::vec3(0.5f, 0.3f, 0.2f)), glm::vec3(0.7f));

  PolygonObject q;
  q.positions = Array<glm::vec3>{
      {-1.2f, -1.2f, 0.1f}, {1.2f, -1.2f, 0.1f}, {1.2f, 1.2f, 0.1f}, {-1.2f, 1.2f, 0.1f}};
  q.triangles = Array<glm::uvec3>{{0, 1, 2}, {0, 2, 3}};
  q.color = {255, 210, 60};
  q.opacity = 0.3f;
  s.add(make_object(q), std::make_shared<StochasticPolygonRenderer>(), "quad");
  s.background = {0.1f, 0.1f, 0.15f, 1.0f};
  s.camera = Camera::look_at_bounds(s.bounds(), {0.35f, 0.45f, 1.0f}, size, size);
  Light l;
  l.direction = glm::normalize(glm::vec3(-0.3f, -0.5f, -1.0f));
  s.lights = {l};
  return s;
}

// n points uniform in a ball (radius r about c), keyed by index: the same
// cloud on every run.
PointObject ball_points(std::uint32_t n, glm::vec3 c, float r, std::uint64_t salt) {
  PointObject p;
  p.positions = Array<glm::vec3>(n);
  for (std::uint32_t i = 0; i < n; ++i) {
    const std::uint64_t k = salt * 0x9E3779B97F4A7C15ull + 3ull * i;
    const float rr = r * std::cbrt(to_unit_float(mix64(k + 1)));
    const float th = 6.2831853f * to_unit_float(mix64(k + 2));
    const float z = 2.0f * to_unit_float(mix64(k + 3)) - 1.0f;
    const float sz = std::sqrt(std::max(0.0f, 1.0f - z * z));
    p.positions[i] = c + rr * glm::vec3(sz * std::cos(th), sz * std::sin(th), z);
  }
  p.color = {40, 230, 90};
  return p;
}

// Scene B: scene A and a particle set (each pass draws a random half).
Scene particles_scene(int size) {
  Scene s = volumes_scene(size, {});
  StochasticPointRenderer::Params sp;
  sp.opacity = 0.5f;
  sp.point_size_px = 1.0f;
  s.add(make_object(ball_points(4000, {-0.3f, -0.2f, 0.0f}, 0.6f, 1)),
        std::make_shared<StochasticPointRenderer>(sp), "particles");
  return s;
}

// ---------------------------------------------------------------- curves

struct Point {
  double ms, psnr;
  std::string label;
};
struct Series {
  std::string name;
  std::vector<Point> points;
};

// Renders pass by pass and records (time, PSNR against ref) after 1, 2, 4, ...
// passes. The time is prepare plus passes; the PSNR measurement itself is
// taken out of it.
Series convergence(const std::string& name, const Scene& scene, RenderMode mode,
                   std::uint32_t max_passes, const Image& ref) {
  Series out{name, {}};
  RenderOptions o;
  o.mode = mode;
  o.passes = max_passes;
  double measuring_ms = 0.0;
  Clock::time_point t0;
  std::uint32_t next = 1;
  o.progress = [&](std::uint32_t, std::uint32_t) { return true; };
  o.preview = [&](const Image& img, std::uint32_t done) {
    if (done != next) return true;
    const auto tm = Clock::now();
    const double elapsed = ms_since(t0) - measuring_ms;
    out.points.push_back({elapsed, psnr_db(img, ref), std::to_string(done) + " passes"});
    next *= 2;
    measuring_ms += ms_since(tm);
    return true;
  };
  t0 = Clock::now();
  const RenderResult r = render(scene, o);
  if (r.stats.passes == 1 && out.points.empty())
    out.points.push_back({r.stats.total_ms, psnr_db(r.image, ref), "1 pass"});
  return out;
}

Image reference_of(Scene scene, RenderMode mode, std::uint32_t passes) {
  scene.seed = 1000;  // its own noise, independent of the runs measured against it
  RenderOptions o;
  o.mode = mode;
  o.passes = passes;
  return render(scene, o).image;
}

// One exact render of a variant against a reference: a single point.
Point exact_point(const Scene& scene, const Image& ref, const std::string& label) {
  RenderOptions o;
  o.mode = RenderMode::Exact;
  const RenderResult r = render(scene, o);
  return {r.stats.total_ms, psnr_db(r.image, ref), label};
}

// ---------------------------------------------------------------- output

std::string fmt(double v, int digits = 1) {
  if (std::isinf(v)) return "∞";
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", digits, v);
  return b;
}

void print_table(const std::string& title, const std::vector<Series>& all) {
  std::printf("\n### %s\n\n| series | point | ms | PSNR dB |\n| --- | --- | --- | --- |\n",
              title.c_str());
  for (const Series& s : all)
    for (const Point& p : s.points)
      std::printf("| %s | %s | %s | %s |\n", s.name.c_str(), p.label.c_str(), fmt(p.ms).c_str(),
                  fmt(p.psnr).c_str());
  std::fflush(stdout);
}

// PSNR (y) against log10 time (x), one polyline per series, markers at the points.
void write_svg(const std::string& path, const std::string& title, const std::vector<Series>& all) {
  const double W = 800, H = 440, L = 70, R = 270, T = 40, B = 50;
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  for (const Series& s : all)
    for (const Point& p : s.points) {
      if (!(p.ms > 0.0)) continue;
      x0 = std::min(x0, std::log10(p.ms));
      x1 = std::max(x1, std::log10(p.ms));
      if (!std::isfinite(p.psnr)) continue;
      y0 = std::min(y0, p.psnr);
      y1 = std::max(y1, p.psnr);
    }
  if (!(x1 >= x0)) return;
  x0 = std::floor(x0);
  x1 = std::max(std::ceil(x1), x0 + 1);
  y0 = std::floor(y0 / 5) * 5;
  y1 = std::max(std::ceil(y1 / 5) * 5, y0 + 5);
  auto X = [&](double ms) { return L + (std::log10(ms) - x0) / (x1 - x0) * (W - L - R); };
  auto Y = [&](double db) { return H - B - (db - y0) / (y1 - y0) * (H - T - B); };
  static const char* colors[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b",
                                 "#17becf", "#e377c2"};
  std::ostringstream o;
  o << "<svg xmlns='http://www.w3.org/2000/svg' width='" << W << "' height='" << H
    << "' font-family='sans-serif' font-size='12'>\n<rect width='100%' height='100%' fill='white'/>\n"
    << "<text x='" << L << "' y='24' font-size='15'>" << title << "</text>\n";
  for (double e = x0; e <= x1 + 1e-9; e += 1) {
    const double x = L + (e - x0) / (x1 - x0) * (W - L - R);
    o << "<line x1='" << x << "' y1='" << T << "' x2='" << x << "' y2='" << H - B
      << "' stroke='#ddd'/><text x='" << x << "' y='" << H - B + 18 << "' text-anchor='middle'>"
      << fmt(std::pow(10.0, e), 0) << "</text>\n";
  }
  for (double db = y0; db <= y1 + 1e-9; db += 5)
    o << "<line x1='" << L << "' y1='" << Y(db) << "' x2='" << W - R << "' y2='" << Y(db)
      << "' stroke='#ddd'/><text x='" << L - 8 << "' y='" << Y(db) + 4 << "' text-anchor='end'>"
      << db << "</text>\n";
  o << "<text x='" << (L + W - R) / 2 << "' y='" << H - 12
    << "' text-anchor='middle'>time, ms (log scale)</text>\n<text x='18' y='" << (T + H - B) / 2
    << "' transform='rotate(-90 18 " << (T + H - B) / 2
    << ")' text-anchor='middle'>PSNR against the converged image, dB</text>\n";
  for (std::size_t i = 0; i < all.size(); ++i) {
    const char* c = colors[i % 8];
    std::ostringstream pts;
    int n = 0;
    for (const Point& p : all[i].points)
      if (p.ms > 0.0 && std::isfinite(p.psnr)) {
        pts << X(p.ms) << "," << Y(p.psnr) << " ";
        ++n;
      }
    if (n >= 2)
      o << "<polyline fill='none' stroke='" << c << "' stroke-width='2' points='" << pts.str()
        << "'/>\n";
    for (const Point& p : all[i].points) {
      if (!(p.ms > 0.0)) continue;
      // An image equal to its reference (the exact mode) sits on the top edge.
      const bool exact = !std::isfinite(p.psnr);
      const double y = exact ? double(T) : Y(p.psnr);
      o << "<circle cx='" << X(p.ms) << "' cy='" << y << "' r='" << (exact ? 5 : 3) << "' fill='"
        << c << "'/>\n";
      if (exact)
        o << "<text x='" << X(p.ms) + 8 << "' y='" << y + 4 << "'>exact: the reference</text>\n";
    }
    const double ly = T + 10 + 18 * double(i);
    o << "<line x1='" << W - R + 15 << "' y1='" << ly << "' x2='" << W - R + 35 << "' y2='" << ly
      << "' stroke='" << c << "' stroke-width='2'/><text x='" << W - R + 40 << "' y='" << ly + 4
      << "'>" << all[i].name << "</text>\n";
  }
  o << "</svg>\n";
  std::ofstream(path) << o.str();
  std::printf("\nwrote %s\n", path.c_str());
}

// ---------------------------------------------------------------- studies

std::vector<Series> mode_study(int size, std::uint32_t max_passes) {
  std::vector<Series> all;
  {
    const Scene s = volumes_scene(size, {});
    const Image ref = reference_of(s, RenderMode::Exact, 1);
    all.push_back(convergence("A volumes+surface: exact", s, RenderMode::Exact, 1, ref));
    all.push_back(convergence("A volumes+surface: stochastic", s, RenderMode::Stochastic, max_passes, ref));
  }
  {
    const Scene s = particles_scene(size);
    const Image ref = reference_of(s, RenderMode::Hybrid, 4 * max_passes);
    all.push_back(convergence("B with particles: hybrid", s, RenderMode::Hybrid, max_passes, ref));
    all.push_back(convergence("B with particles: stochastic", s, RenderMode::Stochastic, max_passes, ref));
  }
  {
    const Scene s = demo_scene({size, size, 1});
    const Image ref = reference_of(s, RenderMode::Hybrid, 4 * max_passes);
    all.push_back(convergence("C demo: hybrid", s, RenderMode::Hybrid, max_passes, ref));
    all.push_back(convergence("C demo: stochastic", s, RenderMode::Stochastic, max_passes, ref));
  }
  return all;
}

std::vector<Series> parameter_study(int size) {
  std::vector<Series> all;
  {
    // Step size: against a step of 1/16 voxel.
    VolumeKnobs fine;
    fine.grid_step_voxels = 1.0f / 16.0f;
    const Image ref = reference_of(volumes_scene(size, fine), RenderMode::Exact, 1);
    Series s{"A exact: grid step (voxels)", {}};
    for (float step : {4.0f, 2.0f, 1.0f, 0.5f, 0.25f}) {
      VolumeKnobs k;
      k.grid_step_voxels = step;
      s.points.push_back(exact_point(volumes_scene(size, k), ref, "step " + fmt(step, 2)));
    }
    all.push_back(s);
  }
  {
    // Pre-integration table: against 4096 entries.
    VolumeKnobs fine;
    fine.preintegration_resolution = 4096;
    const Image ref = reference_of(volumes_scene(size, fine), RenderMode::Exact, 1);
    Series s{"A exact: pre-integration entries", {}};
    for (int n : {8, 16, 32, 64, 128, 256, 1024}) {
      VolumeKnobs k;
      k.preintegration_resolution = n;
      s.points.push_back(exact_point(volumes_scene(size, k), ref, std::to_string(n) + " entries"));
    }
    all.push_back(s);
  }
  {
    // Particle density: particle-based rendering of a grid volume (subpixel
    // level L, repetitions R) against its exact ray casting at the same step.
    const StructuredVolumeObject vol = marschner_lobb(32);
    const TransferFunction tf = band(ColorMapPreset::CoolWarm,
                                     {{0.0f, 0.0f}, {0.45f, 0.0f}, {0.5f, 0.3f}, {0.55f, 0.0f}, {1.0f, 0.3f}});
    Scene rc;
    VolumeRenderParams vp;
    vp.step_voxels = 0.5f;
    vp.transfer_function = tf;
    rc.add(make_object(vol), std::make_shared<RayCastingRenderer>(vp));
    rc.background = {0.1f, 0.1f, 0.15f, 1.0f};
    rc.camera = Camera::look_at_bounds(rc.bounds(), {0.35f, 0.45f, 1.0f}, size, size);
    RenderOptions ro;
    const Image ref = render(rc, ro).image;
    const float step = vol.spacing.x;  // one voxel: the opacity unit of the ray caster
    for (int level : {1, 2, 3}) {
      Series s{"particles: subpixel level " + std::to_string(level), {}};
      for (std::uint32_t reps : {1u, 4u, 16u, 64u}) {
        ParticleSamplingParams pp;
        pp.step = step;
        pp.repetitions = reps;
        pp.subpixel_level = float(level);
        const auto t0 = Clock::now();
        PointObject pts = cell_by_cell_sampling(ParticleSampler::Metropolis, vol, tf, rc.camera, pp);
        const double gen_ms = ms_since(t0);
        const std::size_t count = pts.positions.size();
        Scene ps;
        ParticleBasedRenderer::Params rp;
        rp.subpixel_level = level;
        ps.add(make_object(std::move(pts)), std::make_shared<ParticleBasedRenderer>(rp));
        ps.background = rc.background;
        ps.camera = rc.camera;
        RenderOptions o;
        o.passes = reps;
        o.force_passes = true;
        const RenderResult r = render(ps, o);
        s.points.push_back({gen_ms + r.stats.total_ms, psnr_db(r.image, ref),
                            "R " + std::to_string(reps) + ", " + std::to_string(count) + " particles"});
      }
      all.push_back(s);
    }
  }
  return all;
}

// ~n triangles on a torus about z.
PolygonObject big_torus(std::uint32_t nu, std::uint32_t nv) {
  PolygonObject m;
  m.positions = Array<glm::vec3>(std::size_t(nu) * nv);
  m.triangles = Array<glm::uvec3>(std::size_t(nu) * nv * 2);
  for (std::uint32_t a = 0; a < nu; ++a)
    for (std::uint32_t b = 0; b < nv; ++b) {
      const float u = 6.2831853f * float(a) / float(nu), v = 6.2831853f * float(b) / float(nv);
      const glm::vec3 ring(std::cos(u), std::sin(u), 0.0f);
      const std::size_t i = std::size_t(a) * nv + b;
      m.positions[i] = 1.4f * ring + 0.2f * (std::cos(v) * ring + glm::vec3(0, 0, std::sin(v)));
      const std::uint32_t i00 = a * nv + b, i10 = ((a + 1) % nu) * nv + b,
                          i01 = a * nv + (b + 1) % nv, i11 = ((a + 1) % nu) * nv + (b + 1) % nv;
      m.triangles[2 * i] = {i00, i10, i11};
      m.triangles[2 * i + 1] = {i00, i11, i01};
    }
  m.color = {255, 196, 92};
  m.opacity = 0.5f;
  return m;
}

void large_scene_study() {
  Scene s;
  VolumeRenderParams vp;
  vp.step_voxels = 1.0f;
  vp.transfer_function = band(ColorMapPreset::CoolWarm, {{0.0f, 0.0f}, {0.45f, 0.0f}, {0.5f, 0.3f}, {0.55f, 0.0f}});
  s.add(make_object(marschner_lobb(256)), std::make_shared<StochasticUniformGridRenderer>(vp), "grid 256^3");
  TetrahedraParams tp;
  tp.transfer_function = band(ColorMapPreset::Rainbow, {{0.0f, 0.0f}, {0.85f, 0.0f}, {0.9f, 0.5f}, {1.0f, 0.0f}});
  auto tets = structured_to_tetrahedra(marschner_lobb(60));
  const std::size_t tet_count = tets.cell_count();
  Node& t = s.add(make_object(std::move(tets)), std::make_shared<StochasticTetrahedraRenderer>(tp), "tets");
  t.xform = glm::translate(glm::mat4(1.0f), glm::vec3(0.6f, 0.4f, 0.3f));
  PolygonObject torus = big_torus(1000, 500);
  const std::size_t tri_count = torus.triangle_count();
  s.add(make_object(std::move(torus)), std::make_shared<StochasticPolygonRenderer>(), "torus");
  StochasticPointRenderer::Params sp;
  sp.point_size_px = 1.0f;
  s.add(make_object(ball_points(1000000, {-0.8f, -0.6f, 0.4f}, 0.5f, 7)),
        std::make_shared<StochasticPointRenderer>(sp), "particles");
  s.camera = Camera::look_at_bounds(s.bounds(), {1.0f, -1.6f, 0.9f}, 512, 512);
  s.camera.up = {0, 0, 1};
  std::printf("\n### Large fused scene: %zu tetrahedra, 256³ grid, %zu triangles, 1M particles, 512²\n\n"
              "| mode | threads | prepare ms | ms per pass (median of 4) |\n| --- | --- | --- | --- |\n",
              tet_count, tri_count);
  for (RenderMode mode : {RenderMode::Stochastic, RenderMode::Hybrid})
    for (int threads : {1, 2}) {
      RenderOptions o;
      o.mode = mode;
      o.passes = 4;
      o.threading.threads = threads;
      render(s, o);  // builds the caches (BVHs, adjacency), as a viewer's first frame
      const RenderResult r = render(s, o);
      std::vector<double> ms = r.stats.pass_ms;
      std::sort(ms.begin(), ms.end());
      std::printf("| %s | %d | %s | %s |\n", to_string(mode).c_str(), threads, fmt(r.stats.prepare_ms).c_str(),
                  fmt(0.5 * (ms[ms.size() / 2 - 1] + ms[ms.size() / 2])).c_str());
      std::fflush(stdout);
    }
}

}  // namespace

int main(int argc, char** argv) {
  std::string svg_dir = ".";
  int size = 128;
  std::uint32_t max_passes = 256;
  bool large = true;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "%s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--help" || a == "-h") {
      std::printf(
          "usage: tsubu_fused_study_bench [--svg-dir DIR] [--size N] [--max-passes N] [--skip-large]\n"
          "Error against time for each compositing mode and for step, pre-integration\n"
          "resolution and particle density; ms per pass of a large fused scene.\n");
      return 0;
    } else if (a == "--svg-dir") {
      svg_dir = value();
    } else if (a == "--size") {
      size = std::clamp(std::atoi(value().c_str()), 16, 2048);
    } else if (a == "--max-passes") {
      max_passes = std::uint32_t(std::clamp(std::atoi(value().c_str()), 1, 65536));
    } else if (a == "--skip-large") {
      large = false;
    } else {
      std::fprintf(stderr, "unknown argument %s (see --help)\n", a.c_str());
      return 2;
    }
  }
  std::printf("# Fused accuracy study: %s, %dx%d\n", tsubu::bench::cpu_model().c_str(), size, size);
  const auto modes = mode_study(size, max_passes);
  print_table("Modes: PSNR against time as passes grow", modes);
  write_svg(svg_dir + "/fused_accuracy_modes.svg", "Fused scenes: error against time per mode", modes);
  const auto params = parameter_study(size);
  print_table("Parameters: step, pre-integration resolution, particle density", params);
  write_svg(svg_dir + "/fused_accuracy_parameters.svg", "Error against time per parameter", params);
  if (large) large_scene_study();
  return 0;
}
