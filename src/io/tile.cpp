#include "raycast/io/tile.h"

#include <algorithm>
#include <cstring>
#include <vector>

#include "raycast/core/error.h"
#include "raycast/core/file_reader.h"
#include "raycast/core/hash.h"
#include "raycast/io/parse_number.h"
#include "checksum.h"

namespace raycast {

namespace {

// Format 2 added the pixels' checksum.
constexpr std::string_view kMagic = "raycast-tile 2";
constexpr std::string_view kFormerMagic = "raycast-tile 1";
// Longer header lines are not ours; the bound keeps hostile files cheap.
constexpr std::size_t kMaxHeaderLine = 1024;

// Reads the header line by line, each error at the line it concerns.
class HeaderReader {
public:
    HeaderReader(std::string_view bytes, const std::string& fileName) : bytes_(bytes), fileName_(fileName) {}

    // The rest of the line after `key` and one space.
    std::string_view field(std::string_view key) {
        const std::string_view text = nextLine();
        if (text.substr(0, key.size()) != key || text.size() == key.size() || text[key.size()] != ' ')
            fail(1, "expected '" + std::string(key) + " ...' (is this a raycast tile file?)");
        return text.substr(key.size() + 1);
    }
    void expect(std::string_view whole, const std::string& message) {
        if (nextLine() != whole) fail(1, message);
    }
    // Whitespace-separated integers of the current line, each checked.
    int integer(std::string_view text, int column, int low, int high, const std::string& what) const {
        int value = 0;
        if (!parseInt(text, value) || value < low || value > high)
            fail(column, what + " must be an integer " + std::to_string(low) + ".." + std::to_string(high) +
                             ", not " + quoteForMessage(text));
        return value;
    }
    [[noreturn]] void fail(int column, const std::string& message) const {
        throw InputError(FileLoc{fileName_, line_, column}, message);
    }
    std::string_view rest() const { return bytes_.substr(offset_); }

private:
    std::string_view nextLine() {
        ++line_;
        const std::size_t end = bytes_.find('\n', offset_);
        if (end == std::string_view::npos || end - offset_ > kMaxHeaderLine)
            fail(1, "truncated or not a raycast tile file");
        const std::string_view text = bytes_.substr(offset_, end - offset_);
        offset_ = end + 1;
        return text;
    }

