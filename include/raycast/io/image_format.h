#pragma once
#include <optional>
#include <string>
#include <string_view>

#include "raycast/core/image.h"
#include "raycast/io/byte_sink.h"

namespace raycast {

// The image files raycast writes and `raycast diff` reads.
enum class ImageFormat { Bmp, Png, Ppm };

// The format named by the file's extension, .bmp, .png or .ppm in any case;
// nothing for any other extension or none.
std::optional<ImageFormat> imageFormatFromPath(std::string_view path);

// The format named by "bmp", "png" or "ppm" (as --format takes it).
std::optional<ImageFormat> parseImageFormat(std::string_view name);

// The format of `path`, or a UsageError that lists the three.
ImageFormat requireImageFormat(const std::string& path);

// The format of an output file: its extension's, or `given` (--format) for a
// stream without one ("-", standard output, or a FIFO or device: bmp when not
// given). A UsageError when the extension names no format or another one
// than `given`.
ImageFormat outputFormat(const std::string& path, std::optional<ImageFormat> given, bool stream = false);

// requireImageFormat's refusal, for a name whose extension names no image
// format (out.jpg) only: checked before a FIFO of that name is opened (which
// waits for a reader), so that the name is refused first, as a file's is.
void refuseForeignExtension(const std::string& path);

// The file of `image` in `format`, handed to `sink` a piece at a time.
void writeImage(const RgbImage& image, ImageFormat format, const ByteSink& sink);
LargeString encodeImage(const RgbImage& image, ImageFormat format);  // writeImage's bytes in one string
// The bytes writeImage writes, where the format fixes them (BMP, PPM; not a
// compressed PNG).
std::optional<std::size_t> imageFileSize(const RgbImage& image, ImageFormat format);

// Decodes a BMP, PNG or PPM, told apart by their first bytes; IoError naming
// `name` for anything else.
RgbImage decodeImage(std::string_view bytes, const std::string& name);

}  // namespace raycast
