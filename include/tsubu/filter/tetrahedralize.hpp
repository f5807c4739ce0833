// Tetrahedral meshing of a closed triangle surface with TetGen.
//
// This filter lives in the separate `tsubu_tetgen` library (CMake option
// TSUBU_WITH_TETGEN, target tsubu::tsubu_tetgen) because TetGen is licensed
// AGPL-3.0-or-later; the core `tsubu` library never links it.
#pragma once

#include <string>

#include "tsubu/object/polygon_object.hpp"
#include "tsubu/object/unstructured_volume_object.hpp"

namespace tsubu {

struct TetrahedralizeOptions {
  double radius_edge_ratio = 1.414;  // TetGen's -q quality bound
  double max_volume = 0.0;           // TetGen's -a bound; 0 = no bound
};

// Fills the volume a closed, non-self-intersecting surface encloses with
// tetrahedra (TetGen switches "pzQ" plus q and a from the options). Node values
// are left empty; positions come out in the surface's object space. Throws
// Error(InvalidArgument) with TetGen's reason when it cannot mesh the surface.
UnstructuredVolumeObject tetrahedralize(const PolygonObject& surface,
                                        const TetrahedralizeOptions& options = {});

}  // namespace tsubu
