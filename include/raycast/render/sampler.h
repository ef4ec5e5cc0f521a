#pragma once
#include <cstdint>

#include "raycast/core/real.h"

namespace raycast {

// Where the samples of a pixel go, inside the pixel's square centred on its
// integer position (the course's single sample). With N = k * k samples they
// are the centres of a k x k grid; otherwise N-rooks stratified jitter: sample
// s lies in column stratum s and row stratum (s * g) mod N (g coprime to N),
// jittered within its cell. The jitter is a hash of (pixel, sample, seed), so
// an image depends on nothing but its inputs: not on threads, not on tiling.
class PixelSampler {
public:
    PixelSampler(int samplesPerPixel, std::uint64_t seed);

    int count() const { return count_; }
    // Offset of sample s of pixel (i, j) from (i, j), each in [-1/2, 1/2).
    void offset(int i, int j, int s, Real& dx, Real& dy) const;
    // The image-plane point of sample s of pixel (i, j): (i, j) itself for a
    // single sample (offsets 0, exactly), else (i, j) plus the offset.
    void position(int i, int j, int s, Real& x, Real& y) const {
        Real dx = 0, dy = 0;
        if (count_ > 1) offset(i, j, s, dx, dy);
        x = i + dx;
        y = j + dy;
    }

private:
    int count_;
    int gridSide_;   // k when count_ = k * k, else 0
    int rowStride_;  // g
    std::uint64_t seed_;
};

// The samples of --adaptive, which a pixel takes a few at a time and keeps:
// every prefix of a pixel's sequence must be well spread, not only the whole.
// Sample s is point s of the first two dimensions of Sobol's sequence, a
// (0,2)-sequence in base 2: every prefix of 2^m points puts exactly one point
// in each of the pixel's elementary rectangles of area 2^-m (Sobol 1967;
// Niederreiter 1992). Each pixel scrambles the points with its own
// hash-based Owen scrambling (Laine and Karras 2011, with the constants of
// Burley 2020, "Practical Hash-based Owen Scrambling"), which keeps that
// property, breaks the pattern between pixels and depends on (pixel, seed)
// only, never on the order in which pixels are rendered.
class NestedSampler {
public:
    // A pixel's own scrambles of the two dimensions.
    struct Pixel {
        int i, j;
        std::uint32_t scrambleX, scrambleY;
    };

    explicit NestedSampler(std::uint64_t seed) : seed_(seed) {}
    Pixel pixel(int i, int j) const;
    // Offset of sample s of the pixel from (i, j), each in [-1/2, 1/2).
    void offset(const Pixel& pixel, int s, Real& dx, Real& dy) const;
    void position(const Pixel& pixel, int s, Real& x, Real& y) const {
        Real dx = 0, dy = 0;
        offset(pixel, s, dx, dy);
        x = pixel.i + dx;
        y = pixel.j + dy;
    }

private:
    std::uint64_t seed_;
};

// The two Sobol' dimensions of point s, unscrambled, as 32-bit fractions,
// and the scramble: exposed for the tests of their nesting.
std::uint32_t sobolDimension0(std::uint32_t s);
std::uint32_t sobolDimension1(std::uint32_t s);
std::uint32_t owenScramble(std::uint32_t x, std::uint32_t seed);

}  // namespace raycast
