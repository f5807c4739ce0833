// Particle generation and particle splatting: particles/s, bytes per particle,
// 1 and 2 threads (docs/particles.md has the figures and the KVS peer's).
//
// BM_GenerateMRI   the 301x370x316 u8 MRI volume (unit spacing), step 0.5,
//                  512^2 camera, KVS's default linear opacity ramp; the three
//                  samplers. Skipped when bench/data (bench/fetch_data.sh) has no MRI volume.
// BM_BareFill      the floor under BM_GenerateMRI: 8.48 M particles written
//                  once into fresh arrays, with 0, 1 or 3 hashes per particle.
// BM_GenerateML    a 256^3 float Marschner-Lobb grid, uniform sampling.
// BM_GenerateDense a 64^3 Marschner-Lobb grid at subpixel level 4: tens of
//                  particles per cell, so the per-particle cost shows.
// BM_GenerateTets  1.3 M tetrahedra (60^3 cubes x 6) with Marschner-Lobb
//                  values, Metropolis and layered.
// BM_GenerateTetsKvsCount  the same mesh, Metropolis, at a step giving
//                  5.6 M particles (KVS made 8.45 M on its 1.26 M-tet mesh).
// BM_SplatMRI      ParticleBasedRenderer drawing the MRI particles at 512^2,
//                  one pass, end to end (render()): prepare, the splat into
//                  the threads' buffers, every tile's merge and the image.
// BM_SplatLoopMRI  the same frame in parts: prepare and begin_pass (the
//                  splat) and the tile loop alone (render_tile over every tile:
//                  merge and colour).
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>

#include "support/bench_util.hpp"
#include "tsubu/core/parallel.hpp"
#include "tsubu/core/random.hpp"
#include "tsubu/filter/analytic_volumes.hpp"
#include "tsubu/mapper/cell_by_cell_sampling.hpp"
#include "tsubu/render/particle_based_renderer.hpp"
#include "tsubu/scene/stochastic_rendering_compositor.hpp"

