// libFuzzer target: the buffer is a tile file (`raycast merge` reads them from
// other machines), decoded as `fuzz.tile`.
//
// raycast::InputError is the expected answer to bad input; any other
// exception, a sanitizer report, a crash or a leak is a bug. A tile that
// decodes must hold exactly its band's bytes, encode back to a file that
// decodes to the same tile, and merge, alone, into either an InputError (it
// is one of several tiles) or an image of its size; otherwise __builtin_trap().
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "raycast/core/error.h"
#include "raycast/io/tile.h"

namespace {

bool sameTile(const raycast::TileFile& a, const raycast::TileFile& b) {
    return a.scene == b.scene && a.settings == b.settings && a.width == b.width && a.height == b.height &&
           a.tile.index == b.tile.index && a.tile.count == b.tile.count && a.band.width == b.band.width &&
           a.band.height == b.band.height && a.band.rgb == b.band.rgb;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string_view bytes(reinterpret_cast<const char*>(data), size);
    raycast::TileFile tile;
    try {
        tile = raycast::decodeTile(bytes, "fuzz.tile");
    } catch (const raycast::InputError&) {
        return 0;
    }
    const raycast::RowRange rows = raycast::tileRows(tile.height, tile.tile);
    if (tile.band.width != tile.width || tile.band.height != rows.size() ||
        tile.band.rgb.size() != 3 * static_cast<std::size_t>(tile.width) * rows.size())
        __builtin_trap();
    if (!sameTile(raycast::decodeTile(raycast::encodeTile(tile), "again.tile"), tile)) __builtin_trap();
    try {
        const raycast::RgbImage image = raycast::mergeTiles({tile}, {"fuzz.tile"});
        if (tile.tile.count != 1 || image.width != tile.width || image.height != tile.height ||
            image.rgb != tile.band.rgb)
            __builtin_trap();
    } catch (const raycast::Error& e) {
        if (e.code() != raycast::ExitCode::Input || tile.tile.count == 1) __builtin_trap();
    }
    return 0;
}
