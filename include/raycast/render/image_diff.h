#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "raycast/core/image.h"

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

// One pixel that differs, at (x, y) with y = 0 the bottom row (explain's X Y).
struct PixelDifference {
    int x = 0, y = 0;
    int difference = 0;  // its largest channel difference, in levels
    std::array<std::uint8_t, 3> a{}, b{};
};

// The `count` pixels that differ most (same-sized images): the largest
// channel difference first; among equal ones, the top row first, then left
// to right, as one reads the picture. Only pixels that differ at all.
std::vector<PixelDifference> largestDifferences(const RgbImage& a, const RgbImage& b, std::size_t count);

// `raycast diff --list`: one line per pixel, "X Y (row R from the top) A r g b B r g b difference D".
std::string differenceListText(const std::vector<PixelDifference>& list, int height);

}  // namespace raycast
