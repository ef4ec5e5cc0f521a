#pragma once
#include "raycast/image.h"

namespace raycast {

struct ImageDiff {
    int maxDifference = 0;        // largest absolute channel difference, in levels
    double meanDifference = 0;    // mean absolute channel difference over all channels
    double fractionOver = 0;      // share of pixels with some channel off by more than the tolerance
    long long pixelsOver = 0;
    RgbImage picture;             // for people: A dimmed to grey, offending pixels in red
};

// Both images must have the same size (the caller checks).
ImageDiff compareImages(const RgbImage& a, const RgbImage& b, int tolerance);

}  // namespace raycast
