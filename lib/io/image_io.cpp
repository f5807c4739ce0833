#include "tsubu/io/image_io.hpp"

#include <cstdio>
#include <filesystem>

#include <OpenImageIO/imageio.h>

#include "tsubu/core/error.hpp"

namespace tsubu {

namespace {
Error io_error(const std::string& path, const std::string& what) {
  return Error(ErrorKind::Io, what,
               ErrorLocation{.file = path, .line = {}, .byte_offset = {}, .key = {}});
}

bool is_float_format(const std::string& ext) {
  return ext == ".exr" || ext == ".hdr";
}
}  // namespace

void write_image(const std::string& path, const Image& image) {
  namespace fs = std::filesystem;
  if (image.width <= 0 || image.height <= 0) throw io_error(path, "the image is empty");
  const fs::path target(path);
  std::string ext = target.extension().string();
  for (auto& ch : ext) ch = char(std::tolower(static_cast<unsigned char>(ch)));
  // A temporary name with the same extension, so OpenImageIO picks the same format.
  const fs::path tmp = target.parent_path() / (target.stem().string() + ".partial" + ext);
  auto out = OIIO::ImageOutput::create(path);
  if (!out)
    throw io_error(path, "no image format for extension '" + ext + "': " + OIIO::geterror());

  const bool with_float = is_float_format(ext);
  const bool with_depth = ext == ".exr";
  const int channels = with_depth ? 5 : 4;
  OIIO::ImageSpec spec(image.width, image.height, channels,
                       with_float ? OIIO::TypeDesc::FLOAT : OIIO::TypeDesc::UINT8);
  spec.alpha_channel = 3;
  if (with_depth) {
    spec.channelnames = {"R", "G", "B", "A", "Z"};
    spec.z_channel = 4;
  }
  if (!out->open(tmp.string(), spec))
    throw io_error(path, "cannot open for writing: " + out->geterror());
  bool ok = false;
  if (with_float) {
    std::vector<float> px(std::size_t(image.width) * image.height * channels);
    for (std::size_t i = 0; i < image.color.size(); ++i) {
      for (int c = 0; c < 4; ++c) px[i * channels + c] = image.color[i][c];
      if (with_depth) px[i * channels + 4] = image.depth.empty() ? 0.0f : image.depth[i];
    }
    ok = out->write_image(OIIO::TypeDesc::FLOAT, px.data());
  } else {
    const std::vector<std::uint8_t> px = image.to_rgba8();
    ok = out->write_image(OIIO::TypeDesc::UINT8, px.data());
  }
  const std::string err = ok ? std::string() : out->geterror();
  const bool closed = out->close();
  std::error_code ec;
  if (!ok || !closed) {
    fs::remove(tmp, ec);
    throw io_error(path, "write failed: " + (err.empty() ? out->geterror() : err));
  }
  fs::rename(tmp, target, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw io_error(path, "cannot move the finished image into place: " + ec.message());
  }
}

Image read_image(const std::string& path) {
  auto in = OIIO::ImageInput::open(path);
  if (!in) throw io_error(path, "cannot read image: " + OIIO::geterror());
  const OIIO::ImageSpec& spec = in->spec();
  const int nc = spec.nchannels;
  std::vector<float> px(std::size_t(spec.width) * spec.height * nc);
  if (!in->read_image(0, 0, 0, nc, OIIO::TypeDesc::FLOAT, px.data()))
    throw io_error(path, "cannot decode image: " + in->geterror());
  Image img(spec.width, spec.height);
  for (std::size_t i = 0; i < img.color.size(); ++i) {
    const float* p = &px[i * nc];
    glm::vec4 c(0.0f, 0.0f, 0.0f, 1.0f);
    if (nc >= 3) {
      c = {p[0], p[1], p[2], nc >= 4 ? p[3] : 1.0f};
    } else {
      c = {p[0], p[0], p[0], nc == 2 ? p[1] : 1.0f};
    }
    img.color[i] = c;
  }
  img.depth.clear();
  in->close();
  return img;
}

}  // namespace tsubu
