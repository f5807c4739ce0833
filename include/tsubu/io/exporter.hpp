// Writing objects to files other tools read: VTK legacy for every object type,
// PLY and STL for triangle meshes, NRRD and raw for uniform volumes. A file
// appears complete or not at all (written beside it, then renamed); failures
// are Error(Io) with the path, or Error(Unsupported) for an object the format
// cannot hold.
#pragma once

#include <string>

#include "tsubu/object/object.hpp"

namespace tsubu {

enum class WriteEncoding : std::uint8_t { Binary, Ascii };

// VTK legacy (.vtk): POLYDATA for points, lines and triangles; STRUCTURED_POINTS,
// RECTILINEAR_GRID or STRUCTURED_GRID for structured volumes; UNSTRUCTURED_GRID
// for unstructured ones. Binary is big-endian, as the format requires. Values go
// out as the array "values" (node data) and "cell_values" (cell data).
void write_vtk_legacy(const std::string& path, const Object& object,
                      WriteEncoding encoding = WriteEncoding::Binary);
// PLY: binary little-endian or ascii; vertex normals and colours, face colours.
void write_ply(const std::string& path, const PolygonObject& mesh,
               WriteEncoding encoding = WriteEncoding::Binary);
// STL: binary or ascii, with face normals computed from the corners.
void write_stl(const std::string& path, const PolygonObject& mesh,
               WriteEncoding encoding = WriteEncoding::Binary);
// NRRD (attached header; raw or gzip) for a uniform volume.
void write_nrrd(const std::string& path, const StructuredVolumeObject& volume, bool gzip = false);
// The values alone, little-endian, x fastest (read back with ImportOptions::raw).
void write_raw(const std::string& path, const StructuredVolumeObject& volume);

}  // namespace tsubu
