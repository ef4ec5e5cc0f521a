#pragma once
// Bvh::traversePacket: a packet of rays walks the tree together, a ray per
// SIMD lane of each box test. Every ray visits every leaf its own RayBoxTest
// would accept (the lanes compute the very same distances), so each gets its
// single-ray answer: nearest hit with a fixed tie-break does not depend on the
// order in which leaves come.
#include <bit>
#include <cstring>

#include "raycast/bvh.h"

namespace raycast {

using FloatP = float __attribute__((vector_size(4 * kPacketSize)));
using MaskP = std::int32_t __attribute__((vector_size(4 * kPacketSize)));

// RayBoxTest, a ray per lane. A box's low face is always met with the origin
// bracketed from above and its high face from below, whichever of the two is
// the near one, so the lanes need no per-ray choice and compute RayBoxTest's
// own distances. Rays RayBoxTest would send down its general path (a zero
// direction component, values beyond float's range) are not `usable`: they
// are traced alone.
struct PacketBoxTest {
    FloatP inv[3];
    FloatP originAbove[3], originBelow[3];
    LaneMask usable = 0;
    // All usable rays point the same way along each axis (neighbouring
    // primary rays nearly always do): each box is then entered through the
    // same face by all of them, as RayBoxTest's nearSide says for one ray.
    bool sameSides = false;
    int nearSide[3] = {};
    FloatP nearOrigin[3], farOrigin[3];

    // `beyondReach(largestOrigin, largestInverse)`: Bvh::prepare's test of a
    // ray against the tree's reach. Lanes outside `lanes` copy the first lane.
    template <typename BeyondReach>
    PacketBoxTest(const RayPacket& packet, LaneMask lanes, BeyondReach&& beyondReach) {
        // In groups of kRealLanes lanes, one register each.
        constexpr int kGroups = kPacketSize / kRealLanes;
        RealLanes origin[kGroups][3], direction[kGroups][3];
        for (int k = 0; k < kPacketSize; ++k) {
            const Ray& ray = packet.rays[(lanes >> k) & 1u ? k : std::countr_zero(lanes)];
            for (int a = 0; a < 3; ++a) {
                origin[k / kRealLanes][a][k % kRealLanes] = ray.origin[a];
                direction[k / kRealLanes][a][k % kRealLanes] = ray.direction[a];
            }
        }
        for (int g = 0; g < kGroups; ++g) {
            RealLanes largestInverse{}, largestOrigin{};
            decltype(RealLanes{} == RealLanes{}) general{};  // RayBoxTest's anyFlat || outOfRange
            for (int a = 0; a < 3; ++a) {
                const SlabAxis<RealLanes> axis(origin[g][a], direction[g][a]);
                std::memcpy(reinterpret_cast<char*>(&inv[a]) + sizeof(FloatLanes) * g, &axis.inverse, sizeof(FloatLanes));
                std::memcpy(reinterpret_cast<char*>(&originAbove[a]) + sizeof(FloatLanes) * g, &axis.above,
                            sizeof(FloatLanes));
                std::memcpy(reinterpret_cast<char*>(&originBelow[a]) + sizeof(FloatLanes) * g, &axis.below,
                            sizeof(FloatLanes));
                general |= axis.flat | axis.outOfRange;
                const RealLanes inverse = magnitudeOf(toReal(axis.inverse)), at = magnitudeOf(origin[g][a]);
                largestInverse = inverse > largestInverse ? inverse : largestInverse;
                largestOrigin = at > largestOrigin ? at : largestOrigin;
            }
            for (int l = 0; l < kRealLanes; ++l) {
                const int k = g * kRealLanes + l;
                if ((lanes >> k) & 1u && !general[l] &&
                    !beyondReach(double(largestOrigin[l]), double(largestInverse[l])))
                    usable |= 1u << k;
            }
        }
        sameSides = usable != 0;
        for (int a = 0; a < 3; ++a) {
            const bool negative = (laneBitsOf(inv[a] < 0) & usable) == usable;
            sameSides = sameSides && (negative || (laneBitsOf(inv[a] > 0) & usable) == usable);
            nearSide[a] = negative ? 1 : 0;
            nearOrigin[a] = negative ? originBelow[a] : originAbove[a];
            farOrigin[a] = negative ? originAbove[a] : originBelow[a];
        }
    }

