// The PNG and PPM codecs and what they are made of: CRC-32 and Adler-32,
// Huffman code lengths, DEFLATE out and in, PNG row filters, format dispatch.
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "io/checksum.h"
#include "io/deflate.h"
#include "raycast/core/error.h"
#include "io/huffman.h"
#include "raycast/io/image_format.h"
#include "io/inflate.h"
#include "raycast/io/png.h"
#include "io/png_filter.h"
#include "raycast/io/ppm.h"
#include "check.h"

using namespace raycast;

namespace {

std::string_view view(const LargeString& s) { return {s.data(), s.size()}; }

std::string hexBytes(std::string_view hex) {
    std::string out;
    for (std::size_t i = 0; i + 1 < hex.size(); i += 2) out.push_back(static_cast<char>(std::stoi(std::string(hex.substr(i, 2)), nullptr, 16)));
    return out;
}

// Random (noise, incompressible) or smooth (gradients with a little noise,
// what renders look like) content.
RgbImage makeImage(int w, int h, bool smooth, std::mt19937& rng) {
    RgbImage img{w, h, {}};
    img.rgb.resize(3 * static_cast<std::size_t>(w) * h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < 3; ++c)
                img.rgb[3 * (static_cast<std::size_t>(y) * w + x) + c] =
                    smooth ? static_cast<std::uint8_t>((x * (c + 1) + 2 * y + rng() % 3) & 0xff) : static_cast<std::uint8_t>(rng());
    return img;
}

// The filter type bytes of a PNG written by encodePng.
std::vector<int> filtersOf(const LargeString& png, int width, int height) {
    std::string idat;
    for (std::size_t at = 8; at + 12 <= png.size();) {
        const std::uint32_t length = std::uint32_t(std::uint8_t(png[at])) << 24 | std::uint32_t(std::uint8_t(png[at + 1])) << 16 |
                                     std::uint32_t(std::uint8_t(png[at + 2])) << 8 | std::uint8_t(png[at + 3]);
        if (view(png).substr(at + 4, 4) == "IDAT") idat.append(png.data() + at + 8, length);
        at += 12 + length;
    }
    const std::size_t rowBytes = 3 * static_cast<std::size_t>(width) + 1;
    const LargeString rows = zlibDecompress(idat, rowBytes * height);
    std::vector<int> types;
    for (int r = 0; r < height; ++r) types.push_back(std::uint8_t(rows[r * rowBytes]));
    return types;
}

}  // namespace

TEST(checksums_match_their_check_values) {
    CHECK_EQ(crc32("123456789"), 0xCBF43926u);  // the CRC catalogue's check value
    CHECK_EQ(crc32(""), 0u);
    CHECK_EQ(crc32("6789", crc32("12345")), 0xCBF43926u);
    CHECK_EQ(adler32("Wikipedia"), 0x11E60398u);
    CHECK_EQ(adler32(""), 1u);
    // Past zlib's 5552-byte run, where the sums must be reduced.
    const std::string ones(100000, '\xff');
    std::uint32_t a = 1, b = 0;
    for (int i = 0; i < 100000; ++i) {
        a = (a + 255) % 65521;
        b = (b + a) % 65521;
    }
    CHECK_EQ(adler32(ones), (b << 16) | a);
}

TEST(huffman_lengths_are_complete_and_limited) {
    std::mt19937 rng(5);
    for (int trial = 0; trial < 200; ++trial) {
        std::vector<std::uint32_t> freq(trial % 2 ? 286 : 19);
        for (auto& f : freq) f = rng() % 4 == 0 ? 0 : std::uint32_t(1) << (rng() % 24);  // very skewed: forces the limit
        const int limit = freq.size() == 19 ? 7 : 15;
        const std::vector<std::uint8_t> len = huffmanLengths(freq, limit);
        double kraft = 0;
        int used = 0;
        for (std::size_t s = 0; s < freq.size(); ++s) {
            CHECK(len[s] <= limit);
            CHECK((freq[s] > 0) == (len[s] > 0) || used < 2);
            if (len[s] > 0) {
                kraft += std::ldexp(1.0, -len[s]);
                ++used;
            }
        }
        CHECK(used >= 2);
        CHECK_EQ(kraft, 1.0);
    }
    const std::uint32_t one[3] = {0, 7, 0};
    const std::vector<std::uint8_t> single = huffmanLengths(one, 15);
    CHECK_EQ(int(single[1]), 1);
    CHECK_EQ(int(single[0]) + int(single[2]), 1);
}

