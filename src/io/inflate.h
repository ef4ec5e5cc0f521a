#pragma once
#include <cstddef>
#include <string_view>

#include "raycast/core/memory.h"

namespace raycast {

// Decompresses a zlib stream (RFC 1950 around RFC 1951 DEFLATE: stored, fixed
// and dynamic blocks) that must inflate to exactly `expectedSize` bytes, as
// the header of the file holding it claims. Made for hostile input: every
// code table, length and distance is checked, no more than `expectedSize`
// bytes are ever produced, the buffer is no larger than the stream could
// possibly inflate to, and the time is linear in input and output. Throws
// IoError with the reason (header, truncation, bad code, distance before the
// start, too much or too little data, Adler-32 mismatch, trailing bytes).
LargeString zlibDecompress(std::string_view stream, std::size_t expectedSize);

}  // namespace raycast
