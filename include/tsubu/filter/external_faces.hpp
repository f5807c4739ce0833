// The boundary of an unstructured volume as a triangle mesh: the faces that
// belong to exactly one cell (KVS's ExternalFaces). Drawn semi-transparent
// with the volume, it shows the mesh's shape around the volume rendering.
#pragma once

#include <optional>

#include "tsubu/object/polygon_object.hpp"
#include "tsubu/object/unstructured_volume_object.hpp"
#include "tsubu/render/transfer_function.hpp"

namespace tsubu {

struct ExternalFacesOptions {
  // Colours each vertex by its node value through this map (its own range
  // when it has one, else the volume's range); without it, `color`.
  std::optional<TransferFunction> transfer_function;
  glm::u8vec3 color{255, 255, 255};
  float opacity = 1.0f;
};

// Quadrilateral faces are cut along the diagonal through their lowest-index
// node, as the renderers cut cells, so the triangles lie on the cells' own
// tetrahedra. Quadratic cells give the faces of their corner nodes (a linear
// surface through the corners). Faces are oriented outwards; only the nodes
// used by a face are kept. Throws Error for an invalid volume.
PolygonObject external_faces(const UnstructuredVolumeObject& volume,
                             const ExternalFacesOptions& options = {});

}  // namespace tsubu
