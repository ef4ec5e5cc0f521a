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

namespace {

// The 32 bits in reverse order: halves, quarters, ... swapped in turn.
std::uint32_t mirrorBits(std::uint32_t x) {
    x = (x >> 16) | (x << 16);
    x = ((x >> 8) & 0x00ff00ffU) | ((x & 0x00ff00ffU) << 8);
    x = ((x >> 4) & 0x0f0f0f0fU) | ((x & 0x0f0f0f0fU) << 4);
    x = ((x >> 2) & 0x33333333U) | ((x & 0x33333333U) << 2);
    return ((x >> 1) & 0x55555555U) | ((x & 0x55555555U) << 1);
}

}  // namespace

// The van der Corput sequence: the index's bits mirrored.
std::uint32_t sobolDimension0(std::uint32_t s) { return mirrorBits(s); }

std::uint32_t sobolDimension1(std::uint32_t s) {
    // Sobol's second dimension: direction numbers v_k = v_{k-1} ^ (v_{k-1} >> 1)
    // from v_0 = 1/2, the rows of Pascal's triangle mod 2.
    std::uint32_t r = 0;
    for (std::uint32_t v = 1u << 31; s != 0; s >>= 1, v ^= v >> 1)
        if (s & 1u) r ^= v;
    return r;
}

namespace {

// The same point with its bits mirrored: the direction numbers mirrored.
std::uint32_t sobolDimension1Mirrored(std::uint32_t s) {
    std::uint32_t r = 0;
    for (std::uint32_t v = 1u; s != 0; s >>= 1, v ^= v << 1)
        if (s & 1u) r ^= v;
    return r;
}

// Owen's scrambling on mirrored bits: each step changes bit k by a function
// of bits 0..k only (adding, multiplying, xor with an even multiple), which,
// mirrored back, permutes each digit of the fraction by a function of the
// digits above it and so keeps the strata.
std::uint32_t scrambleMirrored(std::uint32_t x, std::uint32_t seed) {
    x ^= x * 0x3d20adeaU;
    x += seed;
    x *= (seed >> 16) | 1u;
    x ^= x * 0x05526c56U;
    x ^= x * 0x53a22864U;
    return x;
}

}  // namespace

std::uint32_t owenScramble(std::uint32_t x, std::uint32_t seed) { return mirrorBits(scrambleMirrored(mirrorBits(x), seed)); }

NestedSampler::Pixel NestedSampler::pixel(int i, int j) const {
    // Apart from PixelSampler's streams: a constant (sqrt(2)'s fraction) in the key.
    const std::uint64_t key = splitMix64(seed_ ^ splitMix64((std::uint64_t(std::uint32_t(i)) << 32) | std::uint32_t(j)) ^
                                         0x6a09e667f3bcc909ULL);
    return {i, j, static_cast<std::uint32_t>(key), static_cast<std::uint32_t>(key >> 32)};
}

void NestedSampler::offset(const Pixel& pixel, int s, Real& dx, Real& dy) const {
    // Mirrored, the first dimension (van der Corput's) is the index itself.
    const auto index = static_cast<std::uint32_t>(s);
    const std::uint32_t x = mirrorBits(scrambleMirrored(index, pixel.scrambleX));
    const std::uint32_t y = mirrorBits(scrambleMirrored(sobolDimension1Mirrored(index), pixel.scrambleY));
    dx = unit(std::uint64_t(x) << 32) - Real(0.5);
    dy = unit(std::uint64_t(y) << 32) - Real(0.5);
}

}  // namespace raycast
