#pragma once
#include <cstdint>

namespace raycast {

// SplitMix64's finalizer (Steele, Lea and Flood, "Fast splittable
// pseudorandom number generators", 2014): a bijective mix of all 64 bits.
// The sampler's per-pixel streams and the tile files' fingerprints use it.
constexpr std::uint64_t splitMix64(std::uint64_t z) {
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

}  // namespace raycast
