#pragma once
#include <cstdint>

#include "raycast/real.h"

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

private:
    int count_;
    int gridSide_;   // k when count_ = k * k, else 0
    int rowStride_;  // g
    std::uint64_t seed_;
};

}  // namespace raycast
