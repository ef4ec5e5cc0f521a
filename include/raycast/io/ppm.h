#pragma once
#include <string>
#include <string_view>

#include "raycast/core/image.h"
#include "raycast/io/byte_sink.h"

namespace raycast {

// A binary PPM (netpbm P6): "P6\nW H\n255\n", then RGB rows top to bottom.
void writePpm(const RgbImage& image, const ByteSink& sink);
// The bytes writePpm writes for a width x height image.
std::size_t ppmFileSize(int width, int height);
LargeString encodePpm(const RgbImage& image);  // writePpm's bytes in one string

// Reads a P6 PPM with maxval 255 and '#' comments in its header; at most 2^28
// pixels, checked before anything is allocated. IoError naming `name` for
// anything else (other maxvals, ASCII P3, truncation, bytes after the pixels).
RgbImage decodePpm(std::string_view bytes, const std::string& name);

}  // namespace raycast
