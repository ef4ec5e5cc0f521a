#include "raycast/render/image_diff.h"

#include <algorithm>
#include <cstdlib>
#include <string>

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

std::vector<PixelDifference> largestDifferences(const RgbImage& a, const RgbImage& b, std::size_t count) {
    std::vector<PixelDifference> found;
    for (int y = a.height - 1; y >= 0; --y)  // the top row first: the order among equal differences
        for (int x = 0; x < a.width; ++x) {
            const std::uint8_t* pa = a.at(x, y);
            const std::uint8_t* pb = b.at(x, y);
            int worst = 0;
            for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(int(pa[c]) - int(pb[c])));
            if (worst > 0) found.push_back({x, y, worst, {pa[0], pa[1], pa[2]}, {pb[0], pb[1], pb[2]}});
        }
    const auto larger = [](const PixelDifference& p, const PixelDifference& q) { return p.difference > q.difference; };
    const std::size_t kept = std::min(count, found.size());
    // Stable: equal differences keep the reading order of the scan.
    std::stable_sort(found.begin(), found.end(), larger);
    found.resize(kept);
    return found;
}

std::string differenceListText(const std::vector<PixelDifference>& list, int height) {
    const auto rgb = [](const std::array<std::uint8_t, 3>& c) {
        return std::to_string(c[0]) + " " + std::to_string(c[1]) + " " + std::to_string(c[2]);
    };
    std::string text;
    for (const PixelDifference& p : list)
        text += std::to_string(p.x) + " " + std::to_string(p.y) + " (row " + std::to_string(height - 1 - p.y) +
                " from the top) A " + rgb(p.a) + " B " + rgb(p.b) + " difference " + std::to_string(p.difference) +
                "\n";
    return text;
}

}  // namespace raycast
