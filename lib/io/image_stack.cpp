// Image stacks: a folder or a list of 2D slices (PNG, TIFF, ... anything
// OpenImageIO reads) to a uniform StructuredVolumeObject, slice k at z index k.
// The value type follows the files: 8-bit slices give u8, 16-bit u16, signed
// 16-bit i16, anything else f32. Rows are flipped so that an image's top row is
// the largest y, as VTK's image readers do (so a stack VTK wrote reads back as
// the volume VTK held). Every slice must have the first one's size and type.
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cctype>
#include <filesystem>

#include "io/import_support.hpp"
#include "io/readers.hpp"

namespace tsubu::io {

namespace {

namespace fs = std::filesystem;

// Natural order: runs of digits compare as numbers ("slice_9" < "slice_10").
bool natural_less(const std::string& a, const std::string& b) {
  std::size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    const bool da = std::isdigit(static_cast<unsigned char>(a[i]));
    const bool db = std::isdigit(static_cast<unsigned char>(b[j]));
    if (da && db) {
      std::size_t ie = i, je = j;
      while (ie < a.size() && std::isdigit(static_cast<unsigned char>(a[ie]))) ++ie;
      while (je < b.size() && std::isdigit(static_cast<unsigned char>(b[je]))) ++je;
      // Compare without leading zeros: by length, then digit by digit.
      std::size_t is = i, js = j;
      while (is + 1 < ie && a[is] == '0') ++is;
      while (js + 1 < je && b[js] == '0') ++js;
      if (ie - is != je - js) return ie - is < je - js;
      const int c = a.compare(is, ie - is, b, js, je - js);
      if (c != 0) return c < 0;
      if (ie - i != je - j) return ie - i < je - j;  // fewer leading zeros first
      i = ie;
      j = je;
    } else {
      if (a[i] != b[j]) return a[i] < b[j];
      ++i;
      ++j;
    }
  }
  return a.size() - i < b.size() - j;
}

bool image_extension(std::string ext) {
  for (auto& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  for (const char* e : {".png", ".tif", ".tiff", ".jpg", ".jpeg", ".bmp", ".pgm", ".ppm", ".pnm",
                        ".exr", ".hdr", ".tga", ".dpx", ".sgi", ".webp"})
    if (ext == e) return true;
  return false;
}

[[noreturn]] void fail_slice(const std::string& path, const std::string& m,
                             ErrorKind kind = ErrorKind::Parse) {
  throw Error(kind, m, file_location(path, 0));
}

DataType held_type(const OIIO::TypeDesc& t) {
  if (t == OIIO::TypeDesc::UINT8) return DataType::U8;
  if (t == OIIO::TypeDesc::UINT16) return DataType::U16;
  if (t == OIIO::TypeDesc::INT16) return DataType::I16;
  return DataType::F32;
}

template <class T>
OIIO::TypeDesc oiio_type() {
  if constexpr (std::is_same_v<T, std::uint8_t>) return OIIO::TypeDesc::UINT8;
  if constexpr (std::is_same_v<T, std::uint16_t>) return OIIO::TypeDesc::UINT16;
  if constexpr (std::is_same_v<T, std::int16_t>) return OIIO::TypeDesc::INT16;
  return OIIO::TypeDesc::FLOAT;
}

// Reads slice k into its place in the volume (one copy when it has one channel).
template <class T>
void read_slice(OIIO::ImageInput& in, const std::string& path, std::size_t k, T* volume,
                std::size_t w, std::size_t h) {
  const OIIO::ImageSpec& spec = in.spec();
  const int nc = spec.nchannels;
  const int colour = nc - (spec.alpha_channel >= 0 ? 1 : 0);  // channels without alpha
  if (colour != 1 && colour != 3)
    fail_slice(path, "a slice of " + std::to_string(nc) + " channels; expected grey or RGB",
               ErrorKind::Unsupported);
  T* dst = volume + k * w * h;
  std::vector<T> px(nc == 1 ? 0 : w * h * std::size_t(nc));
  T* buf = nc == 1 ? dst : px.data();
  if (!in.read_image(0, 0, 0, nc, oiio_type<T>(), buf))
    fail_slice(path, "cannot read the slice's pixels: " + in.geterror(), ErrorKind::Io);
  if (nc > 1) {
    for (std::size_t i = 0; i < w * h; ++i) {
      const T* p = px.data() + i * std::size_t(nc);
      if (colour == 3 && (p[1] != p[0] || p[2] != p[0]))
        fail_slice(path,
                   "pixel " + std::to_string(i % w) + "," + std::to_string(i / w) +
                       " is coloured (R, G, B differ); an image stack needs grey slices",
                   ErrorKind::Unsupported);
      dst[i] = p[0];
    }
  }
  // Top row to the largest y.
  for (std::size_t y = 0; y < h / 2; ++y)
    std::swap_ranges(dst + y * w, dst + (y + 1) * w, dst + (h - 1 - y) * w);
}

}  // namespace

std::vector<std::string> image_stack_slices(const std::string& dir) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.is_regular_file() && image_extension(e.path().extension().string()))
      names.push_back(e.path().filename().string());
  if (ec) throw Error(ErrorKind::Io, "cannot list the folder: " + ec.message(), file_location(dir));
  std::sort(names.begin(), names.end(), natural_less);
  for (auto& n : names) n = (fs::path(dir) / n).string();
  return names;
}

