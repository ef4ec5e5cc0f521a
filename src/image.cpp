#include "raycast/image.h"

namespace raycast {

std::uint8_t quantize(Real channel) {
    if (!(channel > 0)) return 0;
    if (channel >= 1) return 255;
    return static_cast<std::uint8_t>(static_cast<int>(channel * 255));
}

RgbImage quantize(const Image& image) {
    RgbImage out{image.width, image.height, {}};
    out.rgb.reserve(image.pixels.size() * 3);
    for (const Vec3& c : image.pixels) {
        out.rgb.push_back(quantize(c.x));
        out.rgb.push_back(quantize(c.y));
        out.rgb.push_back(quantize(c.z));
    }
    return out;
}

}  // namespace raycast
