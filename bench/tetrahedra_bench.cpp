// Unstructured volume rendering: the Marschner-Lobb field on a 60^3 grid cut
// into 5 tetrahedra per cell (59^3 x 5 = 1,026,895 tetrahedra), 512x512, the
// VTK peers' transfer function and oblique view (bench/peers/vtk_common.py),
// camera turned 36 degrees about +z per frame.
//
// The bound: a ray crosses about 1.5 x 59 cells x ~2.4 tetrahedra per cell, so
// ~130 steps when it goes through the middle (~90 on average over the rays
// that hit); 512^2 pixels of which ~45% hit gives ~1.1e7 steps per frame. One
// step is three cross and dot products (~45 flops), a cell load, a node load
// and a neighbour load (two of them likely L2 misses on 1M cells = 48 MB),
// plus the segment's pre-integration (two cumulative-table reads, an expm1
// and a bilinear colour read). At ~15-25 ns per step on one core, a frame is
// ~0.15-0.3 s per core.
//
//   build/bench/tsubu_tetrahedra_bench --benchmark_repetitions=3
#include <cmath>

#include "render/tet_mesh.hpp"
#include "render/tet_packet.hpp"
#include "render/tet_walk.hpp"
#include "support/bench_util.hpp"
#include "tsubu/filter/analytic_volumes.hpp"
#include "tsubu/filter/structured_to_tetrahedra.hpp"
#include "tsubu/render/stochastic_tetrahedra_renderer.hpp"
#include "tsubu/render/tetrahedra_renderer.hpp"
#include "tsubu/scene/stochastic_rendering_compositor.hpp"

