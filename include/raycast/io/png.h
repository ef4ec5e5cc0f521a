#pragma once
#include <string>
#include <string_view>

#include "raycast/core/image.h"

namespace raycast {

// An 8-bit RGB, non-interlaced PNG: IHDR, IDAT chunks of the zlib stream
// (deflate.h) of the rows, each filtered as libpng would (png_filter.h), IEND.
LargeString encodePng(const RgbImage& image);

// Reads 8-bit RGB and RGBA PNGs (alpha ignored), non-interlaced, all five
// filters: chunk order, lengths, CRCs, the zlib stream and its Adler-32 are
// checked, and images of more than 2^28 pixels are refused before anything
// is allocated for them. IoError naming `name` for anything else.
RgbImage decodePng(std::string_view bytes, const std::string& name);

}  // namespace raycast