ImportResult read_image_stack(const std::vector<std::string>& slices, const ImportOptions& o,
                              const std::string& name) {
  if (slices.empty())
    throw Error(ErrorKind::Parse, "no image slices (expected .png, .tif, .jpg, ... files)",
                file_location(name));
  std::size_t w = 0, h = 0;
  OIIO::TypeDesc type;
  ValueArray values;
  ImportReport report;
  for (std::size_t k = 0; k < slices.size(); ++k) {
    const std::string& path = slices[k];
    auto in = OIIO::ImageInput::open(path);
    if (!in)
      fail_slice(path, "cannot read slice " + std::to_string(k) + ": " + OIIO::geterror(),
                 ErrorKind::Io);
    const OIIO::ImageSpec& spec = in->spec();
    if (spec.depth > 1) fail_slice(path, "a 3D image is not a slice", ErrorKind::Unsupported);
    if (k == 0) {
      if (spec.width <= 0 || spec.height <= 0) fail_slice(path, "an empty image");
      w = std::size_t(spec.width);
      h = std::size_t(spec.height);
      type = spec.format;
      if (slices.size() > std::size_t{1} << 30 || w * h > (std::size_t{1} << 40) / slices.size())
        fail_slice(path, "the stack is larger than 2^40 values", ErrorKind::Unsupported);
      const std::size_t n = w * h * slices.size();
      switch (held_type(type)) {
        case DataType::U8:
          values = Array<std::uint8_t>(n);
          break;
        case DataType::U16:
          values = Array<std::uint16_t>(n);
          break;
        case DataType::I16:
          values = Array<std::int16_t>(n);
          break;
        default:
          values = Array<float>(n);
          break;
      }
    } else if (std::size_t(spec.width) != w || std::size_t(spec.height) != h) {
      fail_slice(path, "slice " + std::to_string(k) + " is " + std::to_string(spec.width) + "x" +
                           std::to_string(spec.height) + ", the first slice (" + slices[0] +
                           ") is " + std::to_string(w) + "x" + std::to_string(h));
    } else if (spec.format != type) {
      fail_slice(path, "slice " + std::to_string(k) + " holds " + spec.format.c_str() +
                           " pixels, the first slice (" + slices[0] + ") " + type.c_str());
    }
    report.file_bytes += std::uint64_t(fs::file_size(path));
    std::visit([&](auto& a) { read_slice(*in, path, k, a.data(), w, h); }, values.variant());
  }
  StructuredVolumeObject v;
  v.dims = glm::uvec3(unsigned(w), unsigned(h), unsigned(slices.size()));
  v.spacing = o.stack.spacing;
  v.origin = o.stack.origin;
  if (!(v.spacing.x > 0 && v.spacing.y > 0 && v.spacing.z > 0))
    throw invalid_argument("image stack spacing must be positive on every axis");
  std::vector<DataArray> arrays(1);
  arrays[0].name = "intensity";
  arrays[0].file_type = type.c_str();
  arrays[0].values = values;
  report.notes.push_back(std::to_string(slices.size()) + " slices, " + slices.front() + " .. " +
                         slices.back());
  const ErrorLocation where = file_location(name);
  Object obj = v;
  attach_arrays(obj, arrays, o, report, where);
  report.format = FileFormat::ImageStack;
  report.file = name;
  return finish_import(std::move(obj), std::move(report), where);
}

}  // namespace tsubu::io

namespace tsubu {

ImportResult import_image_stack(const std::vector<std::string>& slices,
                                const ImportOptions& options) {
  return io::read_image_stack(slices, options, slices.empty() ? "" : slices.front());
}

}  // namespace tsubu