TEST(inflate_reads_zlib_streams_of_every_block_type) {
    const std::string text = [] {
        std::string t;
        for (int i = 0; i < 3; ++i) t += "hello hello hello hello, PNG!";
        return t;
    }();
    // From Python's zlib: level 0 (stored), level 1 (fixed codes).
    const std::string stored = hexBytes(
        "780101570"
        "0a8ff68656c6c6f2068656c6c6f2068656c6c6f2068656c6c6f2c20504e472168656c6c6f2068656c6c6f2068656c6c6f2068656c6c6f2c20"
        "504e472168656c6c6f2068656c6c6f2068656c6c6f2068656c6c6f2c20504e472148f71e07");
    CHECK(view(zlibDecompress(stored, text.size())) == text);
    const std::string fixed = hexBytes("7801cb48cdc9c957c84027751402fcdc153184210a899004"
                                       "0048f71e07");
    CHECK(view(zlibDecompress(fixed, text.size())) == text);
    // Level 9 of a 400-letter sequence: a dynamic block.
    std::string letters;
    for (int i = 0; i < 400; ++i) letters.push_back(static_cast<char>((i * i * 7 + i / 3) % 23 + 97));
    const std::string dynamic = hexBytes(
        "78daedccc111c0200800b059a9a2700ae2a1b07e97e8b3192040cdc31e50d7847576c55b411699960ecc51822811a6e0e49396"
        "3194b7f5d1ccbab05ff18d1dfee4abe4051549a8b6");
    CHECK(view(zlibDecompress(dynamic, letters.size())) == letters);
    // The claimed size is enforced both ways.
    CHECK_THROWS(zlibDecompress(fixed, text.size() - 1), IoError, "more than the");
    CHECK_THROWS(zlibDecompress(fixed, text.size() + 1), IoError, "holds 87 bytes");
    std::string badCheck = fixed;
    badCheck.back() ^= 1;
    CHECK_THROWS(zlibDecompress(badCheck, text.size()), IoError, "Adler-32");
    CHECK_THROWS(zlibDecompress(hexBytes("7801"), 0), IoError, "ends early");
    CHECK_THROWS(zlibDecompress(hexBytes("7802"), 0), IoError, "header check");
    CHECK_THROWS(zlibDecompress(hexBytes("7f01"), 0), IoError, "not DEFLATE");
    CHECK_THROWS(zlibDecompress(fixed + "x", text.size()), IoError, "follow the end");
}

TEST(deflate_round_trips_and_compresses) {
    std::mt19937 rng(7);
    const std::size_t sizes[] = {0, 1, 2, 3, 4, 257, 258, 259, 40000, 200000};
    for (const std::size_t n : sizes)
        for (int kind = 0; kind < 3; ++kind) {
            std::string data(n, '\0');
            for (std::size_t i = 0; i < n; ++i)
                data[i] = static_cast<char>(kind == 0 ? rng() : kind == 1 ? (i / 1000) & 1 : (i * 7 / 13) % 50 + rng() % 2);
            const LargeString z = zlibCompress(data);
            CHECK(view(zlibDecompress(view(z), n)) == data);
            if (kind == 0) CHECK(z.size() <= n + 5 * (n / 16384 + 1) + 6);  // noise is stored, not blown up
            if (kind == 1 && n >= 40000) CHECK(z.size() * 100 < n);        // long runs: matches
        }
}

