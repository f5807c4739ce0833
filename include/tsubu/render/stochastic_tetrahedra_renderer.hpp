// Draws an UnstructuredVolumeObject stochastically, as KVS's
// StochasticTetrahedraRenderer (Sakamoto & Koyamada, "A stochastic approach
// for rendering multiple irregular volumes", PacificVis 2014), but by ray
// traversal instead of projected tetrahedra.
//
// Along each pixel's ray, the segment through a cell is accepted with
// probability 1 - exp(-optical depth of the segment), the random number keyed
// by (seed, pass, pixel, object, cell). In an accepted segment the fragment's
// depth is drawn by inverse-transform sampling of the optical depth (a second
// random number), so the fragment lies where the light would stop, and fusion
// with other objects by depth test is right at every depth. Its colour is the
// transfer function's at that point (shaded with the cell's gradient when
// asked and lit); it is written opaque. The mean over passes converges to
// TetrahedraRenderer's image (as 1/sqrt(passes)).
//
// With several passes (share_walk), each pixel's ray is walked once per frame
// for all of them: the same distribution, drawn as the points where the
// optical depth reaches each pass's exponential variate, so the numbers are
// keyed by (seed, pixel, object, order) instead of by cell
// (docs/unstructured_volumes.md). Passes beyond the memory bound walk alone.
#pragma once

#include "tsubu/render/tetrahedra_renderer.hpp"

namespace tsubu::detail {
class TetFragmentPool;
}

namespace tsubu {

class StochasticTetrahedraRenderer : public Renderer {
 public:
  struct Params : TetrahedraParams {
    // Walk each ray once per frame for all passes (when there are several).
    bool share_walk = true;
    // At most this many bytes of stored fragments (8 per pixel and pass, 12
    // when shaded); the passes that do not fit walk their rays alone.
    std::size_t shared_walk_bytes = std::size_t(256) << 20;
  };

  StochasticTetrahedraRenderer();
  explicit StochasticTetrahedraRenderer(Params p);
  // The shared parameters alone (share_walk and its bound at their defaults),
  // as before Params had its own fields.
  explicit StochasticTetrahedraRenderer(const TetrahedraParams& p);

  const Params& params() const { return params_; }
  std::string name() const override { return "StochasticTetrahedraRenderer"; }
  std::unique_ptr<Drawable> prepare(const Object& object, const FrameContext& frame) const override;

 private:
  Params params_;
  std::shared_ptr<detail::TetVolumeCache> cache_;
  std::shared_ptr<detail::TetFragmentPool> pool_;  // the shared walk's arrays, across frames
};

}  // namespace tsubu
