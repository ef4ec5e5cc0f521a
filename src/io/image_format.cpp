#include "raycast/io/image_format.h"

#include "raycast/io/bmp.h"
#include "raycast/core/error.h"
#include "raycast/io/png.h"
#include "raycast/io/ppm.h"

namespace raycast {

namespace {

char lower(char c) { return c >= 'A' && c <= 'Z' ? static_cast<char>(c - 'A' + 'a') : c; }

std::string lowered(std::string_view s) {
    std::string out(s);
    for (char& c : out) c = lower(c);
    return out;
}

}  // namespace

std::optional<ImageFormat> parseImageFormat(std::string_view name) {
    const std::string n = lowered(name);
    if (n == "bmp") return ImageFormat::Bmp;
    if (n == "png") return ImageFormat::Png;
    if (n == "ppm") return ImageFormat::Ppm;
    return std::nullopt;
}

namespace {

// Whether the file name ends in an extension, a dot and what follows it (an
// empty one too, "out."); ".png" alone is a hidden file's name, not one.
std::optional<std::string_view> extensionOf(std::string_view path) {
    const std::size_t slash = path.find_last_of('/');
    const std::string_view file = slash == std::string_view::npos ? path : path.substr(slash + 1);
    const std::size_t dot = file.find_last_of('.');
    if (dot == std::string_view::npos || dot == 0) return std::nullopt;
    return file.substr(dot + 1);
}

}  // namespace

std::optional<ImageFormat> imageFormatFromPath(std::string_view path) {
    const std::optional<std::string_view> extension = extensionOf(path);
    return extension ? parseImageFormat(*extension) : std::nullopt;
}

ImageFormat requireImageFormat(const std::string& path) {
    const std::optional<ImageFormat> format = imageFormatFromPath(path);
    if (!format) throw UsageError("cannot tell the image format of '" + path + "': name it .bmp, .png or .ppm");
    return *format;
}

void refuseForeignExtension(const std::string& path) {
    if (extensionOf(path) && !imageFormatFromPath(path)) requireImageFormat(path);
}

ImageFormat outputFormat(const std::string& path, std::optional<ImageFormat> given, bool stream) {
    // A stream's name need not say its format (/dev/stdout, a FIFO "pipe"),
    // but one that names another (a FIFO "out.jpg") is refused as a file's is.
    if (path == "-" || (stream && !extensionOf(path))) return given.value_or(ImageFormat::Bmp);
    const ImageFormat format = requireImageFormat(path);
    // Chosen first and compared after, so that no branch reads the value of
    // an empty optional (compilers may load it ahead; valgrind then objects).
    const ImageFormat wanted = given.value_or(format);
    if (wanted != format) throw UsageError("--format contradicts the extension of '" + path + "'");
    return format;
}

void writeImage(const RgbImage& image, ImageFormat format, const ByteSink& sink) {
    switch (format) {
        case ImageFormat::Bmp: return writeBmp(image, sink);
        case ImageFormat::Png: return sink(encodePng(image));  // (compressed: far smaller than the pixels)
        case ImageFormat::Ppm: return writePpm(image, sink);
    }
    throw IoError("unknown image format");
}

std::optional<std::size_t> imageFileSize(const RgbImage& image, ImageFormat format) {
    switch (format) {
        case ImageFormat::Bmp: return bmpFileSize(image.width, image.height);
        case ImageFormat::Ppm: return ppmFileSize(image.width, image.height);
        case ImageFormat::Png: break;
    }
    return std::nullopt;
}

LargeString encodeImage(const RgbImage& image, ImageFormat format) {
    return collectBytes([&](const ByteSink& sink) { writeImage(image, format, sink); });
}

RgbImage decodeImage(std::string_view bytes, const std::string& name) {
    if (bytes.substr(0, 2) == "BM") return decodeBmp(bytes, name);
    if (bytes.substr(0, 4) == "\x89PNG") return decodePng(bytes, name);
    if (bytes.substr(0, 2) == "P6") return decodePpm(bytes, name);
    throw IoError("'" + name + "' is not a BMP, PNG or PPM image");
}

}  // namespace raycast
