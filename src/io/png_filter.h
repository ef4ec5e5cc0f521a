#pragma once
#include <cstddef>
#include <cstdint>
#include <string>

#include "raycast/core/memory.h"

namespace raycast {

// PNG's five row filters (PNG specification, section 9): 0 none, 1 sub,
// 2 up, 3 average, 4 Paeth. `bpp` is bytes per pixel.
enum class PngFilter : std::uint8_t { None = 0, Sub = 1, Up = 2, Average = 3, Paeth = 4 };

// Appends one filter-type byte and the row filtered by the filter whose
// output has the least sum of absolute values, bytes read as signed (libpng's
// heuristic for truecolour images). `previous` is null for the first row.
// Returns the filter chosen; `force` chooses instead.
PngFilter appendFilteredRow(LargeString& out, const std::uint8_t* row, const std::uint8_t* previous, std::size_t rowBytes,
                            int bpp, const PngFilter* force = nullptr);

// Undoes the filters of `rows` rows in place: each is a type byte then
// `rowBytes` bytes; false when a type byte is not 0..4.
bool unfilterRows(char* data, std::size_t rows, std::size_t rowBytes, int bpp);

}  // namespace raycast
