// The entry point: format detection (content first, then extension, an explicit
// choice over both) and the report's text form.
#include "tsubu/io/importer.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cstring>
#include <filesystem>
#include <sstream>

#include "io/readers.hpp"

namespace tsubu {

namespace {

struct FormatName {
  FileFormat format;
  std::string_view name;
};
constexpr std::array<FormatName, 13> kFormatNames{{
    {FileFormat::Auto, "auto"},
    {FileFormat::VtkLegacy, "vtk"},
    {FileFormat::VtkXml, "vtk-xml"},
    {FileFormat::Ply, "ply"},
    {FileFormat::Stl, "stl"},
    {FileFormat::Obj, "obj"},
    {FileFormat::Nrrd, "nrrd"},
    {FileFormat::Raw, "raw"},
    {FileFormat::TetGen, "tetgen"},
    {FileFormat::AvsUcd, "ucd"},
    {FileFormat::AvsField, "avs-field"},
    {FileFormat::Kvsml, "kvsml"},
    {FileFormat::ImageStack, "image-stack"},
}};

std::string extension_of(std::string_view name) {
  std::string ext = std::filesystem::path(std::string(name)).extension().string();
  for (auto& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

FileFormat from_extension(const std::string& ext) {
  if (ext == ".vtk") return FileFormat::VtkLegacy;
  if (ext == ".vti" || ext == ".vtu" || ext == ".vtp" || ext == ".vtr" || ext == ".vts")
    return FileFormat::VtkXml;
  if (ext == ".ply") return FileFormat::Ply;
  if (ext == ".stl") return FileFormat::Stl;
  if (ext == ".obj") return FileFormat::Obj;
  if (ext == ".nrrd" || ext == ".nhdr") return FileFormat::Nrrd;
  if (ext == ".raw") return FileFormat::Raw;
  if (ext == ".node" || ext == ".ele" || ext == ".face") return FileFormat::TetGen;
  if (ext == ".inp") return FileFormat::AvsUcd;
  if (ext == ".fld") return FileFormat::AvsField;
  if (ext == ".kvsml") return FileFormat::Kvsml;
  return FileFormat::Auto;
}

bool starts_with(std::string_view s, std::string_view p) {
  return s.substr(0, p.size()) == p;
}

// Magic bytes and other unmistakable content. Auto when the content decides nothing.
FileFormat from_content(std::string_view head, std::uint64_t size) {
  if (starts_with(head, "# vtk DataFile")) return FileFormat::VtkLegacy;
  if (starts_with(head, "ply\n") || starts_with(head, "ply\r\n")) return FileFormat::Ply;
  if (starts_with(head, "NRRD000")) return FileFormat::Nrrd;
  if (starts_with(head, "# AVS UCD")) return FileFormat::AvsUcd;
  if (starts_with(head, "# AVS")) return FileFormat::AvsField;
  if (head.find("<VTKFile") != std::string_view::npos) return FileFormat::VtkXml;
  if (head.find("<KVSML") != std::string_view::npos) return FileFormat::Kvsml;
  // Binary STL: an 80-byte header, a triangle count, 50 bytes per triangle. Some
  // binary files start with "solid" too, so the size decides, not the prefix.
  if (size >= 84 && head.size() >= 84) {
    std::uint32_t n = 0;
    std::memcpy(&n, head.data() + 80, 4);
    if (84 + 50 * std::uint64_t(n) == size) return FileFormat::Stl;
  }
  if (starts_with(head, "solid") && head.find("facet") != std::string_view::npos)
    return FileFormat::Stl;
  return FileFormat::Auto;
}

ImportResult dispatch(FileFormat f, io::InputStream& in, const ImportOptions& o) {
  switch (f) {
    case FileFormat::VtkLegacy:
      return io::read_vtk_legacy(in, o);
    case FileFormat::Ply:
      return io::read_ply(in, o);
    case FileFormat::Stl:
      return io::read_stl(in, o);
    case FileFormat::Obj:
      return io::read_obj(in, o);
    case FileFormat::Nrrd:
      return io::read_nrrd(in, o);
    case FileFormat::Raw:
      return io::read_raw(in, o);
    case FileFormat::TetGen:
      return io::read_tetgen(in, o);
    case FileFormat::AvsUcd:
      return io::read_avs_ucd(in, o);
    case FileFormat::Kvsml:
      return io::read_kvsml(in, o);
    case FileFormat::AvsField:
      return io::read_avs_field(in, o);
    case FileFormat::VtkXml:
      return io::read_vtk_xml(in, o);
    default:
      break;
  }
  throw Error(ErrorKind::Unsupported,
              "the " + std::string(to_string(f)) + " importer is not available in this build",
              io::file_location(in.name()));
}

ImportResult run(io::InputStream& in, const ImportOptions& o) {
  std::string head(512, '\0');
  const std::size_t got = in.read_some(head.data(), head.size());
  head.resize(got);
  in.rewind();
  const FileFormat by_content = from_content(head, in.size());
  const std::string ext = extension_of(in.name());
  const FileFormat by_ext = from_extension(ext);
  FileFormat f = o.format;
  std::string note;
  if (f == FileFormat::Auto) {
    f = by_content != FileFormat::Auto ? by_content : by_ext;
    if (by_content != FileFormat::Auto && by_ext != FileFormat::Auto && by_content != by_ext)
      note = "the content says " + std::string(to_string(by_content)) + ", the extension " +
             std::string(to_string(by_ext)) + ": read as " + std::string(to_string(f));
  }
  if (f == FileFormat::Auto)
    throw Error(ErrorKind::Unsupported,
                "cannot tell the file's format: the extension '" + ext +
                    "' is not one tsubu knows and the content matches no format's signature; "
                    "give the format explicitly",
                io::file_location(in.name(), 0));
  ImportResult r = dispatch(f, in, o);
  r.report.format = f;
  r.report.file = in.name();
  r.report.file_bytes = in.size();
  if (!note.empty()) r.report.notes.insert(r.report.notes.begin(), note);
  return r;
}

}  // namespace

std::string_view to_string(FileFormat format) {
  for (const auto& f : kFormatNames)
    if (f.format == format) return f.name;
  return "?";
}

FileFormat parse_file_format(std::string_view name) {
  for (const auto& f : kFormatNames)
    if (f.name == name) return f.format;
  std::string all;
  for (const auto& f : kFormatNames) all += (all.empty() ? "" : ", ") + std::string(f.name);
  throw invalid_argument("unknown format '" + std::string(name) + "'; expected one of " + all);
}

std::string_view to_string(Association a) {
  return a == Association::Point ? "point" : "cell";
}

std::string to_string(const ImportReport& r) {
  std::ostringstream s;
  s << "file      " << r.file << " (" << r.file_bytes << " bytes)\n";
  s << "format    " << to_string(r.format) << "\n";
  s << "object    " << r.object_type << "\n";
  s << "points    " << r.points << "\n";
  if (r.dims != glm::uvec3(0)) {
    s << "dims      " << r.dims.x << " x " << r.dims.y << " x " << r.dims.z << " (" << r.grid
      << ")\n";
    if (r.grid == "uniform")
      s << "spacing   " << r.spacing.x << " " << r.spacing.y << " " << r.spacing.z << ", origin "
        << r.origin.x << " " << r.origin.y << " " << r.origin.z << "\n";
  }
  if (r.cells)
    s << "cells     " << r.cells << (r.cell_type.empty() ? "" : " (" + r.cell_type + ")") << "\n";
  if (r.triangles) s << "triangles " << r.triangles << "\n";
  if (r.lines) s << "lines     " << r.lines << "\n";
  s << "arrays    " << r.arrays.size() << "\n";
  for (const auto& a : r.arrays) {
    s << "  " << (a.name == r.selected_array ? "* " : "  ") << a.name << "  "
      << to_string(a.association) << ", " << a.components << " component"
      << (a.components == 1 ? "" : "s") << ", " << a.tuples << " tuples, " << a.file_type << " -> "
      << to_string(a.type) << ", range [" << a.min << ", " << a.max << "]";
    if (a.non_finite) s << ", " << a.non_finite << " NaN/Inf";
    s << "\n";
  }
  s << "selected  " << (r.selected_array.empty() ? "(none)" : r.selected_array) << "\n";
  for (const auto& n : r.notes) s << "note      " << n << "\n";
  return s.str();
}

ImportResult import_file(const std::string& path, const ImportOptions& options) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    if (options.format != FileFormat::Auto && options.format != FileFormat::ImageStack)
      throw Error(ErrorKind::Io, "a folder can only be read as an image stack",
                  io::file_location(path));
    return io::read_image_stack(io::image_stack_slices(path), options, path);
  }
  io::InputStream in = io::InputStream::open_file(path);
  return run(in, options);
}

ImportResult import_memory(std::string_view name, const void* data, std::size_t size,
                           const ImportOptions& options) {
  io::InputStream in = io::InputStream::from_memory(std::string(name), data, size);
  return run(in, options);
}

}  // namespace tsubu
