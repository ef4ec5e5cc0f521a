#include "io/checksum.h"

#include <algorithm>
#include <array>

namespace raycast {

namespace {

// Byte-at-a-time table (RFC 1952 section 8, PNG specification annex D).
constexpr std::array<std::uint32_t, 256> makeCrcTable() {
    std::array<std::uint32_t, 256> table{};
    for (std::uint32_t n = 0; n < 256; ++n) {
        std::uint32_t c = n;
        for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
        table[n] = c;
    }
    return table;
}
constexpr std::array<std::uint32_t, 256> kCrcTable = makeCrcTable();

}  // namespace

std::uint32_t crc32(std::string_view bytes, std::uint32_t previous) {
    std::uint32_t c = previous ^ 0xFFFFFFFFu;
    for (const char b : bytes) c = kCrcTable[(c ^ static_cast<std::uint8_t>(b)) & 0xff] ^ (c >> 8);
    return c ^ 0xFFFFFFFFu;
}

std::uint32_t adler32(std::string_view bytes, std::uint32_t previous) {
    constexpr std::uint32_t kBase = 65521;
    // 5552 is the longest run whose sums cannot overflow 32 bits before the
    // modulo (RFC 1950's zlib, NMAX).
    constexpr std::size_t kRun = 5552;
    std::uint32_t a = previous & 0xffff, b = previous >> 16;
    for (std::size_t start = 0; start < bytes.size(); start += kRun) {
        const std::size_t end = std::min(bytes.size(), start + kRun);
        for (std::size_t i = start; i < end; ++i) {
            a += static_cast<std::uint8_t>(bytes[i]);
            b += a;
        }
        a %= kBase;
        b %= kBase;
    }
    return (b << 16) | a;
}

}  // namespace raycast
