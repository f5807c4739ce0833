// Structured-volume ray casting: the VTK peer's scene (bench/peers/vtk_volume.py)
// and the KVS peer's MRI volume, with a roofline of bare trilinear fetches.
//
// Scene (support/volume_scene.hpp): Marschner-Lobb 256³ float, 512x512, step 1
// voxel, the peer's transfer function and view, 10 frames each turned 36° about
// +z (one untimed frame first, as the peer). Unshaded and shaded, 1 and 2 threads; a
// stochastic pass against an exact frame; the MRI volume (301x370x316 u8 at
// unit spacing, step 0.5, KVS's default transfer function) at 16 stochastic
// passes. See docs/structured_volumes.md for the figures and the commands.
//
// Counters: the Time column is wall ms per frame (per 16 passes for
// BM_MriStochastic16), CPU the main thread's; "samples" is the nominal
// sample count of the frame (every step of every ray inside the box, before
// skipping and termination), so samples/s/core compares kernels doing the
// same job in different ways.
#include <cmath>
#include <cstdio>
#include <fstream>

#include "render/bricked_grid.hpp"
#include "render/march_values.hpp"
#include "render/volume_sampler.hpp"
#include "render/volume_simd.hpp"
#include "support/bench_util.hpp"
#include "support/volume_scene.hpp"
#include "tsubu/core/parallel.hpp"
#include "tsubu/filter/analytic_volumes.hpp"
#include "tsubu/render/ray_casting_renderer.hpp"
#include "tsubu/render/stochastic_uniform_grid_renderer.hpp"
#include "tsubu/scene/stochastic_rendering_compositor.hpp"

