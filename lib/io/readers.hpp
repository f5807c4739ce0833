// The importers behind import_file(), one per format (one file each under lib/io/).
#pragma once

#include "io/input_stream.hpp"
#include "tsubu/io/importer.hpp"

namespace tsubu::io {

ImportResult read_vtk_legacy(InputStream& in, const ImportOptions& options);
ImportResult read_ply(InputStream& in, const ImportOptions& options);
ImportResult read_stl(InputStream& in, const ImportOptions& options);
ImportResult read_obj(InputStream& in, const ImportOptions& options);
ImportResult read_nrrd(InputStream& in, const ImportOptions& options);
ImportResult read_raw(InputStream& in, const ImportOptions& options);
// Reads the .node/.ele/.face siblings of in's file from disk.
ImportResult read_tetgen(InputStream& in, const ImportOptions& options);
ImportResult read_avs_ucd(InputStream& in, const ImportOptions& options);
ImportResult read_vtk_xml(InputStream& in, const ImportOptions& options);
// External variable/coord files are opened relative to in's file.
ImportResult read_avs_field(InputStream& in, const ImportOptions& options);
ImportResult read_kvsml(InputStream& in, const ImportOptions& options);
// The image files of a folder, in natural name order (lib/io/image_stack.cpp).
std::vector<std::string> image_stack_slices(const std::string& dir);
// `name` stands for the stack in the report and in errors about the whole.
ImportResult read_image_stack(const std::vector<std::string>& slices, const ImportOptions& options,
                              const std::string& name);

// Byte-count arithmetic that cannot overflow: a Parse error at `in` instead.
std::uint64_t checked_mul(const InputStream& in, std::uint64_t a, std::uint64_t b,
                          std::string_view what);

}  // namespace tsubu::io
