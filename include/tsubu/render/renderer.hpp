// The contract between renderers and the compositor.
//
// Every renderer answers one question per pixel and pass: the nearest accepted
// fragment, its colour and its depth (see camera.hpp for the depth convention).
// Because of that, passes compose by depth test alone, in any order, and
// volumes, surfaces and particles fuse without sorting.
//
// A Renderer is a description (parameters) shared by nodes and scenes; it is
// never changed by rendering. For each frame the compositor asks it to
// prepare() a Drawable for one node: the per-frame state (projected points, a
// BVH, an adjacency table) that is then read, never written, by every tile of
// every pass. Tiles run in parallel; a Drawable's render_tile must only write
// the pixels of its tile and must not depend on the order of tiles.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>

#include "tsubu/core/parallel.hpp"
#include "tsubu/object/object.hpp"
#include "tsubu/render/camera.hpp"
#include "tsubu/render/framebuffer.hpp"
#include "tsubu/render/light.hpp"

namespace tsubu {

class RayTraversable;  // tsubu/render/ray_traversable.hpp

// What the compositor needs to know about a node to decide how to render it.
struct DrawableTraits {
  // Gives a different fragment in different passes (needs ensemble averaging).
  bool stochastic = false;
  // Writes alpha < 1 (an exact translucent result, composited by the compositor).
  bool translucent = false;
  // Uses the scene's lights (asked for shading and a light exists).
  bool shaded = false;
  // Nothing of the object is in view: the compositor may skip it.
  bool empty = false;
  // Skips empty space (macro-cells whose transfer function is transparent).
  bool skips_empty_space = false;
  int macro_cell_voxels = 0;  // the brick edge in cells, when it skips empty space
  // Bytes of the renderer's copy of the values it marches (VolumeLayout):
  // padded, or in bricks when layout_bricked; 0: it reads the object's own
  // array.
  std::size_t layout_copy_bytes = 0;
  bool layout_bricked = false;
};

// Everything fixed for one frame.
struct FrameContext {
  const CameraFrame* camera = nullptr;
  std::span<const Light> lights;
  glm::mat4 model{1.0f};         // object space to world space (node xform * object xform)
  std::uint64_t seed = 0;        // the scene's seed
  std::uint32_t object_id = 0;   // the node's index in depth-first order
  std::uint32_t pass_count = 1;  // passes the compositor will run
  int tile_size = 16;            // the compositor's tile size, for binning work to tiles
  Threading threading;           // for work done in prepare()
};

// Everything fixed for one pass of one tile.
struct TileContext {
  Tile tile;
  std::uint32_t pass = 0;
};

class Drawable {
 public:
  virtual ~Drawable() = default;
  virtual DrawableTraits traits() const = 0;
  // Writes the nearest accepted fragments of this pass inside ctx.tile, with a
  // depth test against what `out` already holds.
  virtual void render_tile(const TileContext& ctx, PassBuffer& out) const = 0;
  // The ray query of exact and hybrid compositing (docs/fused.md); null for
  // drawables that cannot answer it (particles, points).
  virtual const RayTraversable* ray_traversable() const { return nullptr; }
  // Called once, before the first pass, on the drawables the compositor will
  // render pass by pass (not on those it composites through
  // ray_traversable()), with the number of passes it plans. Work that serves
  // every pass (one walk per pixel for all passes, a pixel's layer list)
  // belongs here rather than in prepare(), so that an exact composite never
  // pays for it. The default does nothing.
  virtual void begin_passes(std::uint32_t passes, const Threading& threading) {
    (void)passes;
    (void)threading;
  }
  // Called before the tiles of each pass (after begin_passes, on the same
  // drawables), with the pass number: work of one pass that its tiles share
  // (the particle renderer splats the pass into whole-image buffers here).
  // Every tile of that pass is rendered before the next begin_pass. The
  // default does nothing.
  virtual void begin_pass(std::uint32_t pass, const Threading& threading) {
    (void)pass;
    (void)threading;
  }
};

class Renderer {
 public:
  virtual ~Renderer() = default;
  // A short name for stats and errors (KVS's class name where there is one).
  virtual std::string name() const = 0;
  // Builds the per-frame drawable, or throws Error when the object is of a kind
  // this renderer does not draw.
  virtual std::unique_ptr<Drawable> prepare(const Object& object,
                                            const FrameContext& frame) const = 0;
};

}  // namespace tsubu