    std::string_view bytes_;
    const std::string& fileName_;
    std::size_t offset_ = 0;
    int line_ = 0;
};

// Splits "A<sep>B" at the first separator; false when it is missing.
bool splitAt(std::string_view text, char separator, std::string_view& first, std::string_view& second) {
    const std::size_t at = text.find(separator);
    if (at == std::string_view::npos) return false;
    first = text.substr(0, at);
    second = text.substr(at + 1);
    return true;
}

// Eight lower-case hex digits.
std::string crcText(std::uint32_t crc) {
    static constexpr char kDigits[] = "0123456789abcdef";
    std::string text(8, '0');
    for (int k = 7; k >= 0; --k, crc >>= 4) text[k] = kDigits[crc & 15];
    return text;
}

}  // namespace

RowRange tileRows(int height, TileSpec tile) {
    const long long h = height;
    const int fromTop = static_cast<int>(h * tile.index / tile.count);
    const int toTop = static_cast<int>(h * (tile.index + 1) / tile.count);
    return {height - toTop, height - fromTop};
}

std::string encodeTile(const TileHeader& tile, const RgbImage& band) {
    const RowRange rows = tileRows(tile.height, tile.tile);
    std::string out;
    out.append(kMagic).append("\n");
    out.append("scene ").append(tile.scene).append("\n");
    out.append("settings ").append(tile.settings).append("\n");
    out.append("size ").append(std::to_string(tile.width)).append(" ").append(std::to_string(tile.height)).append("\n");
    out.append("tile ")
        .append(std::to_string(tile.tile.index))
        .append("/")
        .append(std::to_string(tile.tile.count))
        .append("\n");
    const std::string_view pixels(reinterpret_cast<const char*>(band.rgb.data()), band.rgb.size());
    out.append("rows ").append(std::to_string(rows.begin)).append(" ").append(std::to_string(rows.end)).append("\n");
    out.append("pixels crc32 ").append(crcText(crc32(pixels))).append("\n\n");
    out.append(pixels);
    return out;
}

std::size_t TileHeader::pixelBytes() const {
    return 3 * static_cast<std::size_t>(width) * static_cast<std::size_t>(tileRows(height, tile).size());
}

DecodedTileHeader decodeTileHeader(std::string_view bytes, const std::string& fileName) {
    if (bytes.substr(0, kFormerMagic.size() + 1) == std::string(kFormerMagic) + "\n")
        throw InputError(FileLoc{fileName, 1, 1}, "a tile of an earlier raycast, whose tiles carry no checksum: "
                                                  "render it again");
    if (bytes.substr(0, kMagic.size() + 1) != std::string(kMagic) + "\n")
        throw InputError(FileLoc{fileName, 1, 1},
                         "not a raycast tile file (it should begin with '" + std::string(kMagic) + "')");
    HeaderReader reader(bytes, fileName);
    reader.expect(kMagic, "not a raycast tile file");
    TileHeader tile;
    tile.scene = std::string(reader.field("scene"));
    tile.settings = std::string(reader.field("settings"));

    std::string_view a, b;
    const std::string_view size = reader.field("size");
    if (!splitAt(size, ' ', a, b)) reader.fail(6, "expected 'size WIDTH HEIGHT'");
    tile.width = reader.integer(a, 6, 1, int{kMaxPixels}, "the width");
    tile.height = reader.integer(b, 7 + static_cast<int>(a.size()), 1, int{kMaxPixels}, "the height");
    if (static_cast<long long>(tile.width) * tile.height > kMaxPixels)
        reader.fail(6, "the image is larger than 2^28 pixels");

    const std::string_view spec = reader.field("tile");
    if (!splitAt(spec, '/', a, b)) reader.fail(6, "expected 'tile K/N'");
    tile.tile.count = reader.integer(b, 7 + static_cast<int>(a.size()), 1, tile.height, "N");
    tile.tile.index = reader.integer(a, 6, 0, tile.tile.count - 1, "K");

    const RowRange rows = tileRows(tile.height, tile.tile);
    reader.expect("rows " + std::to_string(rows.begin) + " " + std::to_string(rows.end),
                  "expected 'rows " + std::to_string(rows.begin) + " " + std::to_string(rows.end) + "', the rows of tile " +
                      std::string(spec) + " of a " + std::to_string(tile.height) + "-row image");
    const std::string_view crc = reader.field("pixels");
    if (crc.size() != 14 || crc.substr(0, 6) != "crc32 " ||
        crc.substr(6).find_first_not_of("0123456789abcdef") != std::string_view::npos)
        reader.fail(8, "expected 'pixels crc32 ' and eight hex digits");
    tile.pixelsCrc = static_cast<std::uint32_t>(std::stoul(std::string(crc.substr(6)), nullptr, 16));
    reader.expect("", "expected the blank line that ends the header");
    return {std::move(tile), bytes.size() - reader.rest().size()};
}

TileFile decodeTile(std::string_view bytes, const std::string& fileName) {
    DecodedTileHeader decoded = decodeTileHeader(bytes, fileName);
    const std::string_view pixels = bytes.substr(decoded.pixelOffset);
    const std::size_t expected = decoded.header.pixelBytes();
    if (pixels.size() != expected)
        throw InputError(FileLoc{fileName, 1, 1}, "holds " + std::to_string(pixels.size()) + " bytes of pixels, not " +
                                                      std::to_string(expected) + " (truncated or damaged)");
    checkTilePixels(decoded.header, pixels, fileName);
    TileFile tile{std::move(decoded.header), {}};
    tile.band = RgbImage{tile.width, tileRows(tile.height, tile.tile).size(),
                         LargeVector<std::uint8_t>(pixels.begin(), pixels.end())};
    return tile;
}

void checkTilePixels(const TileHeader& header, std::string_view pixels, const std::string& fileName) {
    if (crc32(pixels) != header.pixelsCrc)
        throw InputError(FileLoc{fileName, 7, 1}, "its pixels are not those its header's checksum was made of "
                                                  "(damaged): render tile " + std::to_string(header.tile.index) + "/" +
                                                  std::to_string(header.tile.count) + " again");
}

void checkTileSet(const std::vector<TileHeader>& tiles, const std::vector<std::string>& fileNames) {
    if (tiles.empty()) throw UsageError("merge needs at least one tile");
    const TileHeader& first = tiles.front();
    // Line numbers of the header fields, for messages that point at them.
    constexpr int kSceneLine = 2, kSettingsLine = 3, kSizeLine = 4, kTileLine = 5;
    const auto differs = [&](std::size_t i, int line, const std::string& what, const std::string& mine,
                             const std::string& theirs) {
        throw InputError(FileLoc{fileNames[i], line, 1}, what + " " + quoteForMessage(mine) + " does not match " +
                                                             quoteForMessage(theirs) + " in " + fileNames[0] +
                                                             ": the tiles are not from one render");
    };
    const auto sizeOf = [](const TileHeader& t) { return std::to_string(t.width) + " " + std::to_string(t.height); };
    for (std::size_t i = 0; i < tiles.size(); ++i) {
        const TileHeader& t = tiles[i];
        if (t.scene != first.scene) differs(i, kSceneLine, "the scene fingerprint", t.scene, first.scene);
        if (t.settings != first.settings) differs(i, kSettingsLine, "the settings line", t.settings, first.settings);
        if (t.width != first.width || t.height != first.height)
            differs(i, kSizeLine, "the image size", sizeOf(t), sizeOf(first));
        if (t.tile.count != first.tile.count)
            differs(i, kTileLine, "the tile count", std::to_string(t.tile.count), std::to_string(first.tile.count));
    }
    // By index (argument order among equals), without a table as long as the
    // tile count: a tiny forged file may claim 2^28 tiles.
    std::vector<std::size_t> byIndex(tiles.size());
    for (std::size_t i = 0; i < byIndex.size(); ++i) byIndex[i] = i;
    std::stable_sort(byIndex.begin(), byIndex.end(),
                     [&](std::size_t a, std::size_t b) { return tiles[a].tile.index < tiles[b].tile.index; });
    for (std::size_t n = 1; n < byIndex.size(); ++n)
        if (tiles[byIndex[n]].tile.index == tiles[byIndex[n - 1]].tile.index) {
            const TileHeader& t = tiles[byIndex[n]];
            throw InputError(FileLoc{fileNames[byIndex[n]], kTileLine, 1},
                             "tile " + std::to_string(t.tile.index) + "/" + std::to_string(t.tile.count) +
                                 " overlaps: it is also in " + fileNames[byIndex[n - 1]]);
        }
    const long long missingCount = static_cast<long long>(first.tile.count) - static_cast<long long>(tiles.size());
    if (missingCount > 0) {
        std::string missing;
        int listed = 0, expected = 0;
        for (std::size_t n = 0; n <= byIndex.size() && listed < 10; ++n) {
            const int next = n < byIndex.size() ? tiles[byIndex[n]].tile.index : first.tile.count;
            for (; expected < next && listed < 10; ++expected, ++listed)
                missing += (missing.empty() ? "" : ", ") + std::to_string(expected);
            expected = next + 1;
        }
        throw Error(ExitCode::Input, "error: incomplete: " + std::to_string(missingCount) + " of " +
                                         std::to_string(first.tile.count) + " tiles missing (" + missing +
                                         (missingCount > listed ? ", ..." : "") + ")");
    }
}

RgbImage mergeTiles(const std::vector<TileFile>& tiles, const std::vector<std::string>& fileNames) {
    checkTileSet(std::vector<TileHeader>(tiles.begin(), tiles.end()), fileNames);
    const TileFile& first = tiles.front();
    RgbImage image{first.width, first.height, LargeVector<std::uint8_t>(3 * std::size_t(first.width) * first.height)};
    for (const TileFile& t : tiles) {
        const RowRange rows = tileRows(t.height, t.tile);
        std::copy(t.band.rgb.begin(), t.band.rgb.end(),
                  image.rgb.begin() + static_cast<std::ptrdiff_t>(3 * std::size_t(t.width) * rows.begin));
    }
    return image;
}

void Fingerprint::begin() {
    running_ = splitMix64(hash_);
    size_ = 0;
    pendingBytes_ = 0;
}

void Fingerprint::absorb(const char* word) {
    std::uint64_t w;
    std::memcpy(&w, word, 8);
    running_ = splitMix64(running_ ^ w);
}

void Fingerprint::feed(std::string_view piece) {
    size_ += piece.size();
    std::size_t i = 0;
    for (; pendingBytes_ > 0 && pendingBytes_ < 8 && i < piece.size(); ++i) pending_[pendingBytes_++] = piece[i];
    if (pendingBytes_ == 8) {
        absorb(pending_);
        pendingBytes_ = 0;
    }
    for (; i + 8 <= piece.size(); i += 8) absorb(piece.data() + i);
    for (; i < piece.size(); ++i) pending_[pendingBytes_++] = piece[i];
}

void Fingerprint::end() {
    // The last word padded with zeros, then the size, so that contents which
    // differ only in trailing zeros, or split otherwise, differ.
    std::fill(pending_ + pendingBytes_, pending_ + 8, '\0');
    absorb(pending_);
    hash_ = splitMix64(running_ ^ size_);
}

void Fingerprint::addFile(const std::string& path) {
    FileReader file(path);
    std::vector<char> buffer(file.chunkSize());
    begin();
    for (std::size_t n; (n = file.read(buffer.data(), buffer.size())) > 0;) feed({buffer.data(), n});
    end();
}

std::string Fingerprint::hex() const {
    static constexpr char kHex[] = "0123456789abcdef";
    std::string hex(16, '0');
    std::uint64_t h = hash_;
    for (int d = 15; d >= 0; --d, h >>= 4) hex[static_cast<std::size_t>(d)] = kHex[h & 15];
    return hex;
}

}  // namespace raycast