TEST(deflate_chooses_fixed_dynamic_and_stored_blocks) {
    // The first block's type is bits 1-2 of the byte after the zlib header.
    const auto firstType = [](std::string_view data) { return (std::uint8_t(zlibCompress(data)[2]) >> 1) & 3; };
    CHECK_EQ(firstType("abcabcabc"), 1);  // too short for a table to pay
    std::mt19937 rng(3);
    std::string noise(5000, '\0'), text;
    for (char& c : noise) c = static_cast<char>(rng());
    CHECK_EQ(firstType(noise), 0);
    for (int i = 0; i < 20000; ++i) text.push_back(static_cast<char>("etaoin shrdlu"[rng() % 13]));
    CHECK_EQ(firstType(text), 2);
}

TEST(png_filters_undo_each_filter) {
    std::mt19937 rng(11);
    for (int f = 0; f <= 4; ++f) {
        const auto filter = static_cast<PngFilter>(f);
        const std::size_t rowBytes = 30, rows = 4;
        std::vector<std::uint8_t> image(rowBytes * rows);
        for (auto& b : image) b = static_cast<std::uint8_t>(rng());
        LargeString filtered;
        for (std::size_t r = 0; r < rows; ++r)
            CHECK(appendFilteredRow(filtered, &image[r * rowBytes], r ? &image[(r - 1) * rowBytes] : nullptr, rowBytes, 3, &filter) ==
                  filter);
        CHECK(unfilterRows(filtered.data(), rows, rowBytes, 3));
        for (std::size_t r = 0; r < rows; ++r)
            CHECK(std::equal(image.begin() + r * rowBytes, image.begin() + (r + 1) * rowBytes,
                             reinterpret_cast<const std::uint8_t*>(filtered.data()) + r * (rowBytes + 1) + 1));
    }
    LargeString bad("\x05" "abc", 4);
    CHECK(!unfilterRows(bad.data(), 1, 3, 3));
}

TEST(png_round_trips_random_images_with_every_filter) {
    std::mt19937 rng(13);
    const int sizes[][2] = {{1, 1}, {1, 9}, {9, 1}, {2, 3}, {17, 5}, {64, 64}, {200, 30}, {1000, 7}, {7, 1000}};
    bool chosen[5] = {};
    for (const auto& s : sizes)
        for (const bool smooth : {false, true}) {
            const RgbImage img = makeImage(s[0], s[1], smooth, rng);
            const LargeString png = encodePng(img);
            const RgbImage back = decodePng(view(png), "round.png");
            CHECK_EQ(back.width, s[0]);
            CHECK_EQ(back.height, s[1]);
            CHECK(back.rgb == img.rgb);
            for (const int f : filtersOf(png, s[0], s[1])) chosen[f] = true;
            CHECK(decodeImage(view(png), "x").rgb == img.rgb);
        }
    for (int f = 0; f <= 4; ++f) CHECK(chosen[f]);
}

TEST(png_of_smooth_content_is_compressed) {
    std::mt19937 rng(17);
    const RgbImage img = makeImage(300, 200, true, rng);
    CHECK(encodePng(img).size() * 2 < img.rgb.size());  // stored blocks would be larger than the pixels
}

TEST(png_refuses_what_it_does_not_read) {
    std::mt19937 rng(19);
    const LargeString good = encodePng(makeImage(5, 4, true, rng));
    CHECK_THROWS(decodePng("GIF89a", "a.png"), IoError, "'a.png' is not a readable PNG: no PNG signature");
    for (std::size_t cut = 8; cut < good.size(); cut += 3)
        CHECK_THROWS(decodePng(view(good).substr(0, cut), "cut.png"), IoError, "cut.png");
    LargeString crc = good;
    crc[20] ^= 1;  // inside IHDR's data
    CHECK_THROWS(decodePng(view(crc), "crc.png"), IoError, "chunk 'IHDR' fails its CRC");
    LargeString trailing = good;
    trailing += "junk";
    CHECK_THROWS(decodePng(view(trailing), "t.png"), IoError, "bytes follow IEND");
}

