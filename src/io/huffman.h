#pragma once
#include <cstdint>
#include <span>
#include <vector>

namespace raycast {

// Code lengths of a Huffman code for the symbol frequencies `frequency`, none
// longer than `maxBits`; 0 for symbols that never occur. The code is always
// complete and has at least two symbols (a second one of length 1 is added
// when only one occurs), as inflaters require. When the optimal code is too
// deep, the frequencies are halved until it fits (all 1s at worst: a balanced tree): a little larger than the
// optimum under the limit (package-merge), and rare for image data.
std::vector<std::uint8_t> huffmanLengths(std::span<const std::uint32_t> frequency, int maxBits);

// The canonical codes of RFC 1951 section 3.2.2 for `lengths`, each already
// bit-reversed for a least-significant-bit-first writer.
std::vector<std::uint16_t> canonicalCodes(std::span<const std::uint8_t> lengths);

}  // namespace raycast