namespace {

using namespace tsubu;
using namespace tsubu::bench;

constexpr int kSize = kVolumeImageSize;
constexpr int kFrames = 10;

// The MRI volume, or null when the file is absent.
std::shared_ptr<const Object> mri_object() {
  static std::shared_ptr<const Object> o = [] {
    std::ifstream in(TSUBU_BENCH_DATA_DIR "/ch2better_301x370x316_u8.raw", std::ios::binary);
    if (!in) return std::shared_ptr<const Object>();
    StructuredVolumeObject v;
    v.dims = {301, 370, 316};
    Array<std::uint8_t> a(v.node_count());
    in.read(reinterpret_cast<char*>(a.data()), std::streamsize(a.size()));
    if (!in) return std::shared_ptr<const Object>();
    v.values = a;
    return make_object(std::move(v));
  }();
  return o;
}

Scene make_scene(std::shared_ptr<const Object> obj, std::shared_ptr<const Renderer> r) {
  return make_volume_scene(std::move(obj), std::move(r));
}

// Nominal samples of a frame: ceil(path length / step) for every pixel's ray.
double nominal_samples(const Bounds& box, const Camera& cam, float step_world) {
  const CameraFrame cf(cam);
  double n = 0.0;
  for (int y = 0; y < cam.height; ++y)
    for (int x = 0; x < cam.width; ++x) {
      float t0, t1;
      if (clip_ray_to_box(cf.ray(x + 0.5f, y + 0.5f), box, t0, t1))
        n += std::ceil((t1 - t0) / step_world);
    }
  return n;
}

void report(benchmark::State& state, double samples_per_frame, int threads) {
  const double frames = double(state.iterations());
  state.counters["Msamples/s/core"] =
      benchmark::Counter(samples_per_frame * frames * 1e-6 / threads, benchmark::Counter::kIsRate);
  state.counters["Msamples/frame"] = samples_per_frame * 1e-6;
  state.counters["peak_MiB"] = tsubu::bench::peak_rss_mib();
}

// Renders frames 1..10 (frame 0 untimed, as the peer), `passes` passes each.
void run_frames(benchmark::State& state, Scene scene, std::uint32_t passes, int threads,
                float step_world) {
  RenderOptions opt;
  opt.mode = RenderMode::Stochastic;  // each renderer's own path, not fused
  opt.passes = passes;
  opt.threading.threads = threads;
  set_frame(scene, 0);
  render(scene, opt);  // warm-up: macro-cells built, pages touched
  double samples = 0.0;
  int f = 0;
  for (auto _ : state) {
    state.PauseTiming();
    set_frame(scene, 1 + f % kFrames);
    state.ResumeTiming();
    RenderResult r = render(scene, opt);
    benchmark::DoNotOptimize(r.image.color.data());
    state.PauseTiming();
    samples += nominal_samples(scene.bounds(), scene.camera, step_world);
    ++f;
    state.ResumeTiming();
  }
  report(state, samples / double(f) * double(passes), threads);
}

// simd:0 forces the scalar march (the same bytes; detail::set_volume_simd),
// so both paths are measured in one run.
void BM_VolumeExact(benchmark::State& state) {
  const bool shaded = state.range(0) != 0;
  const int threads = int(state.range(1));
  const float step = 1.0f;
  detail::set_volume_simd(state.range(2) != 0);
  run_frames(
      state,
      make_scene(ml256_object(), std::make_shared<RayCastingRenderer>(ml_params(shaded, step))), 1,
      threads, step * ml256().spacing.x);
  detail::set_volume_simd(true);
}
BENCHMARK(BM_VolumeExact)
    ->ArgsProduct({{0, 1}, {1, 2}, {1, 0}})
    ->ArgNames({"shaded", "threads", "simd"})
    ->Iterations(kFrames)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// Exact frames (SIMD march) with the volume's values as given (layout:0), in
// the padded layout (layout:1, VolumeLayout: one cache line more per slice)
// and in bricks (layout:2, VolumeLayout::Bricked: unshaded only; shaded it is
// the padded layout); the copy is made in the untimed first frame, so that
// what a layout gains is a ratio within one run.
void BM_VolumeLayout(benchmark::State& state) {
  VolumeRenderParams p = ml_params(state.range(0) != 0, 1.0f);
  constexpr VolumeLayout kLayouts[] = {VolumeLayout::AsGiven, VolumeLayout::Padded,
                                       VolumeLayout::Bricked};
  p.layout = kLayouts[state.range(2)];
  run_frames(state, make_scene(ml256_object(), std::make_shared<RayCastingRenderer>(p)), 1,
             int(state.range(1)), ml256().spacing.x);
}
BENCHMARK(BM_VolumeLayout)
    ->ArgsProduct({{0, 1}, {1, 2}, {0, 1, 2}})
    ->ArgNames({"shaded", "threads", "layout"})
    ->Iterations(kFrames)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// Shaded exact frames with each VolumeGradient, SIMD march (the node
// gradients are built in the untimed first frame).
void BM_VolumeShadedGradient(benchmark::State& state) {
  VolumeRenderParams p = ml_params(true, 1.0f);
  p.gradient =
      state.range(0) != 0 ? VolumeGradient::NodeDifferences : VolumeGradient::SampleDifferences;
  run_frames(state, make_scene(ml256_object(), std::make_shared<RayCastingRenderer>(p)), 1,
             int(state.range(1)), ml256().spacing.x);
}
BENCHMARK(BM_VolumeShadedGradient)
    ->ArgsProduct({{0, 1}, {1, 2}})
    ->ArgNames({"node_gradients", "threads"})
    ->Iterations(kFrames)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_VolumeStochasticPass(benchmark::State& state) {
  const bool shaded = state.range(0) != 0;
  const int threads = int(state.range(1));
  run_frames(state,
             make_scene(ml256_object(),
                        std::make_shared<StochasticUniformGridRenderer>(ml_params(shaded, 1.0f))),
             1, threads, ml256().spacing.x);
}
BENCHMARK(BM_VolumeStochasticPass)
    ->ArgsProduct({{0, 1}, {1, 2}})
    ->ArgNames({"shaded", "threads"})
    ->Iterations(kFrames)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// KVS's MRI case: 16 stochastic passes of the 301x370x316 u8 volume at 512²,
// step 0.5, KVS's default transfer function (rainbow, linear opacity ramp over
// the data's range).
void BM_MriStochastic16(benchmark::State& state) {
  const int threads = int(state.range(0));
  auto obj = mri_object();
  if (!obj) {
    state.SkipWithError("MRI volume not found: run bench/fetch_data.sh");
    return;
  }
  VolumeRenderParams p;
  p.step_voxels = 0.5f;
  p.share_march = state.range(1) != 0;
  run_frames(state, make_scene(obj, std::make_shared<StochasticUniformGridRenderer>(p)), 16,
             threads, 0.5f);
}
BENCHMARK(BM_MriStochastic16)
    ->ArgsProduct({{1, 2}, {0, 1}})
    ->ArgNames({"threads", "share"})
    ->Iterations(4)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_MriExact(benchmark::State& state) {
  const int threads = int(state.range(0));
  auto obj = mri_object();
  if (!obj) {
    state.SkipWithError("MRI volume not found: run bench/fetch_data.sh");
    return;
  }
  VolumeRenderParams p;
  p.step_voxels = 0.5f;
  detail::set_volume_simd(state.range(1) != 0);
  run_frames(state, make_scene(obj, std::make_shared<RayCastingRenderer>(p)), 1, threads, 0.5f);
  detail::set_volume_simd(true);
}
BENCHMARK(BM_MriExact)
    ->ArgsProduct({{2}, {1, 0}})
    ->ArgNames({"threads", "simd"})
    ->Iterations(kFrames)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The roofline: the same rays and steps as BM_VolumeExact, but every sample is
// a bare trilinear fetch summed into the pixel (no transfer function, no
// compositing, no skipping, no termination). samples/s/core here bounds what
// the full kernel can reach when it visits every sample.
void BM_TrilinearFetch(benchmark::State& state) {
  const int threads = int(state.range(0));
  // layout: 0 the array as given, 1 bricked (BrickedSampler), 2 padded
  // (VolumeLayout::Padded, the renderer's default for this volume).
  const bool bricked = state.range(1) == 1;
  const StructuredVolumeObject& v = ml256();
  const glm::ivec3 dims(v.dims);
  const detail::NodeStrides padded = detail::padded_strides(dims, sizeof(float));
  const auto copy =
      state.range(1) == 2 ? std::make_unique<detail::MarchValues>(v, padded, Threading{}) : nullptr;
  const detail::GridSampler<float> grid =
      copy ? detail::GridSampler<float>(copy->data<float>(), dims, padded.y, padded.z)
           : detail::GridSampler<float>(v.values.get_if<float>()->data(), dims);
  const auto bricks = detail::build_bricked(v.values.get_if<float>()->data(), dims, Threading{});
  const detail::BrickedSampler<float> bs(*bricks);
  const Bounds box = v.bounds();
  const float ds = v.spacing.x;
  std::vector<float> image(std::size_t(kSize) * kSize);
  double samples = 0.0;
  int f = 0;
  for (auto _ : state) {
    const Camera cam = frame_camera(box, 1 + f % kFrames);
    const CameraFrame cf(cam);
    const TileGrid tiles{kSize, kSize, 16};
    parallel_for_tiles(tiles, Threading{threads}, [&](const Tile& t) {
      for (int y = t.y0; y < t.y1; ++y)
        for (int x = t.x0; x < t.x1; ++x) {
          const Ray r = cf.ray(x + 0.5f, y + 0.5f);
          float t0, t1;
          float sum = 0.0f;
          if (clip_ray_to_box(r, box, t0, t1)) {
            const glm::vec3 o = (r.origin - v.origin) / v.spacing, d = r.direction / v.spacing;
            const int n = int(std::ceil((t1 - t0) / ds));
            if (bricked)
              for (int k = 0; k < n; ++k)
                sum += bs.value(grid.locate(o + (t0 + (float(k) + 0.5f) * ds) * d));
            else
              for (int k = 0; k < n; ++k) sum += grid.sample(o + (t0 + (float(k) + 0.5f) * ds) * d);
          }
          image[std::size_t(y) * kSize + x] = sum;
        }
    });
    benchmark::DoNotOptimize(image.data());
    state.PauseTiming();
    samples += nominal_samples(box, cam, ds);
    ++f;
    state.ResumeTiming();
  }
  report(state, samples / double(f), threads);
}
BENCHMARK(BM_TrilinearFetch)
    ->ArgsProduct({{1, 2}, {0, 1, 2}})
    ->ArgNames({"threads", "layout"})
    ->Iterations(kFrames)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The macro-cell size (VolumeRenderParams::macro_cell_voxels) on the ML frames
// (unshaded, shaded) and the MRI exact frame, one thread: the images do not
// depend on it (skipping only leaves out zero-opacity samples), the time does.
void BM_VolumeMacroCells(benchmark::State& state) {
  const int scene_kind = int(state.range(0));
  VolumeRenderParams p;
  std::shared_ptr<const Object> obj;
  float ds = ml256().spacing.x;
  if (scene_kind < 2) {
    p = ml_params(scene_kind == 1, 1.0f);
    obj = ml256_object();
  } else {
    obj = mri_object();
    if (!obj) {
      state.SkipWithError("MRI volume not found: run bench/fetch_data.sh");
      return;
    }
    p.step_voxels = 0.5f;
    ds = 0.5f;
  }
  p.macro_cell_voxels = int(state.range(1));
  run_frames(state, make_scene(obj, std::make_shared<RayCastingRenderer>(p)), 1, 1, ds);
}
BENCHMARK(BM_VolumeMacroCells)
    ->ArgsProduct({{0, 1, 2}, {0, 4, 8, 16, 32}})  // 0: the automatic size
    ->ArgNames({"scene", "voxels"})
    ->Iterations(kFrames)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
