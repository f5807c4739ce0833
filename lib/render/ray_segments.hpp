// The ray queries (tsubu/render/ray_traversable.hpp) of the volume drawables,
// built on their per-ray kernels (internal): a grid's samples become layers,
// a tetrahedral mesh's cell segments become segments of a TetMedium.
#pragma once

#include <cmath>
#include <vector>

#include "render/tet_volume_frame.hpp"
#include "render/volume_ray_integrator.hpp"
#include "tsubu/render/ray_traversable.hpp"

namespace tsubu::detail {

// A grid's samples with non-zero opacity in [t0, t1), as layers: sample k at
// object distance s is the layer at world t = s / scale with opacity α'_k and
// colour c_k. This is both renderers' model: the stochastic renderer writes
// sample k as a fragment at t with probability α'_k, the exact one composites
// α'_k c_k front to back. The march keeps its own sample positions (from the
// box entry), whatever [t0, t1) is.
template <bool Shaded, class T, class Map>
void trace_volume_layers(const VolumeView<T, Map>& vol, const VolumeRay& ray, float scale, float t0,
                         float t1, float stop_alpha, std::vector<RayLayer>& out) {
  float transmittance = 1.0f;
  march(vol, ray, [&](const VolumeSample& smp) {
    const float t = smp.s / scale;
    if (t < t0) return false;
    if (!(t < t1)) return true;
    const glm::vec3 c = sample_color<Shaded>(vol, ray, smp);
    out.push_back(RayLayer{t, glm::vec4(smp.alpha * c, smp.alpha)});
    transmittance *= 1.0f - smp.alpha;
    return 1.0f - transmittance >= stop_alpha;
  });
}

// A tetrahedral mesh's medium: extinction from the pre-integration table,
// colour from the transfer function at u. A lone piece is composited with
// the table (TetrahedraRenderer's own model) when pre_integrated, else by
// sub-steps with the colour at each sub-step's middle, which is the limit of
// StochasticTetrahedraRenderer (its fragment takes the colour at the point
// where the optical depth it drew is reached).
class TetMedium final : public RayMedium {
 public:
  TetMedium(std::shared_ptr<const PreIntegration> table, const TransferFunction* tf,
            bool pre_integrated)
      : table_(std::move(table)), tf_(tf), pre_integrated_(pre_integrated) {}
  float mean_extinction(float u0, float u1) const override {
    return table_->mean_extinction(u0, u1);
  }
  glm::vec3 color(float u) const override { return glm::vec3(tf_->sample_normalized(u)); }
  // Half the table's reference length: a quarter of the mean edge.
  float max_step() const override { return 0.5f * table_->reference_length(); }
  glm::vec4 piece(float u0, float u1, float length) const override {
    return pre_integrated_ ? table_->segment(u0, u1, length) : RayMedium::piece(u0, u1, length);
  }

 private:
  std::shared_ptr<const PreIntegration> table_;
  const TransferFunction* tf_;
  bool pre_integrated_;
};

// A mesh's cell segments with non-zero extinction in [t0, t1) along pixel
// (x, y)'s ray. The cells holding the eye start the walk only from t = 0.
inline void trace_tet_segments(const TetVolumeFrame& f, const RayMedium& medium, int x, int y,
                               float t0, float t1, float stop_alpha, RayContent& out) {
  if (f.empty) return;
  Ray world;
  glm::vec3 o, d;
  f.pixel_ray(x, y, world, o, d);
  t0 = std::max(t0, 0.0f);
  const TetWalker walker(*f.mesh, o, d);
  float optical_depth = 0.0f;
  const float stop_depth =
      stop_alpha < 1.0f ? -std::log1p(-stop_alpha) : std::numeric_limits<float>::infinity();
  walker.walk(t0, t1, t0 == 0.0f ? f.start_cells() : std::span<const std::uint32_t>(),
              [&](const TetSegment& s) {
                const float u0 = f.normalize(s.v0), u1 = f.normalize(s.v1);
                const float depth = (s.t1 - s.t0) * medium.mean_extinction(u0, u1);
                if (!(depth > 0.0f)) return true;
                out.segments.push_back(RaySegment{s.t0, s.t1, u0, u1, &medium});
                optical_depth += depth;
                return optical_depth < stop_depth;
              });
}

}  // namespace tsubu::detail
