#pragma once
#include <array>
#include <cstdint>
#include <optional>

#include "raycast/core/frustum.h"
#include "raycast/core/lanes.h"
#include "raycast/core/ray.h"

namespace raycast {

// Primary rays of neighbouring pixels run nearly parallel through the same
// BVH nodes, so a packet of them walks a tree together (bvh_packet.h). Each
// ray still gets exactly the answer it would get alone.
// A rectangle of pixels, a ray per float of the target's vectors: 4 x 4 with
// AVX-512, 4 x 2 with AVX2, 2 x 2 with 128-bit vectors (SSE, NEON). The size
// changes the speed only, never an image byte.
constexpr int kPacketSize = kVectorBytes / sizeof(float);
constexpr int kPacketWidth = kPacketSize >= 8 ? 4 : 2, kPacketHeight = kPacketSize / kPacketWidth;
using LaneMask = std::uint32_t;  // bit k: lane k
static_assert(kPacketSize <= 32, "a LaneMask holds a bit per lane");
// The lanes of one register of Reals (kRealLanes divides kPacketSize): a
// packet's LaneMask shifted down by a multiple of kRealLanes, masked by it,
// names the lanes of that register.
constexpr LaneMask kRegisterLanes = kRealLanes >= 32 ? ~0u : (1u << kRealLanes) - 1;
static_assert(kPacketSize % kRealLanes == 0, "a packet is whole registers of Reals");

struct RayPacket {
    Ray rays[kPacketSize];
};

// A packet's rays component by component, kRealLanes rays to a group: the
// form in which lane-wise arithmetic reads them (every lane, in use or not).
struct PacketComponents {
    static constexpr int kGroups = kPacketSize / kRealLanes;
    std::array<RealLanes, 3> origin[kGroups] = {}, direction[kGroups] = {};

    explicit PacketComponents(const RayPacket& packet) {
        for (int k = 0; k < kPacketSize; ++k)
            for (int a = 0; a < 3; ++a) {
                origin[k / kRealLanes][a][k % kRealLanes] = packet.rays[k].origin[a];
                direction[k / kRealLanes][a][k % kRealLanes] = packet.rays[k].direction[a];
            }
    }
    void storeTo(RayPacket& packet) const {
        for (int k = 0; k < kPacketSize; ++k) {
            const int g = k / kRealLanes, l = k % kRealLanes;
            packet.rays[k] = {{origin[g][0][l], origin[g][1][l], origin[g][2][l]},
                              {direction[g][0][l], direction[g][1][l], direction[g][2][l]}};
        }
    }
};

// The packet the renderer traces: two rectangles side by side, each of
// kPacketSize rays, with a LaneMask each (PairLanes) for the rays in use.
// How an object walks them (two walks in turn, or one) is its own affair.
// `region`, where the caller knows one, holds every ray of both packets
// (every lane): one test of a box against it stands for all the rays', and
// every ray's origin is the region's apex, bit for bit.
struct PacketPair {
    RayPacket packets[2];
    std::optional<RayFrustum> region;
};
using PairLanes = std::array<LaneMask, 2>;

}  // namespace raycast
