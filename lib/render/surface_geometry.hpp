// The Embree geometry of a PolygonObject or a LineObject, with what a hit on
// it needs to find its way back to the object's vertices (internal).
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "render/build_cache.hpp"
#include "render/embree_scene.hpp"
#include "tsubu/object/line_object.hpp"
#include "tsubu/object/polygon_object.hpp"

namespace tsubu::detail {

struct SurfaceGeometry {
  std::shared_ptr<const EmbreeScene> scene;
  bool curves = false;
  // Lines only. Each line is laid out as consecutive Embree vertices: for each
  // Embree vertex the LineObject vertex it came from, and for each segment
  // (Embree primitive) its first Embree vertex and the line it belongs to.
  std::vector<std::uint32_t> vertex_source;
  std::vector<std::uint32_t> segment_first;
  std::vector<std::uint32_t> segment_line;
};

using SurfaceCache = BuildCache<SurfaceGeometry>;

// The cached geometry of an object; built (BVH and all) on first use. Objects
// with no triangles or no segments give a geometry with a null scene.
std::shared_ptr<const SurfaceGeometry> polygon_geometry(const PolygonObject& object,
                                                        SurfaceCache& cache,
                                                        const Threading& threading);
std::shared_ptr<const SurfaceGeometry> line_geometry(const LineObject& object, CurveStyle style,
                                                     SurfaceCache& cache,
                                                     const Threading& threading);

}  // namespace tsubu::detail
