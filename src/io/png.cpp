#include "raycast/io/png.h"

#include <cstdint>

#include "io/checksum.h"
#include "io/deflate.h"
#include "raycast/core/error.h"
#include "io/inflate.h"
#include "io/png_filter.h"

namespace raycast {

namespace {

constexpr std::string_view kSignature("\x89PNG\r\n\x1a\n", 8);
// Big enough that the per-chunk overhead is nothing, small enough for
// readers that hold one chunk at a time.
constexpr std::size_t kIdatChunk = 1 << 18;
constexpr std::uint32_t kMaxChunkLength = 0x7fffffff;  // PNG's limit, 2^31 - 1

void put32(LargeString& out, std::uint32_t v) {
    for (int shift = 24; shift >= 0; shift -= 8) out.push_back(static_cast<char>((v >> shift) & 0xff));
}

std::uint32_t get32(std::string_view b, std::size_t at) {
    std::uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v = (v << 8) | static_cast<std::uint8_t>(b[at + i]);
    return v;
}

void putChunk(LargeString& out, std::string_view type, std::string_view data) {
    put32(out, static_cast<std::uint32_t>(data.size()));
    const std::size_t start = out.size();
    out.append(type.data(), type.size());
    out.append(data.data(), data.size());
    put32(out, crc32(std::string_view(out.data() + start, out.size() - start)));
}

// The rows top to bottom, each filtered, as the zlib stream's input.
LargeString filteredRows(const RgbImage& image) {
    const std::size_t rowBytes = 3 * static_cast<std::size_t>(image.width);
    LargeString rows;
    rows.reserve((rowBytes + 1) * image.height);
    const std::uint8_t* previous = nullptr;
    for (int y = image.height - 1; y >= 0; --y) {
        const std::uint8_t* row = image.rgb.data() + rowBytes * y;
        appendFilteredRow(rows, row, previous, rowBytes, 3);
        previous = row;
    }
    return rows;
}

struct Header {
    std::uint32_t width = 0, height = 0;
    int channels = 0;
};

class PngReader {
public:
    PngReader(std::string_view bytes, const std::string& name) : bytes_(bytes), name_(name) {}
    RgbImage read();

private:
    IoError fail(const std::string& why) const { return IoError("'" + name_ + "' is not a readable PNG: " + why); }
    void readHeader(std::string_view data);
    RgbImage pixels(const LargeString& rows) const;

