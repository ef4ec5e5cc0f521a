// BMP encoding/decoding and the course's quantization.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "raycast/io/bmp.h"
#include "raycast/io/image_format.h"
#include "raycast/core/error.h"
#include "raycast/core/image.h"
#include "unit_helpers.h"

using namespace raycast;

namespace {

std::uint32_t le32(std::string_view b, std::size_t at) {
    return std::uint32_t(std::uint8_t(b[at])) | std::uint32_t(std::uint8_t(b[at + 1])) << 8 |
           std::uint32_t(std::uint8_t(b[at + 2])) << 16 | std::uint32_t(std::uint8_t(b[at + 3])) << 24;
}
std::uint32_t le16(std::string_view b, std::size_t at) {
    return std::uint32_t(std::uint8_t(b[at])) | std::uint32_t(std::uint8_t(b[at + 1])) << 8;
}
std::uint8_t byteAt(std::string_view b, std::size_t at) { return std::uint8_t(b[at]); }

// A w x h image whose every channel value is distinct from its neighbours'.
RgbImage pattern(int w, int h) {
    RgbImage img{w, h, {}};
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            img.rgb.push_back(std::uint8_t(10 + 40 * x + y));
            img.rgb.push_back(std::uint8_t(200 - 30 * y + x));
            img.rgb.push_back(std::uint8_t(7 * x + 13 * y + 1));
        }
    return img;
}

void put32(std::string& out, std::uint32_t v) {
    for (int i = 0; i < 4; ++i) out.push_back(char((v >> (8 * i)) & 0xff));
}
void put16(std::string& out, std::uint32_t v) {
    out.push_back(char(v & 0xff));
    out.push_back(char((v >> 8) & 0xff));
}

}  // namespace

TEST(bmp_file_size_is_header_plus_padded_rows) {
    // Row bytes: 3w rounded up to a multiple of 4.
    const int widths[] = {1, 2, 3, 4, 5};
    const std::size_t rowBytes[] = {4, 8, 12, 12, 16};
    for (int k = 0; k < 5; ++k) {
        const int h = 3;
        const LargeString bytes = encodeBmp(pattern(widths[k], h));
        CHECK_EQ(bytes.size(), 54 + rowBytes[k] * h);
        CHECK_EQ(le32(bytes, 2), std::uint32_t(54 + rowBytes[k] * h));  // file size field
        CHECK_EQ(le32(bytes, 34), std::uint32_t(rowBytes[k] * h));      // image size field
    }
}

TEST(bmp_header_fields) {
    const LargeString b = encodeBmp(pattern(5, 2));
    CHECK(b.size() >= 54);
    if (b.size() < 54) return;
    CHECK_EQ(b[0], 'B');
    CHECK_EQ(b[1], 'M');
    CHECK_EQ(le32(b, 2), std::uint32_t(54 + 16 * 2));
    CHECK_EQ(le32(b, 6), std::uint32_t(0));   // reserved
    CHECK_EQ(le32(b, 10), std::uint32_t(54));  // pixel data offset
    CHECK_EQ(le32(b, 14), std::uint32_t(40));  // BITMAPINFOHEADER
    CHECK_EQ(le32(b, 18), std::uint32_t(5));   // width
    CHECK_EQ(le32(b, 22), std::uint32_t(2));   // height, positive: bottom-up
    CHECK_EQ(le16(b, 26), std::uint32_t(1));   // planes
    CHECK_EQ(le16(b, 28), std::uint32_t(24));  // bits per pixel
    CHECK_EQ(le32(b, 30), std::uint32_t(0));   // BI_RGB
    CHECK_EQ(le32(b, 34), std::uint32_t(32));  // image size
}

