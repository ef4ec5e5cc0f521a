#include "raycast/core/image.h"

namespace raycast {

RgbImage quantize(const Image& image) {
    RgbImage out{image.width, image.height, LargeVector<std::uint8_t>(3 * image.pixels.size())};
    quantizeRun(image.pixels.data(), image.pixels.size(), out.rgb.data());
    return out;
}

}  // namespace raycast
