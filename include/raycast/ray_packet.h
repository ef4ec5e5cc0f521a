#pragma once
#include <cstdint>

#include "raycast/ray.h"

namespace raycast {

// Primary rays of neighbouring pixels run nearly parallel through the same
// BVH nodes, so a packet of them walks a tree together (bvh_packet.h). Each
// ray still gets exactly the answer it would get alone.
// A square of pixels, as wide as a vector of floats: 4 x 4 where the target
// has 256- or 512-bit vectors (AVX2, AVX-512), 2 x 2 for 128-bit ones (SSE,
// NEON). The size changes the speed only, never an image byte.
#if defined(__AVX2__)
constexpr int kPacketSize = 16;
#else
constexpr int kPacketSize = 4;
#endif
constexpr int kPacketSide = kPacketSize == 16 ? 4 : 2;
using LaneMask = std::uint32_t;  // bit k: lane k
static_assert(kPacketSize <= 32, "a LaneMask holds a bit per lane");

struct RayPacket {
    Ray rays[kPacketSize];
};

}  // namespace raycast
