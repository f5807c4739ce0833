// Internal pieces of the KVSML reader shared by its two files: reading one
// <DataArray> or <DataValue> (kvsml_reader.cpp, which also reads the volumes)
// and the geometry objects PointObject, LineObject and PolygonObject
// (kvsml_geometry.cpp). Element layout as KVS's kvs::KVSML*Object classes
// read and write it.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "io/import_support.hpp"
#include "io/vtk_xml.hpp"

namespace tsubu::io::kvsml {

using vtkxml::Context;

// The child element `name`, or an error naming the parent.
pugi::xml_node child(const Context& c, pugi::xml_node parent, const char* name);
// A non-negative integer attribute.
std::uint64_t count(const Context& c, pugi::xml_node n, const char* attr);
// The n values of the <DataArray> under `parent` (text, or an external file).
// `fallback` is the type when the DataArray has no type attribute (KVS then
// reads it as the type of the array it fills); without one it is an error.
ValueArray values(Context& c, pugi::xml_node parent, std::uint64_t n, std::string& file_type,
                  std::optional<ScalarKind> fallback = std::nullopt);
// The n numbers of the <DataValue> under `parent`, or nullopt when it has none.
std::optional<std::vector<double>> data_value(const Context& c, pugi::xml_node parent,
                                              std::size_t n);
// A number as an error message shows it (integers without decimals).
std::string number_text(double d);
// <Coord> under `node`: n finite points.
Array<glm::vec3> coords(Context& c, pugi::xml_node node, std::uint64_t n);

// <PointObject>, <LineObject>, <PolygonObject> under <Object>.
Object point_object(Context& c, pugi::xml_node object, ImportReport& report);
Object line_object(Context& c, pugi::xml_node object, ImportReport& report);
Object polygon_object(Context& c, pugi::xml_node object, ImportReport& report);

}  // namespace tsubu::io::kvsml
