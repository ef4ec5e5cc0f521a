#pragma once
#include <string_view>

#include "raycast/core/memory.h"

namespace raycast {

// A zlib stream (RFC 1950) of `data`: LZ77 matches (lz77.h) in blocks of up
// to 16384 symbols, each block written as whichever of dynamic Huffman codes,
// the fixed codes or stored bytes (RFC 1951) is smallest, then the Adler-32.
LargeString zlibCompress(std::string_view data);

}  // namespace raycast
