#include "raycast/render/sampler.h"

#include <numeric>

#include "raycast/core/hash.h"

namespace raycast {

namespace {

// A uniform value in [0, 1) from the top 24 bits, exact in float and double.
Real unit(std::uint64_t bits) { return static_cast<Real>(bits >> 40) * Real(1.0 / 16777216.0); }

}  // namespace

PixelSampler::PixelSampler(int samplesPerPixel, std::uint64_t seed)
    : count_(samplesPerPixel), gridSide_(0), rowStride_(1), seed_(seed) {
    int k = 1;
    while ((k + 1) * (k + 1) <= count_) ++k;
    if (k * k == count_) gridSide_ = k;
    // The row stride nearest N / golden ratio that is coprime to N spreads the
    // row strata evenly over the column strata.
    rowStride_ = static_cast<int>(count_ * 0.6180339887498949);
    while (rowStride_ > 1 && std::gcd(rowStride_, count_) != 1) --rowStride_;
    if (rowStride_ < 1) rowStride_ = 1;
}

void PixelSampler::offset(int i, int j, int s, Real& dx, Real& dy) const {
    if (gridSide_ > 0) {
        dx = (Real(s % gridSide_) + Real(0.5)) / gridSide_ - Real(0.5);
        dy = (Real(s / gridSide_) + Real(0.5)) / gridSide_ - Real(0.5);
        return;
    }
    const std::uint64_t key = splitMix64(seed_ ^ splitMix64((std::uint64_t(std::uint32_t(i)) << 32) | std::uint32_t(j)));
    const std::uint64_t h = splitMix64(key + std::uint64_t(s) * 0x9e3779b97f4a7c15ULL);
    const int row = static_cast<int>((static_cast<long long>(s) * rowStride_) % count_);
    dx = (Real(s) + unit(h)) / count_ - Real(0.5);
    dy = (Real(row) + unit(splitMix64(h))) / count_ - Real(0.5);
}

}  // namespace raycast
