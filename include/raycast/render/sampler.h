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

}  // namespace raycast