TEST(bmp_pixel_layout_bgr_bottom_up_padded) {
    // 2x2: (x,y) = (0,0) red-ish, (1,0), (0,1), (1,1); rows of 6 bytes padded to 8.
    RgbImage img{2, 2, {10, 20, 30, 40, 50, 60, 70, 80, 90, 100, 110, 120}};
    const LargeString b = encodeBmp(img);
    CHECK_EQ(b.size(), std::size_t(54 + 8 * 2));
    if (b.size() != 54 + 16) return;
    // First row in the file is y = 0, blue first.
    CHECK_EQ(int(byteAt(b, 54)), 30);
    CHECK_EQ(int(byteAt(b, 55)), 20);
    CHECK_EQ(int(byteAt(b, 56)), 10);
    CHECK_EQ(int(byteAt(b, 57)), 60);
    CHECK_EQ(int(byteAt(b, 58)), 50);
    CHECK_EQ(int(byteAt(b, 59)), 40);
    CHECK_EQ(int(byteAt(b, 60)), 0);  // padding
    CHECK_EQ(int(byteAt(b, 61)), 0);
    CHECK_EQ(int(byteAt(b, 62)), 90);  // (0,1) blue
    CHECK_EQ(int(byteAt(b, 64)), 70);  // (0,1) red
    CHECK_EQ(int(byteAt(b, 67)), 100);  // (1,1) red
    CHECK_EQ(int(byteAt(b, 68)), 0);
    CHECK_EQ(int(byteAt(b, 69)), 0);
}

TEST(bmp_round_trip_widths_1_to_5) {
    for (int w = 1; w <= 5; ++w)
        for (int h = 1; h <= 3; ++h) {
            const RgbImage img = pattern(w, h);
            const RgbImage back = decodeBmp(encodeBmp(img), "round.bmp");
            CHECK_EQ(back.width, w);
            CHECK_EQ(back.height, h);
            CHECK(back.rgb == img.rgb);
            if (back.rgb.size() == img.rgb.size() && h > 1) {
                // Spot check against the pattern formula: (w-1, 1).
                const std::uint8_t* p = back.at(w - 1, 1);
                CHECK_EQ(int(p[0]), 10 + 40 * (w - 1) + 1);
                CHECK_EQ(int(p[1]), 200 - 30 + (w - 1));
                CHECK_EQ(int(p[2]), 7 * (w - 1) + 13 + 1);
            }
        }
}

TEST(bmp_decodes_a_hand_built_top_down_file) {
    // 1x2, 24-bit, height -2 (top-down): the first row stored is the top (y = 1).
    std::string b = "BM";
    put32(b, 54 + 8);
    put32(b, 0);
    put32(b, 54);
    put32(b, 40);
    put32(b, 1);
    put32(b, std::uint32_t(-2));
    put16(b, 1);
    put16(b, 24);
    put32(b, 0);
    put32(b, 8);
    put32(b, 0);
    put32(b, 0);
    put32(b, 0);
    put32(b, 0);
    b += std::string("\x03\x02\x01\x00", 4);  // top pixel: B=3 G=2 R=1
    b += std::string("\x06\x05\x04\x00", 4);  // bottom pixel: R=4 G=5 B=6
    const RgbImage img = decodeBmp(b, "top.bmp");
    CHECK_EQ(img.width, 1);
    CHECK_EQ(img.height, 2);
    if (img.rgb.size() == 6) {
        CHECK_EQ(int(img.at(0, 0)[0]), 4);
        CHECK_EQ(int(img.at(0, 0)[2]), 6);
        CHECK_EQ(int(img.at(0, 1)[0]), 1);
        CHECK_EQ(int(img.at(0, 1)[1]), 2);
        CHECK_EQ(int(img.at(0, 1)[2]), 3);
    }
}

// A 1x1 32-bit BI_BITFIELDS file holding `pixel`, with the red, green and
// blue masks `masks`.
std::string bitfieldsBmp(const std::array<std::uint32_t, 3>& masks, const std::string& pixel) {
    std::string b = "BM";
    for (const std::uint32_t v : {std::uint32_t(66 + 4), std::uint32_t(0), std::uint32_t(66), std::uint32_t(40),
                                  std::uint32_t(1), std::uint32_t(1)})
        put32(b, v);
    put16(b, 1);
    put16(b, 32);
    for (const std::uint32_t v : {std::uint32_t(3), std::uint32_t(4), std::uint32_t(0), std::uint32_t(0),
                                  std::uint32_t(0), std::uint32_t(0)})
        put32(b, v);
    for (const std::uint32_t mask : masks) put32(b, mask);
    return b + pixel;
}

std::vector<std::uint8_t> bytesOf(const RgbImage& image) { return {image.rgb.begin(), image.rgb.end()}; }

