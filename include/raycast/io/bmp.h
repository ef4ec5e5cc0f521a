#pragma once
#include <string>
#include <string_view>

#include "raycast/core/image.h"
#include "raycast/io/byte_sink.h"

namespace raycast {

// A 24-bit uncompressed BMP (BITMAPINFOHEADER): BGR, rows bottom-up, each row
// padded to a multiple of 4 bytes.
void writeBmp(const RgbImage& image, const ByteSink& sink);
// The bytes writeBmp writes for a width x height image.
std::size_t bmpFileSize(int width, int height);
LargeString encodeBmp(const RgbImage& image);  // writeBmp's bytes in one string

// Reads uncompressed 24- and 32-bit BMPs, bottom-up or top-down, as other
// tools write them; IoError naming `name` for anything else.
RgbImage decodeBmp(std::string_view bytes, const std::string& name);

}  // namespace raycast