namespace {

using namespace tsubu;

const UnstructuredVolumeObject& mesh60() {
  static const UnstructuredVolumeObject v =
      structured_to_tetrahedra(marschner_lobb(60), TetrahedraSplit::Five);
  return v;
}

TransferFunction peer_tf() {
  return TransferFunction(
      {{0.0f, {0.0f, 0.0f, 0.6f}}, {0.5f, {0.1f, 0.9f, 0.2f}}, {1.0f, {1.0f, 0.1f, 0.0f}}},
      {{0.0f, 0.0f}, {0.4f, 0.0f}, {0.5f, 0.08f}, {0.6f, 0.0f}, {0.8f, 0.0f}, {1.0f, 0.5f}});
}

// Frame i of the rotating camera: the oblique start view, turned i x 36 degrees about +z.
Camera frame_camera(int i) {
  glm::vec3 d = glm::normalize(glm::vec3(1.0f, -1.6f, 0.9f));
  const float a = glm::radians(36.0f * float(i % 10));
  d = glm::vec3(std::cos(a) * d.x - std::sin(a) * d.y, std::sin(a) * d.x + std::cos(a) * d.y, d.z);
  Camera c = Camera::look_at_bounds(Bounds{glm::vec3(-1.0f), glm::vec3(1.0f)}, d, 512, 512);
  c.up = {0, 0, 1};
  return c;
}

double process_cpu_ms() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return 1e3 * double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-3 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

std::shared_ptr<const Object> object60() {
  static const auto o = make_object(mesh60());
  return o;
}

template <class R>
void render_frames(benchmark::State& state, std::shared_ptr<const Renderer> r,
                   std::uint32_t passes = 1) {
  Scene scene;
  scene.add(object60(), r);
  scene.background = {0.1f, 0.1f, 0.15f, 1.0f};
  RenderOptions opt;
  opt.mode = RenderMode::Stochastic;  // each renderer's own path, not fused
  opt.passes = passes;
  opt.force_passes = true;
  opt.threading.threads = int(state.range(0));
  scene.camera = frame_camera(0);
  render(scene, opt);  // prepares and caches the mesh: untimed, as the peers' first frame
  int frame = 1;
  const double cpu0 = process_cpu_ms();
  double prepare_ms = 0.0, pass_ms = 0.0;
  for (auto _ : state) {
    scene.camera = frame_camera(frame++);
    RenderResult res = render(scene, opt);
    benchmark::DoNotOptimize(res.image.color.data());
    prepare_ms += res.stats.prepare_ms;
    for (double ms : res.stats.pass_ms) pass_ms += ms;
  }
  // Wall time of the preparation (with the shared walk) and of one pass.
  state.counters["prepare_ms"] = prepare_ms / double(state.iterations());
  state.counters["pass_ms"] = pass_ms / double(state.iterations()) / double(passes);
  // CPU time of every thread of the process: the per-core cost on a shared,
  // loaded machine, where wall time depends on the other jobs.
  state.counters["process_cpu_ms"] = (process_cpu_ms() - cpu0) / double(state.iterations());
  state.counters["tets"] = double(mesh60().cell_count());
  state.counters["peak_MiB"] = tsubu::bench::peak_rss_mib();
  state.counters["passes"] = double(passes);
  state.counters["cpu_ms_per_pass"] =
      (process_cpu_ms() - cpu0) / double(state.iterations()) / double(passes);
}

void BM_TetrahedraExactFrame(benchmark::State& state) {
  TetrahedraRenderer::Params p;
  p.transfer_function = peer_tf();
  p.morton_order = state.range(1) != 0;
  render_frames<TetrahedraRenderer>(state, std::make_shared<TetrahedraRenderer>(p));
}
BENCHMARK(BM_TetrahedraExactFrame)
    ->ArgsProduct({{1, 2}, {0, 1}})
    ->ArgNames({"threads", "morton"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(10);

void BM_TetrahedraStochasticPass(benchmark::State& state) {
  StochasticTetrahedraRenderer::Params p;
  p.transfer_function = peer_tf();
  p.morton_order = state.range(1) != 0;
  render_frames<StochasticTetrahedraRenderer>(state,
                                              std::make_shared<StochasticTetrahedraRenderer>(p));
}
BENCHMARK(BM_TetrahedraStochasticPass)
    ->ArgsProduct({{1, 2}, {0, 1}})
    ->ArgNames({"threads", "morton"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(10);

// Many passes per frame: one walk per pixel shared by all of them (share 1)
// against a walk per pass (share 0), in the same run. ms_per_pass = frame / passes.
void BM_TetrahedraStochasticPasses(benchmark::State& state) {
  StochasticTetrahedraRenderer::Params p;
  p.transfer_function = peer_tf();
  p.share_walk = state.range(2) != 0;
  render_frames<StochasticTetrahedraRenderer>(
      state, std::make_shared<StochasticTetrahedraRenderer>(p), std::uint32_t(state.range(1)));
}
BENCHMARK(BM_TetrahedraStochasticPasses)
    ->ArgsProduct({{1, 2}, {16, 64}, {1}})
    ->Args({1, 16, 0})
    ->Args({2, 16, 0})
    ->ArgNames({"threads", "passes", "share"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(3);

// Preparation: cut, weld, order, adjacency, boundary BVH; memory per tetrahedron.
void BM_TetrahedraPrepare(benchmark::State& state) {
  std::shared_ptr<const detail::TetMesh> m;
  for (auto _ : state) {
    m = detail::prepare_tet_mesh(mesh60(), {state.range(0) != 0});
    benchmark::DoNotOptimize(m.get());
  }
  state.counters["tets"] = double(m->cell_count());
  state.counters["bytes_per_tet"] = double(m->memory_bytes()) / double(m->cell_count());
  state.counters["boundary_faces"] = double(m->boundary_codes.size());
  state.counters["adjacency_ms"] = m->timings.adjacency_ms;
  state.counters["bvh_ms"] = m->timings.bvh_ms;
  state.counters["weld_ms"] = m->timings.weld_ms;
  state.counters["order_ms"] = m->timings.order_ms;
  state.counters["decompose_ms"] = m->timings.decompose_ms;
}
BENCHMARK(BM_TetrahedraPrepare)
    ->Arg(0)
    ->Arg(1)
    ->ArgName("morton")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(3);

// The walk alone on one core: cell steps per second (every pixel of frame 0).
void BM_TetrahedraWalkSteps(benchmark::State& state) {
  const auto m = detail::prepare_tet_mesh(mesh60(), {state.range(0) != 0});
  const CameraFrame cam(frame_camera(0));
  const glm::vec3 o(glm::dvec3(cam.eye) - m->origin);
  std::uint64_t steps = 0, segments = 0, rays = 0, hits = 0;
  for (auto _ : state) {
    for (int y = 0; y < cam.height; ++y)
      for (int x = 0; x < cam.width; ++x) {
        const Ray r = cam.ray(float(x) + 0.5f, float(y) + 0.5f);
        detail::WalkCounters c;
        float sum = 0.0f;
        detail::TetWalker(*m, o, r.direction)
            .walk(
                0.0f, INFINITY, {},
                [&](const detail::TetSegment& s) {
                  sum += s.v1;
                  ++segments;
                  return true;
                },
                &c);
        benchmark::DoNotOptimize(sum);
        steps += c.steps;
        hits += c.entries > 0;
        ++rays;
      }
  }
  state.counters["steps/s"] = benchmark::Counter(double(steps), benchmark::Counter::kIsRate);
  state.counters["segments/s"] = benchmark::Counter(double(segments), benchmark::Counter::kIsRate);
  state.counters["steps_per_hit_ray"] = double(steps) / double(std::max<std::uint64_t>(hits, 1));
  state.counters["hit_fraction"] = double(hits) / double(rays);
  state.counters["steps_per_frame"] = double(steps) / double(state.iterations());
}
BENCHMARK(BM_TetrahedraWalkSteps)
    ->Arg(0)
    ->Arg(1)
    ->ArgName("morton")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(3);

// The same walk as the frames run it: rays in lanes (walk_rays_in_lanes;
// lanes:4, four in SSE2/VEX, or lanes:8, eight in AVX2, four without it),
// every pixel of frame 0 in row order, on one core. Counts segments, which
// BM_TetrahedraWalkSteps reports too: a ray makes one segment per cell it
// crosses.
template <int Lanes>
void walk_lanes(benchmark::State& state) {
  const auto m = detail::prepare_tet_mesh(mesh60(), {false});
  const CameraFrame cam(frame_camera(0));
  const glm::vec3 o(glm::dvec3(cam.eye) - m->origin);
  const int w = cam.width, n = cam.width * cam.height;
  std::uint64_t segments = 0, hits = 0;
  for (auto _ : state) {
    float sum[Lanes] = {};
    bool hit[Lanes] = {};
    detail::EntryHint hint;
    detail::walk_rays_in_lanes<Lanes>(
        *m, n,
        [&](int lane, int i, detail::TetRayStart& r) {
          r.o = o;
          r.d = cam.ray(float(i % w) + 0.5f, float(i / w) + 0.5f).direction;
          hit[lane] = false;
          return true;
        },
        [&](int lane, const detail::TetSegment& s) {
          sum[lane] += s.v1;
          hit[lane] = true;
          ++segments;
          return true;
        },
        [&](int lane, int) { hits += hit[lane]; }, &hint);
    benchmark::DoNotOptimize(sum);
  }
  state.counters["segments/s"] = benchmark::Counter(double(segments), benchmark::Counter::kIsRate);
  state.counters["segments_per_frame"] = double(segments) / double(state.iterations());
  state.counters["hit_fraction"] = double(hits) / double(state.iterations()) / double(n);
}
void BM_TetrahedraWalkLanes(benchmark::State& state) {
  if (state.range(0) == 4)
    walk_lanes<4>(state);
  else
    walk_lanes<detail::kTetWideLanes>(state);
}
BENCHMARK(BM_TetrahedraWalkLanes)
    ->Arg(4)
    ->Arg(detail::kTetWideLanes)
    ->ArgName("lanes")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(3);

}  // namespace