    std::string_view bytes_;
    const std::string& name_;
    Header header_;
};

void PngReader::readHeader(std::string_view data) {
    if (data.size() != 13) throw fail("IHDR is " + std::to_string(data.size()) + " bytes, not 13");
    header_.width = get32(data, 0);
    header_.height = get32(data, 4);
    const int depth = static_cast<std::uint8_t>(data[8]), colour = static_cast<std::uint8_t>(data[9]);
    if (header_.width == 0 || header_.height == 0 || header_.width > kMaxChunkLength || header_.height > kMaxChunkLength)
        throw fail("bad dimensions");
    if (static_cast<long long>(header_.width) * header_.height > kMaxPixels)
        throw fail(std::to_string(header_.width) + "x" + std::to_string(header_.height) +
                   " pixels are more than the limit of 2^28");
    if (depth != 8) throw fail(std::to_string(depth) + "-bit samples unsupported (only 8-bit)");
    if (colour != 2 && colour != 6) throw fail("colour type " + std::to_string(colour) + " unsupported (only RGB and RGBA)");
    if (data[10] != 0 || data[11] != 0) throw fail("unknown compression or filter method");
    if (data[12] != 0) throw fail("interlaced images unsupported");
    header_.channels = colour == 2 ? 3 : 4;
}

RgbImage PngReader::pixels(const LargeString& rows) const {
    const std::size_t width = header_.width, rowBytes = width * header_.channels;
    RgbImage image{static_cast<int>(header_.width), static_cast<int>(header_.height), {}};
    image.rgb.resize(3 * width * header_.height);
    for (std::size_t r = 0; r < header_.height; ++r) {
        const char* in = rows.data() + r * (rowBytes + 1) + 1;
        std::uint8_t* out = image.rgb.data() + 3 * width * (header_.height - 1 - r);
        for (std::size_t x = 0; x < width; ++x, in += header_.channels, out += 3)
            for (int c = 0; c < 3; ++c) out[c] = static_cast<std::uint8_t>(in[c]);
    }
    return image;
}

RgbImage PngReader::read() {
    if (bytes_.substr(0, kSignature.size()) != kSignature) throw fail("no PNG signature");
    LargeString idat;
    enum class Stage { Start, Header, Data, AfterData, End } stage = Stage::Start;
    for (std::size_t at = kSignature.size(); stage != Stage::End;) {
        if (bytes_.size() - at < 12) throw fail(at == bytes_.size() ? "it ends before IEND" : "truncated chunk header");
        const std::uint32_t length = get32(bytes_, at);
        const std::string type(bytes_.substr(at + 4, 4));
        for (const char c : type)
            if (!((c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z'))) throw fail("a chunk type that is not four letters");
        if (length > kMaxChunkLength || length > bytes_.size() - at - 12) throw fail("chunk '" + type + "' is truncated");
        const std::string_view data = bytes_.substr(at + 8, length);
        if (crc32(bytes_.substr(at + 4, 4 + length)) != get32(bytes_, at + 8 + length))
            throw fail("chunk '" + type + "' fails its CRC");
        at += 12 + length;
        if (stage == Stage::Start && type != "IHDR") throw fail("the first chunk is not IHDR");
        if (type == "IHDR") {
            if (stage != Stage::Start) throw fail("a second IHDR");
            readHeader(data);
            stage = Stage::Header;
        } else if (type == "IDAT") {
            if (stage == Stage::AfterData) throw fail("IDAT chunks are not consecutive");
            idat.append(data.data(), data.size());
            stage = Stage::Data;
        } else if (type == "IEND") {
            if (stage != Stage::Data && stage != Stage::AfterData) throw fail("IEND before any IDAT");
            if (at != bytes_.size()) throw fail("bytes follow IEND");
            stage = Stage::End;
        } else {
            const bool critical = (type[0] & 0x20) == 0;
            if (critical && type != "PLTE") throw fail("critical chunk '" + type + "' unsupported");
            if (stage == Stage::Data) stage = Stage::AfterData;
        }
    }
    const std::size_t rowBytes = std::size_t(header_.width) * header_.channels;
    LargeString rows;
    try {
        rows = zlibDecompress(std::string_view(idat.data(), idat.size()), (rowBytes + 1) * header_.height);
    } catch (const IoError& e) {
        throw fail(e.reason());
    }
    if (!unfilterRows(rows.data(), header_.height, rowBytes, header_.channels)) throw fail("a row filter type above 4");
    return pixels(rows);
}

}  // namespace

LargeString encodePng(const RgbImage& image) {
    LargeString out(kSignature.data(), kSignature.size());
    LargeString header;
    put32(header, static_cast<std::uint32_t>(image.width));
    put32(header, static_cast<std::uint32_t>(image.height));
    header += std::string_view("\x08\x02\x00\x00\x00", 5);  // 8-bit RGB, deflate, filter set 0, not interlaced
    putChunk(out, "IHDR", std::string_view(header.data(), header.size()));
    const LargeString rows = filteredRows(image);
    const LargeString stream = zlibCompress(std::string_view(rows.data(), rows.size()));
    for (std::size_t at = 0; at < stream.size(); at += kIdatChunk)
        putChunk(out, "IDAT", std::string_view(stream.data() + at, std::min(kIdatChunk, stream.size() - at)));
    putChunk(out, "IEND", {});
    return out;
}

RgbImage decodePng(std::string_view bytes, const std::string& name) { return PngReader(bytes, name).read(); }

}  // namespace raycast