TEST(bmp_bitfields_masks_say_where_the_channels_are) {
    const std::string pixel("\x0a\x14\x1e\xff", 4);  // bytes 10 20 30 255
    const RgbImage bgr = decodeBmp(bitfieldsBmp({0xff0000, 0xff00, 0xff}, pixel), "bgra.bmp");
    CHECK(bytesOf(bgr) == (std::vector<std::uint8_t>{30, 20, 10}));
    const RgbImage rgb = decodeBmp(bitfieldsBmp({0xff, 0xff00, 0xff0000}, pixel), "rgba.bmp");
    CHECK(bytesOf(rgb) == (std::vector<std::uint8_t>{10, 20, 30}));
    const RgbImage high = decodeBmp(bitfieldsBmp({0xff000000, 0xff0000, 0xff00}, pixel), "argb.bmp");
    CHECK(bytesOf(high) == (std::vector<std::uint8_t>{255, 30, 20}));
    CHECK_THROWS(decodeBmp(bitfieldsBmp({0x3ff00000, 0xffc00, 0x3ff}, pixel), "ten.bmp"), IoError, "colour masks");
    CHECK_THROWS(decodeBmp(bitfieldsBmp({0, 0xff00, 0xff}, pixel), "none.bmp"), IoError, "colour masks");
}

TEST(bmp_rejects_garbage_and_truncation) {
    CHECK_THROWS(decodeBmp("not a bmp at all", "x.bmp"), IoError, "x.bmp");
    LargeString b = encodeBmp(pattern(3, 3));
    b.resize(b.size() - 1);
    CHECK_THROWS(decodeBmp(b, "cut.bmp"), IoError, "truncated");
}

// ---------------------------------------------------------------- quantize

TEST(quantize_truncates_and_clamps) {
    CHECK_EQ(int(quantize(Real(0))), 0);
    CHECK_EQ(int(quantize(Real(1))), 255);
    CHECK_EQ(int(quantize(Real(0.5))), 127);   // 127.5 truncated
    CHECK_EQ(int(quantize(Real(1.5))), 255);   // clamped
    CHECK_EQ(int(quantize(Real(-0.2))), 0);    // clamped
    CHECK_EQ(int(quantize(Real(254.999) / 255)), 254);
    CHECK_EQ(int(quantize(Real(0.999))), 254);  // 254.745
    CHECK_EQ(int(quantize(Real(0.1))), 25);     // 25.5
    CHECK_EQ(int(quantize(Real(0.75))), 191);   // 191.25
    CHECK_EQ(int(quantize(Real(0.002))), 0);    // 0.51
    CHECK_EQ(int(quantize(Real(0.004))), 1);    // 1.02
    CHECK_EQ(int(quantize(Real(1e6))), 255);
}

TEST(quantize_non_finite) {
    CHECK_EQ(int(quantize(std::numeric_limits<Real>::quiet_NaN())), 0);
    CHECK_EQ(int(quantize(-std::numeric_limits<Real>::quiet_NaN())), 0);
    CHECK_EQ(int(quantize(std::numeric_limits<Real>::infinity())), 255);
    CHECK_EQ(int(quantize(-std::numeric_limits<Real>::infinity())), 0);
}

// Every level's edge k/255 and a step of one ulp either way, 0 and 1 and
// beside them, the denormal range and the extremes.
static std::vector<Real> levelEdges() {
    std::vector<Real> values = {std::numeric_limits<Real>::denorm_min(), -std::numeric_limits<Real>::denorm_min(),
                                std::numeric_limits<Real>::min(), Real(-0.0), std::numeric_limits<Real>::max(),
                                std::numeric_limits<Real>::lowest()};
    for (int k = 0; k <= 256; ++k) {
        const Real edge = Real(k) / 255;
        values.push_back(edge);
        values.push_back(std::nextafter(edge, Real(2)));
        values.push_back(std::nextafter(edge, Real(-1)));
    }
    return values;
}

// At and around every level's edge: the rule as the course states it,
// branch by branch.
TEST(quantize_is_the_rule_at_every_level_edge) {
    const auto rule = [](Real c) -> int {
        if (!(c > 0)) return 0;
        if (c >= 1) return 255;
        return static_cast<int>(c * 255);
    };
    int checked = 0;
    for (const Real c : levelEdges()) {
        CHECK_EQ(int(quantize(c)), rule(c));
        ++checked;
    }
    CHECK_EQ(checked, 6 + 3 * 257);
}

