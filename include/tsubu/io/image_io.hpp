// Image files through OpenImageIO, chosen by the file's extension: PNG and TIFF
// (8-bit colour), EXR (float colour and a Z channel with the view-axis depth).
#pragma once

#include <string>

#include "tsubu/render/framebuffer.hpp"

namespace tsubu {

// Writes the image; throws Error(Io) with the path and OpenImageIO's message on
// failure. The file appears complete or not at all (written to a temporary
// name beside it, then renamed).
void write_image(const std::string& path, const Image& image);
// Reads an image (any format OpenImageIO reads): colour, and depth from a Z
// channel when the file has one (else depth is left empty).
Image read_image(const std::string& path);

}  // namespace tsubu
