#include "raycast/io/ppm.h"

#include <algorithm>
#include <cstdint>

#include "raycast/core/error.h"

namespace raycast {

namespace {

bool isSpace(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f'; }

// The header's numbers, after whitespace and comments (from '#' to the end of the line).
class HeaderReader {
public:
    HeaderReader(std::string_view bytes, const std::string& name) : bytes_(bytes), name_(name) {}

    IoError fail(const std::string& why) const { return IoError("'" + name_ + "' is not a readable PPM: " + why); }

    // A comment may follow a number directly ("1#width"), but for the
    // maximum value, which one whitespace byte ends (Netpbm: comments come
    // before it).
    long long number(const char* what, bool last = false) {
        while (pos_ < bytes_.size() && (isSpace(bytes_[pos_]) || bytes_[pos_] == '#')) {
            if (bytes_[pos_] == '#')
                while (pos_ < bytes_.size() && bytes_[pos_] != '\n' && bytes_[pos_] != '\r') ++pos_;
            else
                ++pos_;
        }
        long long value = 0;
        const std::size_t start = pos_;
        // Nine digits at most: every valid value is far below 10^9.
        while (pos_ < bytes_.size() && bytes_[pos_] >= '0' && bytes_[pos_] <= '9' && pos_ - start < 9)
            value = value * 10 + (bytes_[pos_++] - '0');
        if (pos_ == bytes_.size()) throw fail("it ends in the header");
        if (pos_ == start || !(isSpace(bytes_[pos_]) || (bytes_[pos_] == '#' && !last)))
            throw fail(std::string("no valid ") + what + " in the header");
        return value;
    }
    // The single whitespace byte that ends the header; returns where the pixels start.
    std::size_t endOfHeader() {
        if (pos_ >= bytes_.size()) throw fail("it ends in the header");
        return pos_ + 1;
    }
    void skip(std::size_t n) { pos_ += n; }

private:
    std::string_view bytes_;
    const std::string& name_;
    std::size_t pos_ = 0;
};

std::string ppmHeader(int width, int height) {
    return "P6\n" + std::to_string(width) + " " + std::to_string(height) + "\n255\n";
}

}  // namespace

std::size_t ppmFileSize(int width, int height) {
    return ppmHeader(width, height).size() + 3 * static_cast<std::size_t>(width) * height;
}

void writePpm(const RgbImage& image, const ByteSink& sink) {
    PieceWriter out(sink);
    out.append(ppmHeader(image.width, image.height));
    const std::size_t rowBytes = 3 * static_cast<std::size_t>(image.width);
    for (int y = image.height - 1; y >= 0; --y)
        out.append({reinterpret_cast<const char*>(image.rgb.data()) + rowBytes * y, rowBytes});
    out.flush();
}

LargeString encodePpm(const RgbImage& image) {
    return collectBytes([&](const ByteSink& sink) { writePpm(image, sink); });
}

RgbImage decodePpm(std::string_view bytes, const std::string& name) {
    HeaderReader header(bytes, name);
    if (bytes.substr(0, 2) != "P6") throw header.fail("no P6 signature (only binary PPM)");
    header.skip(2);
    const long long width = header.number("width"), height = header.number("height");
    const long long maxval = header.number("maximum value", true);
    if (width < 1 || height < 1) throw header.fail("bad dimensions");
    if (width * height > kMaxPixels)
        throw header.fail(std::to_string(width) + "x" + std::to_string(height) + " pixels are more than the limit of 2^28");
    if (maxval != 255) throw header.fail("maximum value " + std::to_string(maxval) + " unsupported (only 255)");
    const std::size_t start = header.endOfHeader();
    const std::size_t rowBytes = 3 * static_cast<std::size_t>(width), size = rowBytes * height;
    if (bytes.size() - start < size) throw header.fail("truncated pixel data");
    if (bytes.size() - start > size) throw header.fail("bytes follow the pixels");
    RgbImage image{static_cast<int>(width), static_cast<int>(height), {}};
    image.rgb.resize(size);
    for (long long y = 0; y < height; ++y) {
        const char* row = bytes.data() + start + rowBytes * (height - 1 - y);
        std::copy(row, row + rowBytes, reinterpret_cast<char*>(image.rgb.data()) + rowBytes * y);
    }
    return image;
}

}  // namespace raycast