    // Entry distances into child `c` of `node` per lane; +infinity for a miss.
    // (Results by reference: a 64-byte vector by value has no stable ABI.)
    // With `SameSides`, the rays' shared near faces give the very distances
    // the lane-wise choice below would (and empty children, lo = +inf and
    // hi = -inf, come out as misses by themselves).
    template <bool SameSides>
    void enter(const BvhNode& node, int c, const FloatP& bound, FloatP& entry) const {
        constexpr float grow = 1 + 2 * gammaFloat(3);
        FloatP nearT{}, farT = bound;
        if constexpr (SameSides) {
            for (int a = 0; a < 3; ++a) {
                const FloatP nearA = (node.bounds[nearSide[a]][a][c] - nearOrigin[a]) * inv[a];
                const FloatP farA = (node.bounds[1 - nearSide[a]][a][c] - farOrigin[a]) * inv[a];
                nearT = nearA > nearT ? nearA : nearT;
                farT = farA < farT ? farA : farT;
            }
            const FloatP infinity = FloatP{} + std::numeric_limits<float>::infinity();
            entry = nearT <= farT * grow ? nearT : infinity;
            return;
        }
        for (int a = 0; a < 3; ++a) {
            const FloatP toLow = (node.bounds[0][a][c] - originAbove[a]) * inv[a];
            const FloatP toHigh = (node.bounds[1][a][c] - originBelow[a]) * inv[a];
            const MaskP lowIsNear = toLow < toHigh;
            const FloatP nearA = lowIsNear ? toLow : toHigh, farA = lowIsNear ? toHigh : toLow;
            nearT = nearA > nearT ? nearA : nearT;
            farT = farA < farT ? farA : farT;
        }
        const FloatP infinity = FloatP{} + std::numeric_limits<float>::infinity();
        entry = nearT <= farT * grow ? nearT : infinity;
    }
};

template <typename Leaf, typename Prefetch>
void Bvh::traversePacket(const RayPacket& packet, LaneMask lanes, const Real* tMax, Leaf&& leaf,
                         Prefetch&& prefetchLeaf) const {
    if (nodes_.empty() || lanes == 0) return;
    const PacketBoxTest test(packet, lanes, [this](double largestOrigin, double largestInverse) {
        return beyondReach(largestOrigin, largestInverse);
    });
    for (LaneMask alone = lanes & ~test.usable; alone != 0; alone &= alone - 1) {
        const int k = std::countr_zero(alone);
        traverse(packet.rays[k], tMax[k], [&](std::uint32_t first, std::uint32_t count) { leaf(first, count, 1u << k); });
    }
    if (test.usable == 0) return;

    const auto walk = [&]<bool SameSides>() {
        // Per lane the bound of RayBoxTest::searchBound; -1 (below every entry
        // distance) for lanes outside the walk.
        FloatP bound = FloatP{} - 1;
        const auto refresh = [&](LaneMask changed) {
            for (; changed != 0; changed &= changed - 1) {
                const int k = std::countr_zero(changed);
                bound[k] = RayBoxTest::searchBound(tMax[k]);
            }
        };
        refresh(test.usable);

        struct Pending {
            FloatP tNear;
            std::uint32_t index, count;  // a node (count 0) or a leaf's slots
            float key;                   // the distance that orders siblings
        };
        Pending stack[kStackSize];
        int top = 0;
        Pending current{FloatP{}, 0, 0, 0.0f};
        for (;;) {
            if (current.count > 0) {
                const LaneMask active = laneBitsOf(current.tNear <= bound);
                if (active != 0) {
                    leaf(current.index, current.count, active);
                    refresh(active);
                }
            } else {
                const BvhNode& node = nodes_[current.index];
                Pending met[BvhNode::kWidth];
                int metCount = 0;
                for (int c = 0; c < BvhNode::kWidth; ++c) {
                    if (!SameSides && !(node.bounds[0][0][c] <= node.bounds[1][0][c])) continue;  // an empty child
                    FloatP tNear;
                    test.template enter<SameSides>(node, c, bound, tNear);
                    const LaneMask lanesIn = laneBitsOf(tNear <= bound);
                    if (lanesIn == 0) continue;
                    // Siblings are ordered by one ray's distance, the first lane's in.
                    met[metCount++] = {tNear, node.child[c], node.count[c], tNear[std::countr_zero(lanesIn)]};
                    // Large trees are walked at memory speed: ask for the node, or
                    // the leaf's primitives, early.
                    if (node.count[c] == 0) {
                        __builtin_prefetch(&nodes_[node.child[c]]);
                        __builtin_prefetch(reinterpret_cast<const char*>(&nodes_[node.child[c]]) + 64);
                    } else {
                        prefetchLeaf(node.child[c], node.count[c]);
                    }
                }
                if (metCount == 1) {
                    current = met[0];
                    continue;
                }
                // Push farthest first, so that the nearest pops next (sorted
                // by index: an entry is a cache line or two, copied once).
                int order[BvhNode::kWidth];
                for (int m = 0; m < metCount; ++m) {
                    int at = m;
                    while (at > 0 && met[order[at - 1]].key < met[m].key) {
                        order[at] = order[at - 1];
                        --at;
                    }
                    order[at] = m;
                }
                for (int m = 0; m < metCount; ++m) stack[top++] = met[order[m]];
            }
            // Pop, skipping what hits found since the push have put out of reach.
            do {
                if (top == 0) return;
                current = stack[--top];
            } while (laneBitsOf(current.tNear <= bound) == 0);
        }
    };
    if (test.sameSides)
        walk.template operator()<true>();
    else
        walk.template operator()<false>();
}

}  // namespace raycast
