// Point splatting: splats/s at 512x512 for 1M and 10M points, 1 and 2 threads.
//
// The bound: each splat projects one point (a few dozen flops), bins it (two
// passes over the ids) and writes about one pixel (a depth compare and a 16-byte
// store into an L2-resident tile). At ~1 ns per step a core does on the order of
// 10^8 splats/s; 1-pixel splats make binning the larger share.
#include <cmath>

#include "support/bench_util.hpp"
#include "tsubu/core/random.hpp"
#include "tsubu/render/stochastic_point_renderer.hpp"
#include "tsubu/scene/stochastic_rendering_compositor.hpp"

namespace {

using namespace tsubu;

std::shared_ptr<const Object> cloud(std::size_t n) {
  PointObject p;
  p.positions = Array<glm::vec3>(n);
  p.colors = Array<glm::u8vec3>(n);
  for (std::size_t i = 0; i < n; ++i) {
    // A deterministic filled ball: three hashed coordinates, rejection-free.
    const float u = to_unit_float(mix64(3 * i + 1)), v = to_unit_float(mix64(3 * i + 2)),
                w = to_unit_float(mix64(3 * i + 3));
    const float r = std::cbrt(u), th = 6.2831853f * v, z = 2.0f * w - 1.0f;
    const float s = std::sqrt(std::max(0.0f, 1.0f - z * z));
    p.positions[i] = r * glm::vec3(s * std::cos(th), s * std::sin(th), z);
    p.colors[i] = glm::u8vec3(40 + (i % 200), 120, 200);
  }
  return make_object(std::move(p));
}

void BM_PointSplat(benchmark::State& state) {
  const std::size_t n = std::size_t(state.range(0));
  const int threads = int(state.range(1));
  static std::shared_ptr<const Object> objects[2];
  auto& obj = objects[n > 2000000 ? 1 : 0];
  if (!obj) obj = cloud(n);
  Scene scene;
  StochasticPointRenderer::Params params;
  params.point_size_px = 1.0f;
  scene.add(obj, std::make_shared<StochasticPointRenderer>(params));
  scene.camera = Camera::look_at_bounds(scene.bounds(), {0, 0, 1}, 512, 512);
  RenderOptions opt;
  opt.mode = RenderMode::Stochastic;  // each renderer's own path, not fused
  opt.passes = 1;
  opt.threading.threads = threads;
  double prepare_ms = 0.0, pass_ms = 0.0;
  for (auto _ : state) {
    RenderResult r = render(scene, opt);
    benchmark::DoNotOptimize(r.image.color.data());
    prepare_ms += r.stats.prepare_ms;
    pass_ms += r.stats.pass_ms.empty() ? 0.0 : r.stats.pass_ms[0];
  }
  // Where the time goes: projection + binning (prepare) against splatting (the pass).
  state.counters["prepare_ms"] = prepare_ms / double(state.iterations());
  state.counters["splat_ms"] = pass_ms / double(state.iterations());
  state.counters["splats/s"] =
      benchmark::Counter(double(n) * double(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["threads"] = threads;
  state.counters["peak_MiB"] = tsubu::bench::peak_rss_mib();
}
BENCHMARK(BM_PointSplat)
    ->ArgsProduct({{1000000, 10000000}, {1, 2}})
    ->ArgNames({"points", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()  // CPU time of all threads: less sensitive to a loaded machine
    ->UseRealTime();

}  // namespace
