// Accuracy versus cost of particle-based volume rendering (docs/particles.md).
//
// BM_Convergence: a 64^3 Marschner-Lobb volume at 256^2, R particle sets and
// R passes, against a 512-pass reference of the exact (rejection) sampler made
// in 16 batches of 32 sets with their own seeds. Reports RMSE and PSNR, the
// particles of one set, generation and rendering time. The Uniform and
// Metropolis rows converge to their own images: their error floor against
// the rejection reference is their bias.
// BM_Slab: a constant-opacity slab seen face-on against the exact ray-caster
// value 1 - (1 - alpha)^(T / dt): error of the particle model itself.
#include <chrono>
#include <cmath>

#include "support/bench_util.hpp"
#include "tsubu/filter/analytic_volumes.hpp"
#include "tsubu/mapper/cell_by_cell_sampling.hpp"
#include "tsubu/render/particle_based_renderer.hpp"
#include "tsubu/scene/stochastic_rendering_compositor.hpp"

namespace {

using namespace tsubu;
using Clock = std::chrono::steady_clock;

double ms(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

struct Setup {
  StructuredVolumeObject volume = marschner_lobb(64);
  TransferFunction tf;
  Camera camera;
  Setup() {
    tf = TransferFunction::preset(ColorMapPreset::Viridis);
    tf.set_opacities({{0.0f, 0.0f}, {0.45f, 0.0f}, {0.6f, 0.4f}, {0.8f, 0.0f}, {1.0f, 0.0f}});
    camera = Camera::look_at_bounds(volume.bounds(), {0.4f, 0.5f, 1.0f}, 256, 256);
  }
};
const Setup& setup() {
  static const Setup s;
  return s;
}

struct Run {
  Image image;
  std::size_t particles_per_set = 0;
  double gen_ms = 0.0, render_ms = 0.0;
};

Run run(ParticleSampler sampler, std::uint32_t sets, std::uint64_t seed) {
  const Setup& s = setup();
  ParticleSamplingParams p;
  p.step = s.volume.spacing.x;
  p.repetitions = sets;
  p.seed = seed;
  const auto t0 = Clock::now();
  PointObject points = cell_by_cell_sampling(sampler, s.volume, s.tf, s.camera, p);
  const auto t1 = Clock::now();
  Run r;
  r.particles_per_set = points.point_count() / sets;
  Scene scene;
  scene.add(make_object(std::move(points)), std::make_shared<ParticleBasedRenderer>());
  scene.camera = s.camera;
  RenderOptions o;
  o.mode = RenderMode::Stochastic;  // each renderer's own path, not fused
  o.passes = sets;
  const auto t2 = Clock::now();
  r.image = render(scene, o).image;
  r.gen_ms = ms(t0, t1);
  r.render_ms = ms(t2, Clock::now());
  return r;
}

const Image& reference() {
  static const Image ref = [] {
    Image sum;
    const int batches = 16;
    for (int b = 0; b < batches; ++b) {
      Image img = run(ParticleSampler::Rejection, 32, 100000 + b).image;
      if (b == 0)
        sum = img;
      else
        for (std::size_t i = 0; i < img.color.size(); ++i) sum.color[i] += img.color[i];
    }
    for (auto& c : sum.color) c /= float(batches);
    return sum;
  }();
  return ref;
}

double rmse(const Image& a, const Image& b) { return std::sqrt(mse_rgb(a, b)); }

void BM_Convergence(benchmark::State& state) {
  const auto sampler = ParticleSampler(state.range(0));
  const auto sets = std::uint32_t(state.range(1));
  const Image& ref = reference();
  Run r;
  for (auto _ : state) r = run(sampler, sets, 1);
  const double e = rmse(r.image, ref);
  state.counters["rmse"] = e;
  state.counters["psnr_dB"] = e > 0.0 ? 20.0 * std::log10(1.0 / e) : 999.0;
  state.counters["particles_per_set"] = double(r.particles_per_set);
  state.counters["gen_ms"] = r.gen_ms;
  state.counters["render_ms"] = r.render_ms;
}
BENCHMARK(BM_Convergence)
    ->ArgsProduct({{int(ParticleSampler::Uniform), int(ParticleSampler::Metropolis),
                    int(ParticleSampler::Rejection)},
                   {1, 4, 16, 64}})
    ->ArgNames({"sampler", "passes"})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_Slab(benchmark::State& state) {
  const float alpha = float(state.range(0)) / 100.0f;
  const auto passes = std::uint32_t(state.range(1));
  StructuredVolumeObject v;
  v.dims = {9, 9, 3};
  v.origin = {-1, -1, -0.2f};
  v.spacing = {0.25f, 0.25f, 0.2f};
  v.values = Array<float>(v.node_count(), 0.5f);
  v.value_range = ValueRange{0.0, 1.0};
  Camera cam;
  cam.eye = {0, 0, 8};
  cam.width = cam.height = 128;
  TransferFunction tf;
  tf.set_constant_opacity(alpha);
  tf.set_colors({{0.0f, {1, 1, 1}}, {1.0f, {1, 1, 1}}});
  ParticleSamplingParams p;
  p.step = 0.1f;
  p.repetitions = passes;
  double mean = 0.0;
  for (auto _ : state) {
    Scene s;
    s.add(make_object(cell_by_cell_sampling(ParticleSampler::Uniform, v, tf, cam, p)),
          std::make_shared<ParticleBasedRenderer>());
    s.camera = cam;
    RenderOptions o;
    o.mode = RenderMode::Stochastic;  // each renderer's own path, not fused
    o.passes = passes;
    const Image img = render(s, o).image;
    const CameraFrame f(cam);
    const glm::vec3 c0 = f.project({-0.8f, 0.8f, 0}), c1 = f.project({0.8f, -0.8f, 0});
    double sum = 0.0;
    int n = 0;
    for (int y = int(c0.y); y < int(c1.y); ++y)
      for (int x = int(c0.x); x < int(c1.x); ++x, ++n) sum += img.color[y * 128 + x].r;
    mean = sum / n;
  }
  const double exact = 1.0 - std::pow(1.0 - alpha, 0.4 / 0.1);
  state.counters["exact"] = exact;
  state.counters["particles"] = mean;
  state.counters["bias"] = mean - exact;
}
BENCHMARK(BM_Slab)
    ->ArgsProduct({{5, 20, 50, 90}, {256}})
    ->ArgNames({"alpha_pct", "passes"})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

}  // namespace
