#include "raycast/image_diff.h"

#include <algorithm>
#include <cstdlib>

namespace raycast {

ImageDiff compareImages(const RgbImage& a, const RgbImage& b, int tolerance) {
    ImageDiff diff;
    diff.picture = {a.width, a.height, LargeVector<std::uint8_t>(a.rgb.size())};
    long long sum = 0;
    const std::size_t pixels = static_cast<std::size_t>(a.width) * a.height;
    for (std::size_t p = 0; p < pixels; ++p) {
        int worst = 0;
        for (int c = 0; c < 3; ++c) {
            const int d = std::abs(int(a.rgb[3 * p + c]) - int(b.rgb[3 * p + c]));
            sum += d;
            worst = std::max(worst, d);
        }
        diff.maxDifference = std::max(diff.maxDifference, worst);
        std::uint8_t* out = &diff.picture.rgb[3 * p];
        if (worst > tolerance) {
            ++diff.pixelsOver;
            // Red, bright enough to see even for a difference of one level.
            out[0] = static_cast<std::uint8_t>(std::min(255, 128 + worst));
            out[1] = out[2] = 0;
        } else {
            const int grey = (a.rgb[3 * p] + a.rgb[3 * p + 1] + a.rgb[3 * p + 2]) / 12;
            out[0] = out[1] = out[2] = static_cast<std::uint8_t>(grey);
        }
    }
    if (pixels > 0) {
        diff.meanDifference = double(sum) / double(3 * pixels);
        diff.fractionOver = double(diff.pixelsOver) / double(pixels);
    }
    return diff;
}

}  // namespace raycast
