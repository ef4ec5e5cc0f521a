#pragma once
#include <cstdint>
#include <string_view>

namespace raycast {

// CRC-32 of ISO 3309 / ITU-T V.42 (polynomial 0xEDB88320, reflected), as PNG
// chunks carry it. Pass the previous result to continue a running CRC.
std::uint32_t crc32(std::string_view bytes, std::uint32_t previous = 0);

// Adler-32 of RFC 1950, the check of a zlib stream; 1 is the empty value.
std::uint32_t adler32(std::string_view bytes, std::uint32_t previous = 1);

}  // namespace raycast
