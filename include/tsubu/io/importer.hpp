// One entry point for every file format tsubu reads. import_file() chooses the
// importer from the file's content (magic bytes) and its extension, or from an
// explicit override, and returns the object together with a report of what it
// read: counts, every data array found, which one was attached to the object.
//
// Bad input never crashes and never yields a half-filled object: every failure
// is a tsubu::Error (Parse, Io or Unsupported) whose where() names the file, the
// line (text formats) or byte offset, and whose message says what was expected.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "tsubu/core/array.hpp"
#include "tsubu/core/math.hpp"
#include "tsubu/object/object.hpp"

namespace tsubu {

enum class FileFormat : std::uint8_t {
  Auto,        // decide from content, then extension
  VtkLegacy,   // .vtk
  VtkXml,      // .vti .vtu .vtp
  Ply,         // .ply
  Stl,         // .stl
  Obj,         // .obj
  Nrrd,        // .nrrd .nhdr
  Raw,         // .raw (needs ImportOptions::raw.dims)
  TetGen,      // .node .ele .face
  AvsUcd,      // .inp
  AvsField,    // .fld
  Kvsml,       // .kvsml
  ImageStack,  // a folder of 2D slices
};

std::string_view to_string(FileFormat format);
// Parses the names to_string() gives ("vtk", "ply", ...); throws InvalidArgument.
FileFormat parse_file_format(std::string_view name);

enum class Endian : std::uint8_t { Little, Big };

// How a raw volume's bytes are laid out (also used by NRRD's detached data).
struct RawVolumeParams {
  glm::uvec3 dims{0};  // nodes per axis; required for raw volumes
  DataType type = DataType::U8;
  Endian endian = Endian::Little;
  glm::vec3 spacing{1.0f};
  glm::vec3 origin{0.0f};
  std::uint64_t header_bytes = 0;  // bytes skipped before the data
  int veclen = 1;                  // 1 (scalars) or 3 (vectors, interleaved)
};

// What an importer does with NaN and infinite values in the attached data array.
// Positions and coordinates must always be finite (they are a Parse error).
enum class NonFinitePolicy : std::uint8_t {
  Keep,     // keep them; the report counts them and ranges skip them (default;
            // transfer functions map NaN to transparent)
  Replace,  // replace each by ImportOptions::non_finite_replacement (a note says how many)
  Reject,   // a Parse error naming the array and the first bad value's index
};

// Where the slices of an image stack sit: slice k at z = origin.z + k * spacing.z.
struct ImageStackParams {
  glm::vec3 spacing{1.0f};
  glm::vec3 origin{0.0f};
};

struct ImportOptions {
  FileFormat format = FileFormat::Auto;  // an explicit format wins over detection
  std::string array;                     // the data array to attach; empty: the first scalar
  RawVolumeParams raw;
  ImageStackParams stack;
  NonFinitePolicy non_finite = NonFinitePolicy::Keep;
  double non_finite_replacement = 0.0;
};

enum class Association : std::uint8_t { Point, Cell };
std::string_view to_string(Association association);

struct ArrayReport {
  std::string name;
  Association association = Association::Point;
  int components = 1;
  std::string file_type;          // the type as the file names it ("float", "unsigned_char", ...)
  DataType type = DataType::F32;  // the type tsubu holds it in
  std::size_t tuples = 0;
  double min = 0.0, max = 0.0;  // over the finite values
  std::size_t non_finite = 0;
};

struct ImportReport {
  std::string file;
  FileFormat format = FileFormat::Auto;
  std::string object_type;  // type_name() of the object
  std::uint64_t file_bytes = 0;
  std::size_t points = 0;                 // vertices or nodes
  std::size_t cells = 0;                  // volume cells, or polygons/lines as the file lists them
  std::size_t triangles = 0;              // after triangulation (PolygonObject)
  std::size_t lines = 0;                  // segments (LineObject)
  glm::uvec3 dims{0};                     // structured volumes
  std::string grid;                       // structured volumes: uniform, rectilinear, curvilinear
  glm::vec3 origin{0.0f}, spacing{1.0f};  // uniform grids
  std::string cell_type;                  // unstructured volumes
  std::vector<ArrayReport> arrays;
  std::string selected_array;  // empty: none attached
  std::vector<std::string> notes;
};

// A human-readable, multi-line rendering of the report (what `tsubu info` prints).
std::string to_string(const ImportReport& report);

struct ImportResult {
  Object object;
  ImportReport report;
};

// A folder is read as an image stack: its image files (.png, .tif, .jpg, ...) in
// natural name order ("slice_9" before "slice_10").
ImportResult import_file(const std::string& path, const ImportOptions& options = {});

// An image stack from an explicit list of 2D slices (PNG, TIFF, ... through
// OpenImageIO), slice k at z index k: a StructuredVolumeObject of u8, u16, i16
// or f32 values as the files hold them. Every slice must have the first's size
// and pixel type (an error names the slice); slices must be grey (RGB only when
// R = G = B; alpha is ignored). The image's top row becomes the largest y.
ImportResult import_image_stack(const std::vector<std::string>& slices,
                                const ImportOptions& options = {});

// The same from bytes in memory; `name` stands for the file in errors and in the
// report, and its extension helps detection. (Fuzzers and embedded callers use it.)
ImportResult import_memory(std::string_view name, const void* data, std::size_t size,
                           const ImportOptions& options = {});

}  // namespace tsubu