TEST(ppm_round_trips_and_reads_comments) {
    std::mt19937 rng(23);
    const RgbImage img = makeImage(7, 3, false, rng);
    const LargeString ppm = encodePpm(img);
    CHECK(view(ppm).substr(0, 11) == "P6\n7 3\n255\n");
    CHECK(decodePpm(view(ppm), "a.ppm").rgb == img.rgb);
    std::string commented = "P6 # made by hand\n# a whole comment line\n7\t3 #c\n255\n";
    commented.append(view(ppm).substr(11));
    CHECK(decodeImage(commented, "c.ppm").rgb == img.rgb);
    CHECK_THROWS(decodePpm("P6\n7 3\n65535\n", "m.ppm"), IoError, "maximum value 65535 unsupported");
    CHECK_THROWS(decodePpm("P3\n1 1\n255\n0 0 0\n", "p3.ppm"), IoError, "no P6 signature");
    CHECK_THROWS(decodePpm("P6\n100000 100000\n255\n", "big.ppm"), IoError, "more than the limit of 2^28");
    CHECK_THROWS(decodePpm(view(ppm).substr(0, ppm.size() - 1), "cut.ppm"), IoError, "truncated pixel data");
    CHECK_THROWS(decodePpm("P6\n7 3\n255", "h.ppm"), IoError, "ends in the header");
    // A comment right after a number; a header cut inside one is cut, not a value.
    std::string glued = "P6\n7#width\n3#height\n255\n";
    glued.append(view(ppm).substr(11));
    CHECK(decodePpm(glued, "g.ppm").rgb == img.rgb);
    CHECK_THROWS(decodePpm("P6\n7 3\n2", "cut.ppm"), IoError, "ends in the header");
    CHECK_THROWS(decodePpm("P6\n7 3\n255#c\n", "late.ppm"), IoError, "no valid maximum value");
}

TEST(image_format_follows_the_extension) {
    CHECK(imageFormatFromPath("a.bmp") == ImageFormat::Bmp);
    CHECK(imageFormatFromPath("dir.png/a.PNG") == ImageFormat::Png);
    CHECK(imageFormatFromPath("x.y.Ppm") == ImageFormat::Ppm);
    CHECK(!imageFormatFromPath("a.jpg"));
    CHECK(!imageFormatFromPath("png"));
    CHECK(!imageFormatFromPath("dir.png/out"));
    CHECK(!imageFormatFromPath(".png"));
    CHECK(parseImageFormat("ppm") == ImageFormat::Ppm);
    CHECK(!parseImageFormat("jpeg"));
    CHECK_THROWS(requireImageFormat("out.jpg"), UsageError, ".bmp, .png or .ppm");
    // "-" (standard output) takes --format, BMP without it; a file name must agree with it.
    CHECK(outputFormat("-", std::nullopt) == ImageFormat::Bmp);
    CHECK(outputFormat("-", ImageFormat::Ppm) == ImageFormat::Ppm);
    CHECK(outputFormat("a.PNG", std::nullopt) == ImageFormat::Png);
    CHECK(outputFormat("a.png", ImageFormat::Png) == ImageFormat::Png);
    CHECK_THROWS(outputFormat("a.png", ImageFormat::Bmp), UsageError, "--format contradicts the extension of 'a.png'");
    CHECK_THROWS(outputFormat("a", ImageFormat::Png), UsageError, "name it .bmp, .png or .ppm");
    std::mt19937 rng(29);
    const RgbImage img = makeImage(3, 2, false, rng);
    for (const ImageFormat f : {ImageFormat::Bmp, ImageFormat::Png, ImageFormat::Ppm})
        CHECK(decodeImage(view(encodeImage(img, f)), "x").rgb == img.rgb);
    CHECK_THROWS(decodeImage("GIF89a", "g.gif"), IoError, "'g.gif' is not a BMP, PNG or PPM image");
}

CHECK_MAIN()
