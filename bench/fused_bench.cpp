// Passes to a clean image: the stochastic mode against the hybrid mode on a
// fused scene (a Marschner-Lobb grid, an overlapping tetrahedral volume, a
// semi-transparent quad and a particle set), 96² (docs/fused.md).
//
// The converged image is a 2048-pass hybrid mean with its own seed (its noise
// is far below the 40 dB asked of the others). Each mode then renders pass by
// pass (seed 1) and the preview callback measures the true PSNR of the running
// mean against it; the counters say after how many passes it first reached
// 40 dB (0: not within 4096 passes), the time per pass and the time (prepare
// and passes) to get there.
#include <cmath>

#include "support/bench_util.hpp"
#include "tsubu/core/random.hpp"
#include "tsubu/filter/analytic_volumes.hpp"
#include "tsubu/filter/structured_to_tetrahedra.hpp"
#include "tsubu/render/stochastic_point_renderer.hpp"
#include "tsubu/render/stochastic_polygon_renderer.hpp"
#include "tsubu/render/stochastic_tetrahedra_renderer.hpp"
#include "tsubu/render/stochastic_uniform_grid_renderer.hpp"
#include "tsubu/scene/stochastic_rendering_compositor.hpp"

namespace {

using namespace tsubu;

Scene fused_scene() {
  Scene s;
  VolumeRenderParams vp;
  vp.step_voxels = 1.0f;
  vp.transfer_function = TransferFunction::preset(ColorMapPreset::CoolWarm);
  vp.transfer_function.set_opacities(
      {{0.0f, 0.0f}, {0.45f, 0.0f}, {0.5f, 0.08f}, {0.55f, 0.0f}, {1.0f, 0.1f}});
  s.add(make_object(marschner_lobb(32)), std::make_shared<StochasticUniformGridRenderer>(vp),
        "grid");

  StructuredVolumeObject g = marschner_lobb(12);
  TetrahedraParams tp;
  tp.transfer_function = TransferFunction::preset(ColorMapPreset::Rainbow);
  tp.transfer_function.set_opacities({{0.0f, 0.0f}, {0.6f, 0.02f}, {1.0f, 0.08f}});
  Node& t = s.add(make_object(structured_to_tetrahedra(g, TetrahedraSplit::Five)),
                  std::make_shared<StochasticTetrahedraRenderer>(tp), "tets");
  t.xform =
      glm::scale(glm::translate(glm::mat4(1.0f), glm::vec3(0.5f, 0.3f, 0.2f)), glm::vec3(0.7f));

  PolygonObject q;
  q.positions = Array<glm::vec3>{
      {-1.2f, -1.2f, 0.1f}, {1.2f, -1.2f, 0.1f}, {1.2f, 1.2f, 0.1f}, {-1.2f, 1.2f, 0.1f}};
  q.triangles = Array<glm::uvec3>{{0, 1, 2}, {0, 2, 3}};
  q.color = {255, 210, 60};
  q.opacity = 0.3f;
  StochasticPolygonRenderer::Params pp;
  pp.shading = Shading{ShadingModel::None};
  s.add(make_object(q), std::make_shared<StochasticPolygonRenderer>(pp), "quad");

  PointObject p;
  // Sparse enough that a pixel of the cloud is covered in about half the
  // passes: the particles' own noise is what the hybrid mode has left.
  const std::uint32_t n = 3000;
  p.positions = Array<glm::vec3>(n);
  for (std::uint32_t i = 0; i < n; ++i) {
    const float r = 0.6f * std::cbrt(to_unit_float(mix64(3 * i + 1)));
    const float th = 6.2831853f * to_unit_float(mix64(3 * i + 2));
    const float z = 2.0f * to_unit_float(mix64(3 * i + 3)) - 1.0f;
    const float sz = std::sqrt(std::max(0.0f, 1.0f - z * z));
    p.positions[i] =
        glm::vec3(-0.3f, -0.2f, 0.0f) + r * glm::vec3(sz * std::cos(th), sz * std::sin(th), z);
  }
  p.color = {40, 230, 90};
  StochasticPointRenderer::Params sp;
  sp.opacity = 0.5f;
  sp.point_size_px = 1.0f;
  s.add(make_object(p), std::make_shared<StochasticPointRenderer>(sp), "particles");
  s.background = {0.1f, 0.1f, 0.15f, 1.0f};
  s.camera = Camera::look_at_bounds(s.bounds(), {0.35f, 0.45f, 1.0f}, 96, 96);
  return s;
}

const Image& converged() {
  static const Image ref = [] {
    Scene s = fused_scene();
    s.seed = 1000;
    RenderOptions o;
    o.mode = RenderMode::Hybrid;
    o.passes = 2048;
    return render(s, o).image;
  }();
  return ref;
}

void BM_PassesTo40dB(benchmark::State& state) {
  const RenderMode mode = RenderMode(state.range(0));
  const Image& ref = converged();
  Scene s = fused_scene();
  s.seed = 1;
  std::uint32_t reached = 0;
  double ms_per_pass = 0.0, ms_to_target = 0.0;
  for (auto _ : state) {
    RenderOptions o;
    o.mode = mode;
    o.passes = 4096;
    reached = 0;
    o.preview = [&](const Image& img, std::uint32_t done) {
      if (psnr_db(img, ref) >= 40.0) {
        reached = done;
        return false;
      }
      return true;
    };
    const RenderResult r = render(s, o);
    double total = 0.0;
    for (double ms : r.stats.pass_ms) total += ms;
    ms_per_pass = total / double(r.stats.pass_ms.size());
    ms_to_target = r.stats.prepare_ms + total;
  }
  state.SetLabel(to_string(mode));
  state.counters["passes_to_40dB"] = reached;
  state.counters["ms_per_pass"] = ms_per_pass;
  state.counters["ms_to_40dB"] = ms_to_target;
  static const bool context = (tsubu::bench::add_context(), true);
  (void)context;
}
BENCHMARK(BM_PassesTo40dB)
    ->Arg(int(RenderMode::Stochastic))
    ->Arg(int(RenderMode::Hybrid))
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

}  // namespace
