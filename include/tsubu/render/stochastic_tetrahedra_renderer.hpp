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
// transfer function's at that point; it is written opaque. The mean over
// passes converges to TetrahedraRenderer's image (as 1/sqrt(passes)).
#pragma once

#include "tsubu/render/tetrahedra_renderer.hpp"

namespace tsubu {

class StochasticTetrahedraRenderer : public Renderer {
 public:
  using Params = TetrahedraParams;

  StochasticTetrahedraRenderer();
  explicit StochasticTetrahedraRenderer(Params p);

  const Params& params() const { return params_; }
  std::string name() const override { return "StochasticTetrahedraRenderer"; }
  std::unique_ptr<Drawable> prepare(const Object& object, const FrameContext& frame) const override;

 private:
  Params params_;
  std::shared_ptr<detail::TetVolumeCache> cache_;
};

}  // namespace tsubu
