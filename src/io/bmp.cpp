#include "raycast/io/bmp.h"

#include <array>
#include <bit>
#include <cstdint>
#include <cstdlib>

#include "raycast/core/error.h"
#include "raycast/core/memory.h"

namespace raycast {

namespace {

constexpr std::size_t kFileHeaderSize = 14;
constexpr std::size_t kInfoHeaderSize = 40;

// Little-endian fields, into the header's bytes.
char* put16(char* out, std::uint32_t v) {
    out[0] = static_cast<char>(v & 0xff);
    out[1] = static_cast<char>((v >> 8) & 0xff);
    return out + 2;
}
char* put32(char* out, std::uint32_t v) { return put16(put16(out, v & 0xffff), v >> 16); }

std::uint32_t get(std::string_view bytes, std::size_t offset, int size) {
    std::uint32_t v = 0;
    for (int i = size - 1; i >= 0; --i) v = (v << 8) | static_cast<std::uint8_t>(bytes[offset + i]);
    return v;
}

}  // namespace

std::size_t bmpFileSize(int width, int height) {
    return kFileHeaderSize + kInfoHeaderSize + (3 * static_cast<std::size_t>(width) + 3) / 4 * 4 * height;
}

void writeBmp(const RgbImage& image, const ByteSink& sink) {
    const std::size_t rowBytes = (3 * static_cast<std::size_t>(image.width) + 3) / 4 * 4;
    const std::size_t dataSize = bmpFileSize(image.width, image.height) - kFileHeaderSize - kInfoHeaderSize;
    PieceWriter out(sink);
    char* h = out.room(kFileHeaderSize + kInfoHeaderSize);
    *h++ = 'B', *h++ = 'M';
    h = put32(h, static_cast<std::uint32_t>(kFileHeaderSize + kInfoHeaderSize + dataSize));
    h = put32(h, 0);
    h = put32(h, kFileHeaderSize + kInfoHeaderSize);
    h = put32(h, kInfoHeaderSize);
    h = put32(h, static_cast<std::uint32_t>(image.width));
    h = put32(h, static_cast<std::uint32_t>(image.height));  // positive: bottom-up
    h = put16(h, 1);                                         // planes
    h = put16(h, 24);                                        // bits per pixel
    h = put32(h, 0);                                         // BI_RGB, uncompressed
    h = put32(h, static_cast<std::uint32_t>(dataSize));
    h = put32(h, 2835);  // 72 dpi, in pixels per metre
    h = put32(h, 2835);
    h = put32(h, 0);
    put32(h, 0);
    // The rows as they are stored, bottom-up, RGB turned into BGR (their
    // padding the room's zeros).
    for (int y = 0; y < image.height; ++y) {
        char* row = out.room(rowBytes);
        const std::uint8_t* p = image.rgb.data() + 3 * static_cast<std::size_t>(image.width) * y;
        for (int x = 0; x < image.width; ++x, p += 3, row += 3) {
            row[0] = static_cast<char>(p[2]);
            row[1] = static_cast<char>(p[1]);
            row[2] = static_cast<char>(p[0]);
        }
    }
    out.flush();
}

LargeString encodeBmp(const RgbImage& image) {
    return collectBytes([&](const ByteSink& sink) { writeBmp(image, sink); });
}

RgbImage decodeBmp(std::string_view bytes, const std::string& name) {
    auto fail = [&](const std::string& why) -> IoError { return IoError("'" + name + "' is not a readable BMP: " + why); };
    if (bytes.size() < kFileHeaderSize + kInfoHeaderSize || bytes.substr(0, 2) != "BM") throw fail("no BMP header");
    const std::uint32_t dataOffset = get(bytes, 10, 4);
    const std::uint32_t headerSize = get(bytes, 14, 4);
    const auto width = static_cast<std::int32_t>(get(bytes, 18, 4));
    const auto rawHeight = static_cast<std::int32_t>(get(bytes, 22, 4));
    const std::uint32_t bitsPerPixel = get(bytes, 28, 2);
    const std::uint32_t compression = get(bytes, 30, 4);
    if (headerSize < kInfoHeaderSize) throw fail("unsupported header");
    if (bitsPerPixel != 24 && bitsPerPixel != 32) throw fail(std::to_string(bitsPerPixel) + "-bit pixels unsupported");
    if (compression != 0 && !(compression == 3 && bitsPerPixel == 32)) throw fail("compressed pixels unsupported");
    // Where red, green and blue lie in a pixel: B, G, R but for BI_BITFIELDS
    // (3), whose masks (after a 40-byte header, or inside a larger one) say.
    std::array<std::size_t, 3> channelByte{2, 1, 0};
    if (compression == 3) {
        if (bytes.size() < kFileHeaderSize + kInfoHeaderSize + 12) throw fail("no colour masks");
        for (int c = 0; c < 3; ++c) {
            const std::uint32_t mask = get(bytes, kFileHeaderSize + kInfoHeaderSize + 4 * c, 4);
            const int shift = std::countr_zero(mask);
            if (mask == 0 || shift % 8 != 0 || mask >> shift != 0xff)
                throw fail("colour masks other than whole bytes unsupported");
            channelByte[c] = static_cast<std::size_t>(shift / 8);
        }
    }
    if (width <= 0 || rawHeight == 0 || rawHeight == INT32_MIN) throw fail("bad dimensions");
    const bool topDown = rawHeight < 0;
    const std::int64_t height = std::llabs(rawHeight);
    const std::size_t bytesPerPixel = bitsPerPixel / 8;
    const std::uint64_t rowBytes = (bytesPerPixel * static_cast<std::uint64_t>(width) + 3) / 4 * 4;
    if (dataOffset > bytes.size() || rowBytes * static_cast<std::uint64_t>(height) > bytes.size() - dataOffset)
        throw fail("truncated pixel data");
    RgbImage image{width, static_cast<int>(height), {}};
    image.rgb.resize(3 * static_cast<std::size_t>(width) * height);
    for (std::int64_t row = 0; row < height; ++row) {
        const std::int64_t y = topDown ? height - 1 - row : row;
        const std::size_t rowStart = dataOffset + row * rowBytes;
        for (std::int32_t x = 0; x < width; ++x) {
            const std::size_t p = rowStart + x * bytesPerPixel;
            std::uint8_t* out = &image.rgb[3 * (static_cast<std::size_t>(y) * width + x)];
            for (int c = 0; c < 3; ++c) out[c] = static_cast<std::uint8_t>(bytes[p + channelByte[c]]);
        }
    }
    return image;
}

}  // namespace raycast
