// Tiles: the bands of --tile K/N, the tile file, and what merge accepts.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "check.h"
#include "raycast/core/error.h"
#include "raycast/io/tile.h"

using namespace raycast;

namespace {

TileFile makeTile(int width, int height, TileSpec spec) {
    const RowRange rows = tileRows(height, spec);
    TileFile tile{"0123456789abcdef", "spp=1", width, height, spec, 0, {width, rows.size(), {}}};
    for (int j = rows.begin; j < rows.end; ++j)
        for (int i = 0; i < width; ++i)
            for (int c = 0; c < 3; ++c) tile.band.rgb.push_back(static_cast<std::uint8_t>(i * 7 + j * 13 + c));
    return tile;
}

// CRC-32 (ISO 3309, reflected 0xEDB88320) bit by bit: the check the header
// must hold, computed apart from the program's table-driven one.
std::uint32_t crc32Of(std::string_view bytes) {
    std::uint32_t crc = 0xffffffffu;
    for (const char c : bytes) {
        crc ^= static_cast<std::uint8_t>(c);
        for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xedb88320u & (0u - (crc & 1u)));
    }
    return ~crc;
}

bool refused(const std::vector<TileFile>& tiles) {
    try {
        mergeTiles(tiles, std::vector<std::string>(tiles.size(), "t"));
    } catch (const Error& e) {
        return e.code() == ExitCode::Input;
    }
    return false;
}

}  // namespace

TEST(bands_cover_every_row_once_top_first_and_differ_by_at_most_one_row) {
    for (int height = 1; height <= 40; ++height)
        for (int count = 1; count <= height; ++count) {
            int next = height;  // band 0 ends at the top
            int smallest = height, largest = 0;
            for (int k = 0; k < count; ++k) {
                const RowRange rows = tileRows(height, {k, count});
                CHECK_EQ(rows.end, next);
                CHECK(rows.size() >= 1);
                smallest = std::min(smallest, rows.size());
                largest = std::max(largest, rows.size());
                next = rows.begin;
            }
            CHECK_EQ(next, 0);
            CHECK(largest - smallest <= 1);
        }
}

TEST(bands_of_the_largest_image_do_not_overflow) {
    const int height = 1 << 28;
    const RowRange last = tileRows(height, {height - 1, height});
    CHECK_EQ(last.begin, 0);
    CHECK_EQ(last.end, 1);
}

TEST(a_tile_file_reads_back_as_written) {
    const TileFile tile = makeTile(5, 9, {2, 4});
    const TileFile back = decodeTile(encodeTile(tile), "t.tile");
    CHECK(back.scene == tile.scene);
    CHECK(back.settings == tile.settings);
    CHECK_EQ(back.width, 5);
    CHECK_EQ(back.height, 9);
    CHECK_EQ(back.tile.index, 2);
    CHECK_EQ(back.tile.count, 4);
    CHECK(back.band.rgb == tile.band.rgb);
}

TEST(every_damaged_header_line_is_refused_at_its_line) {
    const std::string good = encodeTile(makeTile(5, 9, {2, 4}));
    const std::vector<std::pair<std::string, std::string>> edits = {
        {"raycast-tile 2", "raycast-tile 3"}, {"raycast-tile 2", "raycast-tile 1"}, {"scene ", "scenery "},
        {"settings ", "setting "},          {"size 5 9", "size 5 0"},   {"size 5 9", "size 5"},
        {"tile 2/4", "tile 4/4"},           {"tile 2/4", "tile 2/10"},  {"tile 2/4", "tile 2"},
        {"rows ", "rows 0"},                {"pixels crc32 ", "pixels crc "}, {"pixels crc32 ", "pixels crc32 x"},
    };
    for (const auto& [from, to] : edits) {
        std::string bad = good;
        bad.replace(bad.find(from), from.size(), to);
        bool thrown = false;
        try {
            decodeTile(bad, "t.tile");
        } catch (const InputError& e) {
            thrown = std::string(e.what()).rfind("t.tile:", 0) == 0;
        }
        CHECK(thrown);
    }
    for (const std::size_t cut : {std::size_t(0), std::size_t(10), good.size() - 1}) {
        bool thrown = false;
        try {
            decodeTile(std::string_view(good).substr(0, cut), "t.tile");
        } catch (const InputError&) {
            thrown = true;
        }
        CHECK(thrown);
    }
    bool thrown = false;
    try {
        decodeTile(good + "x", "t.tile");
    } catch (const InputError&) {
        thrown = true;
    }
    CHECK(thrown);
}

