#include "raycast/tile_merge.h"

#include "raycast/error.h"
#include "raycast/input_file.h"
#include "raycast/tile.h"

namespace raycast {

namespace {

// The header of the tile file `name`, checked against the file's size.
DecodedTileHeader readHeader(const InputFile& file, const std::string& name) {
    std::string head(std::min(file.size(), kMaxTileHeaderBytes), '\0');
    head.resize(file.readAt(0, head.data(), head.size()));
    DecodedTileHeader decoded = decodeTileHeader(head, name);
    const std::size_t pixels = file.size() - decoded.pixelOffset;
    if (pixels != decoded.header.pixelBytes())
        throw InputError(FileLoc{name, 1, 1}, "holds " + std::to_string(pixels) + " bytes of pixels, not " +
                                                  std::to_string(decoded.header.pixelBytes()) +
                                                  " (truncated or damaged)");
    return decoded;
}

}  // namespace

RgbImage mergeTileFiles(const std::vector<std::string>& fileNames) {
    // Two passes, each file open in turn: a merge of thousands of tiles
    // stays far from the limit of open files.
    std::vector<TileHeader> headers;
    std::vector<std::size_t> offsets;
    for (const std::string& name : fileNames) {
        DecodedTileHeader decoded = readHeader(InputFile(name), name);
        headers.push_back(std::move(decoded.header));
        offsets.push_back(decoded.pixelOffset);
    }
    checkTileSet(headers, fileNames);
    const TileHeader& first = headers.front();
    RgbImage image{first.width, first.height, LargeVector<std::uint8_t>(3 * std::size_t(first.width) * first.height)};
    for (std::size_t i = 0; i < fileNames.size(); ++i) {
        const TileHeader& h = headers[i];
        std::uint8_t* into = image.rgb.data() + 3 * std::size_t(h.width) * tileRows(h.height, h.tile).begin;
        if (InputFile(fileNames[i]).readAt(offsets[i], into, h.pixelBytes()) != h.pixelBytes())
            throw IoError("cannot read '" + fileNames[i] + "': it changed while merging");
    }
    return image;
}

}  // namespace raycast
