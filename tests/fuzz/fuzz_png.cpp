// libFuzzer target: the buffer is an image file for `raycast diff` (decoded as
// PNG, once more as PNG with every chunk's CRC made right, so that mutations
// get past the CRCs into the header and the zlib stream, then as PPM), and
// also data for the zlib encoder and inflater.
//
// raycast::IoError is the expected answer to a bad file; any other
// exception, a sanitizer report, a crash, a leak or a timeout (the inflater
// must stay linear) is a bug. An image that decodes must have the size its
// bytes claim and come back the same through each of the three encoders; the
// buffer must come back the same through zlibCompress and zlibDecompress, and
// the inflater, told one byte fewer, must refuse that stream; otherwise
// __builtin_trap().
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "io/checksum.h"
#include "io/deflate.h"
#include "raycast/core/error.h"
#include "raycast/io/image_format.h"
#include "io/inflate.h"
#include "raycast/io/png.h"
#include "raycast/io/ppm.h"

namespace {

using raycast::RgbImage;

void checkImage(const RgbImage& image) {
    if (image.width < 1 || image.height < 1 || image.rgb.size() != 3 * std::size_t(image.width) * image.height)
        __builtin_trap();
    for (const auto format : {raycast::ImageFormat::Bmp, raycast::ImageFormat::Png, raycast::ImageFormat::Ppm}) {
        const raycast::LargeString bytes = raycast::encodeImage(image, format);
        const RgbImage back = raycast::decodeImage({bytes.data(), bytes.size()}, "again");
        if (back.width != image.width || back.height != image.height || back.rgb != image.rgb) __builtin_trap();
    }
}

// The bytes with the CRC of each whole chunk after the signature recomputed.
std::string withRightCrcs(std::string_view bytes) {
    std::string out(bytes);
    for (std::size_t at = 8; at + 12 <= out.size();) {
        const std::size_t length = std::size_t(std::uint8_t(out[at])) << 24 | std::size_t(std::uint8_t(out[at + 1])) << 16 |
                                   std::size_t(std::uint8_t(out[at + 2])) << 8 | std::uint8_t(out[at + 3]);
        if (length > out.size() - at - 12) break;
        const std::uint32_t crc = raycast::crc32(std::string_view(out).substr(at + 4, 4 + length));
        for (int i = 0; i < 4; ++i) out[at + 8 + length + i] = static_cast<char>(crc >> (24 - 8 * i));
        at += 12 + length;
    }
    return out;
}

template <typename Decode>
void tryDecode(Decode decode, std::string_view bytes) {
    try {
        checkImage(decode(bytes, "fuzz"));
    } catch (const raycast::IoError&) {
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string_view bytes(reinterpret_cast<const char*>(data), size);
    tryDecode(raycast::decodePng, bytes);
    tryDecode(raycast::decodePng, withRightCrcs(bytes));
    tryDecode(raycast::decodePpm, bytes);
    // The raw inflater, on the buffer after a 2-byte zlib header that passes its check.
    try {
        std::string stream("\x78\x9c", 2);
        stream.append(bytes);
        (void)raycast::zlibDecompress(stream, size * 4);
    } catch (const raycast::IoError&) {
    }
    const raycast::LargeString z = raycast::zlibCompress(bytes);
    const std::string_view stream(z.data(), z.size());
    if (std::string_view(raycast::zlibDecompress(stream, size).data(), size) != bytes) __builtin_trap();
    try {
        if (size > 0) (void)raycast::zlibDecompress(stream, size - 1);
        if (size > 0) __builtin_trap();
    } catch (const raycast::IoError&) {
    }
    return 0;
}