// One flipped bit anywhere in the pixels, the length unchanged: refused at
// the checksum's line; the header's checksum is that of the pixels.
TEST(a_tile_with_damaged_pixels_is_refused) {
    const std::string good = encodeTile(makeTile(5, 9, {2, 4}));
    const std::size_t pixels = good.find("\n\n") + 2;
    CHECK_EQ(decodeTile(good, "t.tile").pixelsCrc,
             crc32Of(std::string_view(good).substr(pixels)));
    for (std::size_t at = pixels; at < good.size(); at += 7) {
        std::string bad = good;
        bad[at] = static_cast<char>(bad[at] ^ 0x10);
        std::string message;
        try {
            decodeTile(bad, "t.tile");
        } catch (const InputError& e) {
            message = e.what();
        }
        CHECK(message.rfind("t.tile:7:1: error: its pixels are not those", 0) == 0);
    }
}

TEST(merge_places_each_band_where_it_belongs) {
    const int width = 3, height = 7;
    const TileFile whole = makeTile(width, height, {0, 1});
    std::vector<TileFile> tiles;
    for (int k = 3; k >= 0; --k) tiles.push_back(makeTile(width, height, {k, 4}));
    const RgbImage merged = mergeTiles(tiles, std::vector<std::string>(tiles.size(), "t"));
    CHECK_EQ(merged.width, width);
    CHECK_EQ(merged.height, height);
    CHECK(merged.rgb == whole.band.rgb);
}

TEST(merge_refuses_anything_but_one_complete_render) {
    auto set = [] {
        std::vector<TileFile> tiles;
        for (int k = 0; k < 3; ++k) tiles.push_back(makeTile(4, 6, {k, 3}));
        return tiles;
    };
    CHECK(!refused(set()));
    auto missing = set();
    missing.pop_back();
    CHECK(refused(missing));
    auto twice = set();
    twice.push_back(twice[1]);
    CHECK(refused(twice));
    auto otherScene = set();
    otherScene[2].scene = "fedcba9876543210";
    CHECK(refused(otherScene));
    auto otherSettings = set();
    otherSettings[1].settings = "spp=4";
    CHECK(refused(otherSettings));
    auto otherSize = set();
    otherSize[0] = makeTile(5, 6, {0, 3});
    CHECK(refused(otherSize));
    auto otherCount = set();
    otherCount[0] = makeTile(4, 6, {0, 2});
    CHECK(refused(otherCount));
}

TEST(merge_messages_cut_long_header_values) {
    std::vector<TileFile> tiles{makeTile(4, 6, {0, 2}), makeTile(4, 6, {1, 2})};
    tiles[1].settings = std::string(1000, 's');
    const std::string cut = std::string("'").append(80, 's') + "...' (1000 characters)";
    CHECK_THROWS(mergeTiles(tiles, {"a", "b"}), InputError, "b:3:1: error: the settings line " + cut + " does not match 'spp=1'");
    const std::string header = encodeTile(makeTile(4, 6, {0, 2}));
    std::string forged = header;
    forged.replace(forged.find("size 4 6"), 8, "size 4 " + std::string(500, '9'));
    CHECK_THROWS(decodeTile(forged, "f"), InputError, "the height must be an integer 1..268435456, not '99999");
    CHECK_THROWS(decodeTile(forged, "f"), InputError, "...' (500 characters)");
}

TEST(a_forged_tile_count_is_refused_without_a_table_of_that_size) {
    // One row of a 2^28-row image: a 3-byte tile that claims 2^28 tiles.
    const int height = 1 << 28;
    const TileFile tile = makeTile(1, height, {0, height});
    CHECK_EQ(tile.band.rgb.size(), std::size_t(3));
    CHECK_THROWS(mergeTiles({tile}, {"t"}), Error, "incomplete: 268435455 of 268435456 tiles missing (1, 2, 3");
}

TEST(fingerprints_tell_contents_and_their_order_apart) {
    auto of = [](const std::vector<std::string>& contents) {
        Fingerprint fingerprint;
        for (const auto& c : contents) fingerprint.add(c);
        return fingerprint.hex();
    };
    CHECK(of({"scene", "mesh"}) == of({"scene", "mesh"}));
    CHECK(of({"scene", "mesh"}) != of({"mesh", "scene"}));
    CHECK(of({"scenemesh"}) != of({"scene", "mesh"}));
    CHECK(of({"abcdefgh1"}) != of({"abcdefgh2"}));
    CHECK(of({std::string(9, '\0')}) != of({std::string(8, '\0')}));
    CHECK_EQ(of({"x"}).size(), std::size_t(16));
}

TEST(a_fingerprint_fed_in_pieces_equals_the_whole) {
    const std::string content = "PerspectiveCamera { center 0 0 10 } and some more bytes, 61 in all.";
    Fingerprint whole;
    whole.add(content);
    for (std::size_t step = 1; step <= content.size(); ++step) {
        Fingerprint pieces;
        pieces.begin();
        for (std::size_t at = 0; at < content.size(); at += step) pieces.feed(std::string_view(content).substr(at, step));
        pieces.end();
        CHECK_EQ(pieces.hex(), whole.hex());
    }
}

CHECK_MAIN()