// A run of colours (a register of channels at a time, the rest one by one)
// gives each channel quantize()'s byte: the edges and the non-finite values
// in every lane, in runs of every length from 1 to 11 from every start.
TEST(quantize_run_gives_each_channel_its_byte) {
    std::vector<Real> values = levelEdges();
    for (const Real c : {std::numeric_limits<Real>::quiet_NaN(), -std::numeric_limits<Real>::quiet_NaN(),
                         std::numeric_limits<Real>::infinity(), -std::numeric_limits<Real>::infinity()})
        values.push_back(c);
    std::vector<Vec3> colours;
    for (std::size_t k = 0; k < values.size(); ++k)
        colours.push_back({values[k], values[(k + 7) % values.size()], values[(k + 301) % values.size()]});
    int runs = 0;
    for (int n = 1; n <= 11; ++n)
        for (std::size_t start = 0; start + n <= colours.size(); ++start) {
            std::uint8_t bytes[3 * 11 + 1];
            bytes[3 * n] = 77;  // past the run: untouched
            quantizeRun(&colours[start], n, bytes);
            for (int k = 0; k < n; ++k) {
                const Vec3& c = colours[start + k];
                CHECK_EQ(int(bytes[3 * k]), int(quantize(c.x)));
                CHECK_EQ(int(bytes[3 * k + 1]), int(quantize(c.y)));
                CHECK_EQ(int(bytes[3 * k + 2]), int(quantize(c.z)));
            }
            CHECK_EQ(int(bytes[3 * n]), 77);
            ++runs;
        }
    CHECK(runs > 11 * 700);
}

TEST(quantize_image_keeps_layout) {
    Image img(2, 1);
    img.at(0, 0) = {0.5, 1.5, -1};
    img.at(1, 0) = {0.75, 0, std::numeric_limits<Real>::quiet_NaN()};
    const RgbImage q = quantize(img);
    CHECK_EQ(q.width, 2);
    CHECK_EQ(q.height, 1);
    const LargeVector<std::uint8_t> expected{127, 255, 0, 191, 0, 0};
    CHECK(q.rgb == expected);
}

CHECK_MAIN()

// The encoders hand a file over in pieces (PieceWriter), so that an output
// takes a piece's memory and not its whole file's: every piece but the last
// a whole number of kPieceSize bytes (each write then starts and ends on a
// page boundary of the file), each under kPieceSize + one row; together the
// file that decodes back to the image, for BMP and PPM, across pieces and
// rows that do not divide each other.
TEST(bmp_and_ppm_are_written_in_pieces_of_bounded_size) {
    const struct {
        int width, height;
    } sizes[] = {{300, 200}, {1000, 61}, {30000, 3}, {7, 5}, {2000, 300}};
    for (const auto& size : sizes)
        for (const ImageFormat format : {ImageFormat::Bmp, ImageFormat::Ppm}) {
            const RgbImage image = pattern(size.width, size.height);
            const std::size_t row = format == ImageFormat::Bmp ? (3 * std::size_t(size.width) + 3) / 4 * 4
                                                               : 3 * std::size_t(size.width);
            std::string file;
            std::vector<std::size_t> pieces;
            writeImage(image, format, [&](std::string_view piece) {
                pieces.push_back(piece.size());
                file.append(piece);
            });
            const std::size_t piece = PieceWriter::kPieceSize;
            for (std::size_t k = 0; k < pieces.size(); ++k) {
                CHECK(pieces[k] > 0);
                CHECK(pieces[k] < piece + row);
                if (k + 1 < pieces.size()) CHECK_EQ(pieces[k] % piece, std::size_t{0});
            }
            CHECK(pieces.size() >= file.size() / (piece + row));
            const RgbImage back = decodeImage(file, "pieces");
            CHECK_EQ(back.width, size.width);
            CHECK(back.rgb == image.rgb);
        }
}

// imageFileSize: the bytes writeImage writes, for BMP and PPM at widths of
// every padding and heights up to two-digit headers; none for a PNG (its
// size is the compressor's).
TEST(image_file_size_is_what_is_written) {
    for (const int width : {1, 2, 3, 4, 5, 9, 10, 99, 100, 333})
        for (const int height : {1, 2, 7, 10, 64})
            for (const ImageFormat format : {ImageFormat::Bmp, ImageFormat::Ppm}) {
                const RgbImage image = pattern(width, height);
                const std::optional<std::size_t> size = imageFileSize(image, format);
                CHECK(size.has_value());
                CHECK_EQ(size.value_or(0), encodeImage(image, format).size());
            }
    CHECK(!imageFileSize(pattern(3, 2), ImageFormat::Png).has_value());
}