namespace {

using namespace tsubu;

constexpr const char* kMri = TSUBU_BENCH_DATA_DIR "/ch2better_301x370x316_u8.raw";

const StructuredVolumeObject* mri() {
  static const StructuredVolumeObject* v = []() -> const StructuredVolumeObject* {
    std::ifstream in(kMri, std::ios::binary);
    if (!in) return nullptr;
    auto* out = new StructuredVolumeObject;
    out->dims = {301, 370, 316};
    Array<std::uint8_t> values(out->node_count());
    in.read(reinterpret_cast<char*>(values.data()), std::streamsize(values.size()));
    if (!in) return nullptr;
    out->values = values;
    return out;
  }();
  return v;
}

TransferFunction ramp() {
  // KVS's default: rainbow colours, opacity rising linearly over the range.
  return TransferFunction::preset(ColorMapPreset::Rainbow);
}

double bytes_per_particle(const PointObject& p) {
  const double n = double(std::max<std::size_t>(p.point_count(), 1));
  return (double(p.positions.size()) * sizeof(glm::vec3) + double(p.colors.size()) * 3.0 +
          double(p.packed_normals.size()) * 4.0 + double(p.normals.size()) * 12.0 +
          double(p.packed_color_normals.size()) * 4.0 + double(p.set_offsets.size()) * 8.0) /
         n;
}

// A hash of the output's bytes, so that two libraries timed one after the
// other can be seen to make the same particles (outside the timed loop).
template <class T>
std::uint64_t hash_bytes(std::uint64_t h, const Array<T>& a) {
  const auto* b = reinterpret_cast<const unsigned char*>(a.data());
  const std::size_t n = a.size() * sizeof(T);
  std::size_t i = 0;
  for (; i + 8 <= n; i += 8) {
    std::uint64_t w;
    std::memcpy(&w, b + i, 8);
    h = (h ^ w) * 0x100000001b3ULL;
  }
  for (; i < n; ++i) h = (h ^ b[i]) * 0x100000001b3ULL;
  return h;
}

void report(benchmark::State& state, const PointObject& p) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  h = hash_bytes(h, p.positions);
  h = hash_bytes(h, p.colors);
  h = hash_bytes(h, p.packed_normals);
  h = hash_bytes(h, p.packed_color_normals);
  h = hash_bytes(h, p.set_offsets);
  state.counters["bytes_hash"] = double((h ^ (h >> 32)) & 0xffffffu);
  state.counters["particles"] = double(p.point_count());
  state.counters["particles/s"] = benchmark::Counter(
      double(p.point_count()) * double(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["B/particle"] = bytes_per_particle(p);
  state.counters["peak_MiB"] = tsubu::bench::peak_rss_mib();
}

void BM_GenerateMRI(benchmark::State& state) {
  const StructuredVolumeObject* v = mri();
  if (!v) {
    state.SkipWithError("MRI volume not found");
    return;
  }
  ParticleSamplingParams p;
  p.step = 0.5f;
  // 0: unshaded, 1: shaded (packed normals), 2: shaded and compact (16 B).
  p.shading = state.range(1) != 0;
  p.compact = state.range(1) == 2;
  p.threading.threads = int(state.range(2));
  const Camera cam = Camera::look_at_bounds(v->bounds(), {0, 0, 1}, 512, 512);
  PointObject out;
  for (auto _ : state)
    out = cell_by_cell_sampling(ParticleSampler(state.range(0)), *v, ramp(), cam, p);
  report(state, out);
}
BENCHMARK(BM_GenerateMRI)
    ->ArgsProduct({{int(ParticleSampler::Uniform), int(ParticleSampler::Metropolis),
                    int(ParticleSampler::Rejection)},
                   {0, 1, 2},
                   {1, 2}})
    ->ArgNames({"sampler", "shading", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The floor under BM_GenerateMRI uniform: 8.48 M particles (the MRI's count)
// written once into fresh output arrays at 15 B each, as the generator
// allocates them, in chunks of 2048 on `threads` threads. Per particle: no
// random number (hashes 0: the write alone), one 64-bit hash split into three
// 21-bit uniforms (1), or three hashes, one per coordinate, after a hash of
// the particle's key as the generator's cells take (3).
void BM_BareFill(benchmark::State& state) {
  constexpr std::size_t kCount = 8'480'000;
  const int hashes = int(state.range(0));
  Threading threading;
  threading.threads = int(state.range(1));
  const RandomStream stream(1, 0, 0, 0);
  for (auto _ : state) {
    Array<glm::vec3> pos(kCount, Uninitialized{});
    Array<glm::u8vec3> col(kCount, Uninitialized{});
    glm::vec3* p = pos.data();
    glm::u8vec3* c = col.data();
    parallel_for(kCount, 2048, threading, [&](std::size_t b, std::size_t e) {
      for (std::size_t i = b; i < e; ++i) {
        glm::vec3 r(0.5f);
        if (hashes == 1) {
          const std::uint64_t h = stream.hash(i, 1);
          r = glm::vec3(float(h >> 43), float((h >> 22) & 0x1fffff), float((h >> 1) & 0x1fffff)) *
              (1.0f / 2097152.0f);
        } else if (hashes == 3) {
          r = {stream.uniform(i, 1), stream.uniform(i, 2), stream.uniform(i, 3)};
        }
        p[i] = glm::vec3(float(i % 301), float(i / 301 % 370), 0.0f) + r;
        c[i] = glm::u8vec3(std::uint8_t(i), std::uint8_t(r.x * 255.0f), 255);
      }
    });
    benchmark::DoNotOptimize(p);
    benchmark::DoNotOptimize(c);
    benchmark::ClobberMemory();
  }
  state.counters["particles/s"] =
      benchmark::Counter(double(kCount) * double(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_BareFill)
    ->ArgsProduct({{0, 1, 3}, {1, 2}})
    ->ArgNames({"hashes", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_GenerateML(benchmark::State& state) {
  static const StructuredVolumeObject v = marschner_lobb(256);
  TransferFunction tf;
  tf.set_opacities({{0.0f, 0.0f}, {0.45f, 0.0f}, {0.6f, 0.4f}, {0.8f, 0.0f}, {1.0f, 0.0f}});
  ParticleSamplingParams p;
  p.step = v.spacing.x;
  p.threading.threads = int(state.range(0));
  const Camera cam = Camera::look_at_bounds(v.bounds(), {0.4f, 0.5f, 1.0f}, 512, 512);
  PointObject out;
  for (auto _ : state) out = cell_by_cell_sampling(ParticleSampler::Uniform, v, tf, cam, p);
  report(state, out);
}
BENCHMARK(BM_GenerateML)
    ->Arg(1)
    ->Arg(2)
    ->ArgName("threads")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// Particle-bound rather than cell-bound: a 64^3 grid whose cells hold tens of
// particles each (subpixel level 4: 16 times the density of one pixel).
void BM_GenerateDense(benchmark::State& state) {
  static const StructuredVolumeObject v = marschner_lobb(64);
  TransferFunction tf;
  tf.set_opacities({{0.0f, 0.0f}, {0.45f, 0.0f}, {0.6f, 0.4f}, {0.8f, 0.0f}, {1.0f, 0.0f}});
  ParticleSamplingParams p;
  p.step = v.spacing.x;
  p.subpixel_level = 4.0f;
  p.threading.threads = int(state.range(1));
  const Camera cam = Camera::look_at_bounds(v.bounds(), {0.4f, 0.5f, 1.0f}, 512, 512);
  PointObject out;
  for (auto _ : state) out = cell_by_cell_sampling(ParticleSampler(state.range(0)), v, tf, cam, p);
  report(state, out);
}
BENCHMARK(BM_GenerateDense)
    ->ArgsProduct({{int(ParticleSampler::Uniform), int(ParticleSampler::Metropolis),
                    int(ParticleSampler::Rejection)},
                   {1, 2}})
    ->ArgNames({"sampler", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

const UnstructuredVolumeObject& tet_mesh() {
  static const UnstructuredVolumeObject m = [] {
    const unsigned n = 60, nn = n + 1;
    UnstructuredVolumeObject u;
    u.cell_type = CellType::Tetrahedra;
    u.positions = Array<glm::vec3>(std::size_t(nn) * nn * nn);
    Array<float> values(u.positions.size());
    for (unsigned k = 0; k < nn; ++k)
      for (unsigned j = 0; j < nn; ++j)
        for (unsigned i = 0; i < nn; ++i) {
          const glm::vec3 p = glm::vec3(float(i), float(j), float(k)) * (2.0f / float(n)) - 1.0f;
          u.positions[(k * nn + j) * nn + i] = p;
          values[(k * nn + j) * nn + i] = marschner_lobb_value(p);
        }
    std::vector<std::uint32_t> c;
    c.reserve(std::size_t(n) * n * n * 24);
    // Six tetrahedra around the cube diagonal 0-6 (VTK hexahedron numbering).
    const unsigned tets[6][4] = {{0, 1, 2, 6}, {0, 2, 3, 6}, {0, 3, 7, 6},
                                 {0, 7, 4, 6}, {0, 4, 5, 6}, {0, 5, 1, 6}};
    for (unsigned k = 0; k < n; ++k)
      for (unsigned j = 0; j < n; ++j)
        for (unsigned i = 0; i < n; ++i) {
          auto id = [&](unsigned a, unsigned b, unsigned d) {
            return ((k + d) * nn + j + b) * nn + i + a;
          };
          const std::uint32_t h[8] = {id(0, 0, 0), id(1, 0, 0), id(1, 1, 0), id(0, 1, 0),
                                      id(0, 0, 1), id(1, 0, 1), id(1, 1, 1), id(0, 1, 1)};
          for (const auto& t : tets)
            for (unsigned q : t) c.push_back(h[q]);
        }
    u.connectivity = Array<std::uint32_t>(std::move(c));
    u.values = values;
    u.value_range = ValueRange{0.0, 1.0};
    return u;
  }();
  return m;
}

void generate_tets(benchmark::State& state, ParticleSampler sampler, float step, int threads) {
  const UnstructuredVolumeObject& m = tet_mesh();
  TransferFunction tf;
  tf.set_opacities({{0.0f, 0.0f}, {0.45f, 0.0f}, {0.6f, 0.4f}, {0.8f, 0.0f}, {1.0f, 0.0f}});
  ParticleSamplingParams p;
  p.step = step;
  p.threading.threads = threads;
  const Camera cam = Camera::look_at_bounds(m.bounds(), {0.4f, 0.5f, 1.0f}, 512, 512);
  PointObject out;
  for (auto _ : state) out = cell_by_cell_sampling(sampler, m, tf, cam, p);
  state.counters["tets"] = double(m.cell_count());
  report(state, out);
}

void BM_GenerateTets(benchmark::State& state) {
  generate_tets(state, ParticleSampler(state.range(0)), 2.0f / 60.0f, int(state.range(1)));
}
BENCHMARK(BM_GenerateTets)
    ->ArgsProduct({{int(ParticleSampler::Metropolis), int(ParticleSampler::Layered)}, {1, 2}})
    ->ArgNames({"sampler", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The same mesh and transfer function with a 24x finer step: 5.6 M
// particles, near the 8.45 M that KVS's CellByCellMetropolisSampling made on
// its 1.26 M-tetrahedron mesh (in 1.68 s), so the rates compare at a like
// output size. A finer step adds few particles (36x: 6.2 M), as the density
// reaches its 1/l^3 cap where the opacity is highest.
void BM_GenerateTetsKvsCount(benchmark::State& state) {
  generate_tets(state, ParticleSampler::Metropolis, 2.0f / 60.0f / 24.0f, int(state.range(0)));
}
BENCHMARK(BM_GenerateTetsKvsCount)
    ->Arg(1)
    ->Arg(2)
    ->ArgNames({"threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_SplatMRI(benchmark::State& state) {
  const StructuredVolumeObject* v = mri();
  if (!v) {
    state.SkipWithError("MRI volume not found");
    return;
  }
  const Camera cam = Camera::look_at_bounds(v->bounds(), {0, 0, 1}, 512, 512);
  static std::shared_ptr<const Object> particles;
  static std::size_t count = 0;
  if (!particles) {
    ParticleSamplingParams p;
    p.step = 0.5f;
    p.shading = true;
    PointObject o = cell_by_cell_sampling(ParticleSampler::Metropolis, *v, ramp(), cam, p);
    count = o.point_count();
    particles = make_object(std::move(o));
  }
  ParticleBasedRenderer::Params rp;
  if (state.range(0)) rp.shading.model = ShadingModel::Lambert;
  Scene scene;
  scene.add(particles, std::make_shared<ParticleBasedRenderer>(rp));
  scene.camera = cam;
  scene.lights.push_back(Light{});
  RenderOptions o;
  o.mode = RenderMode::Stochastic;  // each renderer's own path, not fused
  o.passes = 1;
  o.threading.threads = int(state.range(1));
  o.tile_size = int(state.range(2));
  // The first frame also faults in the renderer's scratch (kept for the
  // frames after it): timed apart, outside the loop.
  const auto t0 = std::chrono::steady_clock::now();
  benchmark::DoNotOptimize(render(scene, o).image.color.data());
  state.counters["first_frame_ms"] =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  for (auto _ : state) {
    RenderResult r = render(scene, o);
    benchmark::DoNotOptimize(r.image.color.data());
  }
  state.counters["particles"] = double(count);
  state.counters["splats/s"] =
      benchmark::Counter(double(count) * double(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["peak_MiB"] = tsubu::bench::peak_rss_mib();
}
BENCHMARK(BM_SplatMRI)
    ->ArgsProduct({{0, 1}, {1, 2}, {16, 64}})
    ->ArgNames({"shading", "threads", "tile"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The parts of one frame, timed apart: prepare and begin_pass (the splat into
// the threads' kept buffers) and the tile loop alone (every tile's
// render_tile into a pass buffer: the merge and the colours), both on
// `threads` threads.
void BM_SplatLoopMRI(benchmark::State& state) {
  const StructuredVolumeObject* v = mri();
  if (!v) {
    state.SkipWithError("MRI volume not found");
    return;
  }
  const Camera cam = Camera::look_at_bounds(v->bounds(), {0, 0, 1}, 512, 512);
  static std::shared_ptr<const Object> particles;
  if (!particles) {
    ParticleSamplingParams p;
    p.step = 0.5f;
    p.shading = true;
    particles = make_object(cell_by_cell_sampling(ParticleSampler::Metropolis, *v, ramp(), cam, p));
  }
  const std::size_t count = std::get<PointObject>(*particles).point_count();
  ParticleBasedRenderer::Params rp;
  rp.shading.model = ShadingModel::Lambert;
  const ParticleBasedRenderer renderer(rp);
  const CameraFrame frame_cam(cam);
  const Light light{};
  FrameContext f;
  f.camera = &frame_cam;
  f.lights = std::span<const Light>(&light, 1);
  f.threading.threads = int(state.range(0));
  f.tile_size = 16;
  const TileGrid grid{512, 512, 16};
  PassBuffer buffer(512, 512);
  double prepare_ms = 0.0, splat_ms = 0.0;
  std::unique_ptr<Drawable> d = renderer.prepare(*particles, f);  // warm the scratch
  d->begin_pass(0, f.threading);
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    d = renderer.prepare(*particles, f);
    d->begin_pass(0, f.threading);
    const auto t1 = std::chrono::steady_clock::now();
    parallel_for_tiles(grid, f.threading, [&](const Tile& t) {
      buffer.clear_rect(t.x0, t.y0, t.x1, t.y1);
      d->render_tile(TileContext{t, 0}, buffer);
    });
    const auto t2 = std::chrono::steady_clock::now();
    prepare_ms += std::chrono::duration<double, std::milli>(t1 - t0).count();
    splat_ms += std::chrono::duration<double, std::milli>(t2 - t1).count();
  }
  const double it = double(state.iterations());
  state.counters["prepare_splat_ms"] = prepare_ms / it;
  state.counters["tile_loop_ms"] = splat_ms / it;
  state.counters["prepare_splat_particles/s"] = double(count) / (prepare_ms / it * 1e-3);
  state.counters["particles/s"] =
      benchmark::Counter(double(count) * it, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_SplatLoopMRI)
    ->Arg(1)
    ->Arg(2)
    ->ArgNames({"threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
