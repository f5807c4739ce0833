// `tsubu info FILE`: what a file holds, as tsubu's importer reads it.
#include <iostream>
#include <memory>
#include <regex>

#include "tools/tsubu/commands.hpp"
#include "tsubu/core/error.hpp"
#include "tsubu/io/importer.hpp"

namespace tsubu::cli {

namespace {

struct InfoArgs {
  std::string file;
  std::string format = "auto";
  std::string array;
  std::string dims;
  std::string type = "u8";
  std::string endian = "little";
  std::vector<float> spacing;
  std::vector<float> origin;
  std::uint64_t header_bytes = 0;
  std::string non_finite = "keep";
};

DataType parse_type(const std::string& s) {
  for (DataType t :
       {DataType::U8, DataType::I16, DataType::U16, DataType::I32, DataType::F32, DataType::F64})
    if (to_string(t) == s) return t;
  throw invalid_argument("--type must be u8, i16, u16, i32, f32 or f64, got '" + s + "'");
}

int run_info(const InfoArgs& a) {
  ImportOptions o;
  o.format = parse_file_format(a.format);
  o.array = a.array;
  if (!a.dims.empty()) {
    static const std::regex re("^([0-9]{1,10})x([0-9]{1,10})x([0-9]{1,10})$");
    std::smatch m;
    if (!std::regex_match(a.dims, m, re))
      throw invalid_argument("--dims must be NXxNYxNZ, got '" + a.dims + "'");
    for (int i = 0; i < 3; ++i) o.raw.dims[i] = unsigned(std::stoul(m[i + 1]));
  }
  o.raw.type = parse_type(a.type);
  if (a.endian != "little" && a.endian != "big")
    throw invalid_argument("--endian must be little or big");
  o.raw.endian = a.endian == "big" ? Endian::Big : Endian::Little;
  if (a.spacing.size() == 3) o.raw.spacing = {a.spacing[0], a.spacing[1], a.spacing[2]};
  if (a.origin.size() == 3) o.raw.origin = {a.origin[0], a.origin[1], a.origin[2]};
  o.raw.header_bytes = a.header_bytes;
  if (a.non_finite == "keep")
    o.non_finite = NonFinitePolicy::Keep;
  else if (a.non_finite == "replace")
    o.non_finite = NonFinitePolicy::Replace;
  else if (a.non_finite == "reject")
    o.non_finite = NonFinitePolicy::Reject;
  else
    throw invalid_argument("--non-finite must be keep, replace or reject");
  const ImportResult r = import_file(a.file, o);
  std::cout << to_string(r.report);
  return 0;
}

}  // namespace

void add_info_command(CLI::App& app) {
  auto args = std::make_shared<InfoArgs>();
  CLI::App* cmd = app.add_subcommand("info", "Read a data file and report what it holds");
  cmd->add_option("file", args->file, "The data file")->required();
  cmd->add_option("--format", args->format,
                  "Format override: vtk, vtk-xml, ply, stl, obj, nrrd, raw, tetgen, ucd, "
                  "avs-field, kvsml, image-stack (default: from content and extension)")
      ->capture_default_str();
  cmd->add_option("--array", args->array, "The data array to attach (default: the first scalar)");
  cmd->add_option("--dims", args->dims, "Raw volumes: NXxNYxNZ");
  cmd->add_option("--type", args->type, "Raw volumes: u8, i16, u16, i32, f32, f64")
      ->capture_default_str();
  cmd->add_option("--endian", args->endian, "Raw volumes: little or big")->capture_default_str();
  cmd->add_option("--spacing", args->spacing, "Raw volumes: three spacings")->expected(3);
  cmd->add_option("--origin", args->origin, "Raw volumes: three coordinates")->expected(3);
  cmd->add_option("--header-bytes", args->header_bytes, "Raw volumes: bytes to skip");
  cmd->add_option("--non-finite", args->non_finite, "NaN/Inf policy: keep, replace (by 0), reject")
      ->capture_default_str();
  cmd->callback([args] {
    try {
      set_exit_code(run_info(*args));
    } catch (const std::exception& e) {
      std::cerr << "tsubu info: " << e.what() << "\n";
      set_exit_code(1);
    }
  });
}

}  // namespace tsubu::cli
