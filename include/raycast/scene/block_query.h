#pragma once
// A block of the camera's pixels traced at once. The renderer hands over the
// rays of every pixel of one of its blocks (one sample each); an engine that
// sorts the scene by the screen (SceneBvh with a ScreenView: each triangle
// of a mesh listed in the blocks its rays may reach) answers all of them in
// one go, where Object3D::intersectPacket would take them pair by pair.
#include <optional>

#include "raycast/core/frustum.h"
#include "raycast/core/image.h"
#include "raycast/core/ray_packet.h"
#include "raycast/scene/object3d.h"

namespace raycast {

// The renderer's blocks: squares of this many pixels, from the rendered
// rectangle's corner.
constexpr int kBlockSize = 32;
constexpr int kBlockPacketsX = kBlockSize / kPacketWidth, kBlockPacketsY = kBlockSize / kPacketHeight;
static_assert(kBlockPacketsX % 2 == 0, "a block's row of packets is whole pairs");

// The rays of one sample of a block, in the pairs of packets the renderer
// traces: lane k of packet (px, py), which is packet px % 2 of pair
// (px / 2, py), is the pixel (rect.x0 + px kPacketWidth + k % kPacketWidth,
// rect.y0 + py kPacketHeight + k / kPacketWidth). Lanes outside `rect` hold
// rays too (ignored). Where the objects read regions (usesRegion), each
// pair has the region of its rays.
struct BlockRays {
    PixelRect rect;  // camera pixels, at most kBlockSize square
    PacketPair pairs[kBlockPacketsY][kBlockPacketsX / 2];

    const RayPacket& packet(int px, int py) const { return pairs[py][px / 2].packets[px % 2]; }
    // The lanes of packet (px, py) inside `rect`.
    LaneMask lanesOf(int px, int py) const {
        LaneMask lanes = 0;
        for (int k = 0; k < kPacketSize; ++k)
            if (rect.x0 + px * kPacketWidth + k % kPacketWidth < rect.x1 &&
                rect.y0 + py * kPacketHeight + k / kPacketWidth < rect.y1)
                lanes |= 1u << k;
        return lanes;
    }
    PairLanes lanesOfPair(int q, int py) const { return {lanesOf(2 * q, py), lanesOf(2 * q + 1, py)}; }
};

// A hit per ray of BlockRays, pair by pair alike.
struct BlockHits {
    PacketPairHits pairs[kBlockPacketsY][kBlockPacketsX / 2];

    Hit (&packet(int px, int py))[kPacketSize] { return pairs[py][px / 2][px % 2]; }
    const Hit (&packet(int px, int py) const)[kPacketSize] { return pairs[py][px / 2][px % 2]; }
};

class BlockQuery {
public:
    virtual ~BlockQuery() = default;
    // Sets the hit of every ray of `rays` inside its rect (Hit{} for a
    // miss): exactly what the same scene's intersectPacket gives each of
    // them from a cleared hit.
    virtual void intersectBlock(const BlockRays& rays, BlockHits& hits) const = 0;
    // False only when no ray through the camera pixels of `rect` can hit
    // anything: then none need be made.
    virtual bool mayHit(const PixelRect& rect) const = 0;
};

}  // namespace raycast
