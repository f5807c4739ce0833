// Where a tetrahedral mesh can be on the screen (internal): the pixels whose
// rays may meet the mesh, for one camera and model transform.
//
// Half of a framed mesh's pixels miss it, and each such ray cost a whole
// start (its rays, a walker, the entry hint, an Embree query that finds
// nothing). Every cell and boundary face lies in the mesh's bounds, so a ray
// that misses the bounds misses the mesh; and a ray through pixel position
// (x, y) meets a point in front of the camera only if that point projects to
// (x, y). With the bounds wholly in front of a perspective eye (or any
// orthographic view) their projection is the convex hull of their eight
// projected corners: a pixel outside it, padded for the rounding of the
// pixel rays, has nothing to walk. The renderers skip such pixels and whole
// tiles before any per-pixel work. When the bounds reach the eye's plane or
// behind it (the camera inside or beside the mesh) the projection is no
// polygon, and every pixel may meet the mesh.
#pragma once

#include <array>
#include <cstdint>

#include "tsubu/core/math.hpp"
#include "tsubu/render/camera.hpp"

namespace tsubu::detail {

struct TetMesh;

class TetMeshFootprint {
 public:
  // What a rectangle of pixels holds: no pixel whose ray may meet the mesh,
  // some (test each), or only such pixels.
  enum class Cover : std::uint8_t { None, Some, All };

  TetMeshFootprint() = default;  // every pixel
  // The mesh's bounds seen by `camera` through world_to_mesh (world to mesh
  // space, as TetVolumeFrame::inv_model).
  TetMeshFootprint(const TetMesh& mesh, const glm::dmat4& world_to_mesh, const CameraFrame& camera);

  // Pixels [x0, x1) x [y0, y1) (a tile).
  Cover cover(int x0, int y0, int x1, int y1) const;
  // Pixel (x, y), whose ray passes through position (x + 0.5, y + 0.5).
  bool may_meet(int x, int y) const {
    if (everywhere_) return true;
    const double px = double(x) + 0.5, py = double(y) + 0.5;
    if (!(px >= x_min_ && px <= x_max_ && py >= y_min_ && py <= y_max_)) return false;
    for (int e = 0; e < edges_; ++e)
      if (edge_[e].x * px + edge_[e].y * py + edge_[e].z < 0.0) return false;
    return true;
  }
  bool everywhere() const { return everywhere_; }

 private:
  bool everywhere_ = true;
  // The padded hull: inside its bounding rectangle and on the inner side of
  // every edge line (x, y) -> e.x x + e.y y + e.z, in pixel positions.
  double x_min_ = 0.0, x_max_ = 0.0, y_min_ = 0.0, y_max_ = 0.0;
  int edges_ = 0;
  std::array<glm::dvec3, 8> edge_{};
};

}  // namespace tsubu::detail
