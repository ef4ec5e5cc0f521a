#include "raycast/core/image.h"

namespace raycast {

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
