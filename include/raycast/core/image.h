#pragma once
#include <cstdint>
#include <vector>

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
// NaN maps to 0 so that nothing undefined reaches a byte. (Inline: three
// calls per pixel.)
inline std::uint8_t quantize(Real channel) {
    if (!(channel > 0)) return 0;
    if (channel >= 1) return 255;
    return static_cast<std::uint8_t>(static_cast<int>(channel * 255));
}
RgbImage quantize(const Image& image);

}  // namespace raycast
