#pragma once
#include <bit>
#include <cstdint>
#include <cstring>
#include <utility>
#include <vector>

#include "raycast/core/lanes.h"
#include "raycast/core/memory.h"
#include "raycast/core/vec3.h"

namespace raycast {

// The largest image, in pixels, that any command makes or reads: 2^28 (a
// 16384 x 16384 image, 768 MiB of bytes), checked before anything is allocated.
constexpr long long kMaxPixels = 1LL << 28;

// Unclamped linear colours as the renderer computes them; row 0 is the bottom.
struct Image {
    int width = 0;
    int height = 0;
    std::vector<Vec3> pixels;  // row-major, width * height

    Image(int w, int h) : width(w), height(h), pixels(static_cast<std::size_t>(w) * h) {}
    Vec3& at(int x, int y) { return pixels[static_cast<std::size_t>(y) * width + x]; }
    const Vec3& at(int x, int y) const { return pixels[static_cast<std::size_t>(y) * width + x]; }
};

// Rows [begin, end) of an image, row 0 the bottom.
struct RowRange {
    int begin = 0;
    int end = 0;
    int size() const { return end - begin; }
};

// The pixels x0 <= x < x1, y0 <= y < y1 of an image, row 0 the bottom.
struct PixelRect {
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
    int width() const { return x1 - x0; }
    int height() const { return y1 - y0; }
};

// 8-bit RGB triples, row 0 the bottom: what a BMP holds.
struct RgbImage {
    int width = 0;
    int height = 0;
    LargeVector<std::uint8_t> rgb;  // 3 * width * height

    const std::uint8_t* at(int x, int y) const { return &rgb[3 * (static_cast<std::size_t>(y) * width + x)]; }
};

// The course's quantization: int(c * 255) truncated, clamped to 0..255.
// NaN maps to 0 so that nothing undefined reaches a byte. Written once for
// a channel and for a register of them: a max and a min of the scaled
// value give the same bytes as testing c (c * 255 is below 255 for every c
// below 1, and above 0 for every c above 0), and a run of them takes a
// register of channels at a time.
template <typename T>
T quantizedLevel(T channel) {
    const T scaled = channel * Real(255);
    const T low = select(scaled > 0, scaled, T{});
    return select(low < Real(255), low, T{} + Real(255));
}
inline std::uint8_t quantize(Real channel) {
    return static_cast<std::uint8_t>(static_cast<int>(quantizedLevel(channel)));
}

namespace quantize_detail {
using Levels = Lanes<std::int32_t, kRealLanes>;
using LevelBytes = Lanes<std::uint8_t, kRealLanes>;
// The low byte of each level (0 to 255, so the level itself): one byte
// shuffle, where a lane-wise conversion takes each lane out alone.
template <std::size_t... I>
LevelBytes lowBytesOf(const Levels& levels, std::index_sequence<I...>) {
    static_assert(std::endian::native == std::endian::little, "a level's low byte is its first");
    Lanes<std::uint8_t, 4 * kRealLanes> bytes;
    std::memcpy(&bytes, &levels, sizeof bytes);
    return __builtin_shufflevector(bytes, bytes, (4 * I)...);
}
}  // namespace quantize_detail

// quantize() of the n colours from `colours` side by side, into their 3n
// bytes from `rgb`: a Vec3's three channels are its bytes' order, so a run
// of colours is a run of channels, quantized a register at a time.
inline void quantizeRun(const Vec3* colours, std::size_t n, std::uint8_t* rgb) {
    static_assert(sizeof(Vec3) == 3 * sizeof(Real), "a run of colours is a run of channels");
    namespace d = quantize_detail;
    const auto* channels = reinterpret_cast<const unsigned char*>(colours);
    const std::size_t count = 3 * n;
    std::size_t c = 0;
    for (; c + kRealLanes <= count; c += kRealLanes) {
        RealLanes v;
        std::memcpy(&v, channels + c * sizeof(Real), sizeof v);
        const d::Levels levels = __builtin_convertvector(quantizedLevel(v), d::Levels);
        const d::LevelBytes bytes = d::lowBytesOf(levels, std::make_index_sequence<kRealLanes>{});
        std::memcpy(rgb + c, &bytes, sizeof bytes);
    }
    for (; c < count; ++c) {
        Real v;
        std::memcpy(&v, channels + c * sizeof(Real), sizeof v);
        rgb[c] = quantize(v);
    }
}
RgbImage quantize(const Image& image);

}  // namespace raycast
