// What the importers share once a file is parsed: the data arrays it held,
// choosing which one the object carries, the non-finite policy, and the final
// check that hands back a whole object or an error, never a half-filled one.
#pragma once

#include <string>
#include <vector>

#include "io/input_stream.hpp"
#include "tsubu/io/importer.hpp"

namespace tsubu::io {

// What an array is for, as its file labels it.
enum class ArrayRole : std::uint8_t {
  Scalars,
  Vectors,
  Normals,
  Colors,
  TexCoords,
  Tensors,
  Field
};

struct DataArray {
  std::string name;
  Association association = Association::Point;
  ArrayRole role = ArrayRole::Scalars;
  int components = 1;
  std::string file_type;
  ValueArray values;  // tuples x components, tuple-major
  std::size_t tuples() const {
    return components > 0 ? values.size() / std::size_t(components) : 0;
  }
};

// Records every array in the report, attaches the chosen one to the object and
// applies the non-finite policy to it. The choice: options.array by name (an
// error listing the names when absent or when the object cannot hold it), else
// the first point array of 1 or 3 components, else the first such cell array;
// surfaces and points take normals and colours instead of scalars.
// Cell arrays must already be one tuple per primitive of the object (per kept
// volume cell, per triangle, per segment).
void attach_arrays(Object& object, std::vector<DataArray>& arrays, const ImportOptions& options,
                   ImportReport& report, const ErrorLocation& where);

// Checks the object (validate()) and fills the report's type and counts.
ImportResult finish_import(Object object, ImportReport report, const ErrorLocation& where);

// Rejects any non-finite position (positions must be finite in every object).
void check_finite_positions(const Array<glm::vec3>& positions, const ErrorLocation& where,
                            std::string_view what);

// Fan triangulation of a convex polygon; polygons of fewer than 3 vertices give
// nothing. Appends to `out` and records the source cell of each triangle.
void triangulate_fan(const std::uint32_t* ids, std::size_t n, std::uint32_t cell,
                     ArrayStorage<glm::uvec3>& out, std::vector<std::uint32_t>& source);

// Keeps the tuples `keep` (indices into the array's tuples) of a cell array.
ValueArray gather_tuples(const ValueArray& values, int components,
                         const std::vector<std::uint32_t>& keep);

}  // namespace tsubu::io
