// Draws particles (a PointObject from a particle mapper) as opaque,
// depth-tested discs: particle-based volume rendering's renderer (KVS's
// ParticleBasedRenderer), on the CPU.
//
// Which particles a pass draws: pass k draws set k mod S when the object has S
// > 1 particle sets (set_offsets). An object with one set is taken as one big
// set made at `pass_count` times the density of one image (KVS's repetition
// level on a single object): particle i goes to pass
// hash(seed, object, i) mod pass_count, so each pass draws a disjoint random
// share. One pass draws everything.
//
// Size: a particle's `sizes[i]` (or `size`) is its object-space diameter, as
// the mappers write it (the particle length l). It is projected at the
// particle's own depth (perspective: nearer particles are larger) and drawn at
// least one pixel (one sub-pixel) wide.
//
// Subpixel level L > 1: each pass splats into an L x L finer grid inside the
// tile and averages it into each pixel: colour = sum of covered sub-pixels /
// L^2 (premultiplied), alpha = covered fraction, depth = the nearest covered
// sub-pixel. Use it with particles made at the same subpixel level (the mapper
// makes L^2 times more of them, each one sub-pixel wide): one pass then shows
// what L^2 passes at level 1 would. Other drawables in the same scene meet
// this pixel by its nearest depth only, so exact fusion with surfaces and
// other volumes needs L = 1.
//
// Shading: Lambert (or the model asked for) when the object has normals
// (`normals` or `packed_normals`), shading is enabled and the scene has a
// light; otherwise the particle's own colour.
//
// Multithreaded without a lock or atomic per pixel and without binning: in
// begin_pass each thread splats fixed chunks of the pass's particles into its
// own whole-image buffer of (depth, particle id) keys, keeping the nearest
// (ties to the lowest id); each tile then takes the nearest over the threads'
// buffers and shades it (render/particle_splat.hpp). A minimum does not depend
// on who drew what in which order: the image is the same for any thread count
// and tile size, and the same as drawing the pass's particles in order with a
// strict depth test. The buffers (8 bytes per (sub-)pixel and thread) are kept
// by the renderer between frames (a renderer may be shared by threads: taking
// and returning them is locked once per frame).
#pragma once

#include <memory>

#include "tsubu/render/renderer.hpp"

namespace tsubu {

namespace detail {
class SplatScratchPool;
}

class ParticleBasedRenderer : public Renderer {
 public:
  struct Params {
    int subpixel_level = 1;   // L: L x L sub-pixels per pixel, averaged in each pass
    float size_scale = 1.0f;  // multiplies every particle's object-space size
    Shading shading;          // ShadingModel::Lambert to light particles with normals
  };

  ParticleBasedRenderer();
  explicit ParticleBasedRenderer(Params p);

  const Params& params() const { return params_; }
  std::string name() const override { return "ParticleBasedRenderer"; }
  std::unique_ptr<Drawable> prepare(const Object& object, const FrameContext& frame) const override;

 private:
  Params params_;
  std::shared_ptr<detail::SplatScratchPool> scratch_;  // per-thread key buffers, reused
};

}  // namespace tsubu
