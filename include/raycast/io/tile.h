#pragma once
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "raycast/core/image.h"

namespace raycast {

// A render split into horizontal bands that separate processes or machines
// render (`--tile K/N`) and `raycast merge` puts back together (README, "Tiles").

// Tile K of N, K counted from 0.
struct TileSpec {
    int index = 0;
    int count = 1;
};

// Band K of N, band 0 at the top: the rows split as evenly as integers allow,
// so every band of an N <= height split holds at least one row.
RowRange tileRows(int height, TileSpec tile);

// What a tile file says about itself. `scene` and `settings` are what the
// pixel bytes depend on, so that tiles of different renders are never merged.
struct TileHeader {
    std::string scene;     // Fingerprint of the scene and mesh files
    std::string settings;  // e.g. "raycast=1.0.0 real=double spp=4 seed=0"
    int width = 0;
    int height = 0;  // of the whole image
    TileSpec tile;
    std::uint32_t pixelsCrc = 0;  // CRC-32 of the pixel bytes (read; encodeTile computes it)

    // The band's pixel bytes: 3 x width x its rows.
    std::size_t pixelBytes() const;
};

struct TileFile : TileHeader {
    RgbImage band;  // width x tileRows(height, tile).size(), row 0 the band's bottom
};

// A short text header, a blank line, then the band's RGB bytes.
std::string encodeTile(const TileHeader& header, const RgbImage& band);
inline std::string encodeTile(const TileFile& tile) { return encodeTile(tile, tile.band); }
// InputError (at the header line) for anything that is not such a file.
TileFile decodeTile(std::string_view bytes, const std::string& fileName);

// The header at the start of `bytes` (which may stop anywhere after it) and
// the offset of the pixels that follow it; InputError as decodeTile.
struct DecodedTileHeader {
    TileHeader header;
    std::size_t pixelOffset = 0;
};
DecodedTileHeader decodeTileHeader(std::string_view bytes, const std::string& fileName);
// InputError unless `pixels` are those whose checksum the header holds.
void checkTilePixels(const TileHeader& header, std::string_view pixels, const std::string& fileName);
// A header is at most this long: reading this much of a file is enough.
constexpr std::size_t kMaxTileHeaderBytes = 8 * 1024;

// InputError unless the tiles are exactly tiles 0..N-1 of one render: none
// missing, none twice, the same scene, settings and size. `fileNames[i]`
// names `tiles[i]` in the messages.
void checkTileSet(const std::vector<TileHeader>& tiles, const std::vector<std::string>& fileNames);

// The whole image from tiles in memory (checkTileSet first).
RgbImage mergeTiles(const std::vector<TileFile>& tiles, const std::vector<std::string>& fileNames);

// A 64-bit hash of contents added in order (the scene's files), shown as 16
// hex digits: enough to tell one scene from another, not a cryptographic
// guarantee.
class Fingerprint {
public:
    void add(std::string_view content) {
        begin();
        feed(content);
        end();
    }
    // The same for a content that arrives in pieces: begin(), feed() each
    // piece in order, end(). The pieces' sizes do not matter.
    void begin();
    void feed(std::string_view piece);
    void end();
    // add() of the file's content, read a piece at a time (never whole).
    void addFile(const std::string& path);
    std::string hex() const;

private:
    void absorb(const char* word);

    std::uint64_t hash_ = 0x9e3779b97f4a7c15ULL;
    std::uint64_t running_ = 0, size_ = 0;  // of the content being fed
    char pending_[8] = {};                  // the bytes of a word not yet complete
    std::size_t pendingBytes_ = 0;
};

}  // namespace raycast
