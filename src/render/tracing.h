#pragma once
// The renderer's shared pieces (internal to render/): how a render is cut into
// blocks that threads take as they come free, and how the rays through a pair
// of packets of image-plane points are traced and shaded. The uniform tracer
// (renderer.cpp) and the adaptive one (adaptive_tracer.h) differ only in which
// points they hand over and what they make of the colours.
#include <algorithm>
#include <atomic>
#include <bit>
#include <cstdint>
#include <cstring>

#include "raycast/core/image.h"
#include "raycast/core/ray_packet.h"
#include "raycast/render/renderer.h"

namespace raycast {

// Every thread writes these, once a block: each on a cache line of its own.
struct alignas(64) BlockCount {
    std::atomic<int> value{0};
};
struct alignas(64) RayCount {
    std::atomic<std::uint64_t> value{0};
};

// The counters the threads of one render share.
struct RenderCounters {
    BlockCount nextBlock, doneBlocks;
    RayCount rays;
};

// A rendered rectangle cut into squares of `size` pixels, numbered row by row.
class BlockGrid {
public:
    BlockGrid(const PixelRect& rect, int size)
        : rect_(rect),
          size_(size),
          blocksX_((rect.width() + size - 1) / size),
          blocks_(blocksX_ * ((rect.height() + size - 1) / size)) {}
    int blocks() const { return blocks_; }
    const PixelRect& rect() const { return rect_; }
    // Block `block`, in the rectangle's own coordinates (its corner is (0, 0)).
    PixelRect block(int block) const {
        const int x0 = (block % blocksX_) * size_, y0 = (block / blocksX_) * size_;
        return {x0, y0, std::min(x0 + size_, rect_.width()), std::min(y0 + size_, rect_.height())};
    }

private:
    PixelRect rect_;
    int size_, blocksX_, blocks_;
};

// A thread's loop: takes blocks as they come free until none is left; for
// each, adds the rays renderBlock(block) says it cast and calls afterBlock().
template <typename RenderBlock, typename AfterBlock>
void takeBlocks(const BlockGrid& grid, RenderCounters& counters, RenderBlock&& renderBlock, AfterBlock&& afterBlock) {
    for (int block = counters.nextBlock.value++; block < grid.blocks(); block = counters.nextBlock.value++) {
        counters.rays.value += renderBlock(grid.block(block));
        ++counters.doneBlocks.value;
        afterBlock();
    }
}

// Image-plane points for the lanes of a pair of packets.
struct PairPoints {
    Real x[2][kPacketSize], y[2][kPacketSize];
};
using PairColours = Vec3[2][kPacketSize];

// Traces the rays through the points of N (1 or 2) packets and shades every
// lane of `lanes` (the background on a miss); lanes outside `lanes` must hold
// points too (they are traced and ignored). `hits` must come cleared.
class PairShader {
public:
    PairShader(const Scene& scene, const Object3D& objects)
        : scene_(scene), objects_(objects), withRegion_(objects.usesRegion()) {}

    template <int N>
    void trace(const PairPoints& points, PairLanes lanes, PacketPairHits& hits, PairColours& colours) const {
        PacketPair pair{};
        generate<N>(points, pair.packets, pair.region);
        const PairLanes found = objects_.intersectPacket(pair, lanes, hits);
        for (int p = 0; p < N; ++p) shadePacket(pair.packets[p], hits[p], lanes[p], found[p], colours[p]);
    }

    // The rays through the points of N packets into packets[0..N), and
    // their region where the objects read one.
    template <int N>
    void generate(const PairPoints& points, RayPacket* packets, std::optional<RayFrustum>& region) const {
        for (int p = 0; p < N; ++p) scene_.camera.generatePacket(points.x[p], points.y[p], packets[p]);
        if (withRegion_) region = regionOf<N>(points);
    }

    // The colours of a packet's lanes of `lanes` from hits already found
    // (a miss: hit.found() false), as trace() shades them.
    void shadeFound(const RayPacket& packet, const Hit (&hits)[kPacketSize], LaneMask lanes,
                    Vec3 (&colours)[kPacketSize]) const {
        LaneMask found = 0;
        for (LaneMask rest = lanes; rest != 0; rest &= rest - 1)
            if (hits[std::countr_zero(rest)].found()) found |= rest & -rest;
        shadePacket(packet, hits, lanes, found, colours);
    }

    // The course's Phong sum over all lights at a found hit (no shadows).
    Vec3 shade(const Ray& ray, const Hit& hit) const;
    // A miss's colour.
    const Vec3& background() const { return scene_.background; }

private:
    // The colours of a packet's lanes of `lanes`: shade()'s, a register of
    // lanes at a time, where `found` has a hit; the background elsewhere.
    void shadePacket(const RayPacket& packet, const Hit (&hits)[kPacketSize], LaneMask lanes, LaneMask found,
                     Vec3 (&colours)[kPacketSize]) const;
    // shade() for the kRealLanes rays from `rays` on, in the lanes of `lit`.
    Vec3Lanes shadeRegister(const Ray* rays, const Hit* hits, unsigned lit) const;

    // The frustum of the rays through the points of N packets (their
    // extremes a register of points at a time).
    template <int N>
    RayFrustum regionOf(const PairPoints& points) const {
        RealLanes x0, x1, y0, y1;
        std::memcpy(&x0, points.x[0], sizeof x0);
        std::memcpy(&y0, points.y[0], sizeof y0);
        x1 = x0, y1 = y0;
        for (int p = 0; p < N; ++p)
            for (int g = 0; g < kPacketSize / kRealLanes; ++g) {
                RealLanes x, y;
                std::memcpy(&x, points.x[p] + g * kRealLanes, sizeof x);
                std::memcpy(&y, points.y[p] + g * kRealLanes, sizeof y);
                x0 = x < x0 ? x : x0, x1 = x > x1 ? x : x1;
                y0 = y < y0 ? y : y0, y1 = y > y1 ? y : y1;
            }
        for (int l = 1; l < kRealLanes; ++l) {
            x0[0] = std::min(x0[0], x0[l]), x1[0] = std::max(x1[0], x1[l]);
            y0[0] = std::min(y0[0], y0[l]), y1[0] = std::max(y1[0], y1[l]);
        }
        return scene_.camera.frustum(x0[0], y0[0], x1[0], y1[0]);
    }

    const Scene& scene_;
    const Object3D& objects_;
    bool withRegion_;
};

}  // namespace raycast
