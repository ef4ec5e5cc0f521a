#include "raycast/io/tile_merge.h"

#include <algorithm>
#include <cstring>

#include "raycast/core/error.h"
#include "raycast/core/file_reader.h"
#include "raycast/io/tile.h"

namespace raycast {

namespace {

// The header at the start of a tile file, checked against the file's size,
// and the bytes read past it (the first pixels).
struct TileStart {
    DecodedTileHeader decoded;
    std::string head;
};

TileStart readStart(FileReader& file, const std::string& name) {
    TileStart start;
    start.head.resize(static_cast<std::size_t>(std::min<std::uint64_t>(file.size(), kMaxTileHeaderBytes)));
    start.head.resize(file.read(start.head.data(), start.head.size()));
    start.decoded = decodeTileHeader(start.head, name);
    const std::uint64_t pixels = file.size() - start.decoded.pixelOffset;
    if (pixels != start.decoded.header.pixelBytes())
        throw InputError(FileLoc{name, 1, 1}, "holds " + std::to_string(pixels) + " bytes of pixels, not " +
                                                  std::to_string(start.decoded.header.pixelBytes()) +
                                                  " (truncated or damaged)");
    return start;
}

// Tile `name`'s band into `image`, its rows in place.
void readBand(const std::string& name, const TileHeader& expected, RgbImage& image) {
    FileReader file(name);
    const TileStart start = readStart(file, name);
    const TileHeader& h = start.decoded.header;
    if (h.tile.index != expected.tile.index || h.pixelBytes() != expected.pixelBytes())
        throw IoError("cannot read '" + name + "': it changed while merging");
    std::uint8_t* into = image.rgb.data() + 3 * std::size_t(h.width) * tileRows(h.height, h.tile).begin;
    const std::string_view first = std::string_view(start.head).substr(start.decoded.pixelOffset);
    std::memcpy(into, first.data(), first.size());
    const std::size_t rest = h.pixelBytes() - first.size();
    if (file.read(reinterpret_cast<char*>(into + first.size()), rest) != rest)
        throw IoError("cannot read '" + name + "': it changed while merging");
    checkTilePixels(h, {reinterpret_cast<const char*>(into), h.pixelBytes()}, name);
}

}  // namespace

RgbImage mergeTileFiles(const std::vector<std::string>& fileNames) {
    // Two passes, each file open in turn: a merge of thousands of tiles
    // stays far from the limit of open files, and only the image is held.
    std::vector<TileHeader> headers;
    for (const std::string& name : fileNames) {
        FileReader file(name);
        headers.push_back(readStart(file, name).decoded.header);
    }
    checkTileSet(headers, fileNames);
    const TileHeader& first = headers.front();
    RgbImage image{first.width, first.height, LargeVector<std::uint8_t>(3 * std::size_t(first.width) * first.height)};
    for (std::size_t i = 0; i < fileNames.size(); ++i) readBand(fileNames[i], headers[i], image);
    return image;
}

}  // namespace raycast
