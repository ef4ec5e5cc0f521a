#pragma once
// Bvh::traversePacket: a packet of rays walks the tree together, a ray per
// SIMD lane of each box test. Every ray visits every leaf its own RayBoxTest
// would accept (the lanes compute the very same distances), so each gets its
// single-ray answer: nearest hit with a fixed tie-break does not depend on the
// order in which leaves come; so, too, when two packets' walks take turns
// (Bvh::traversePacketPair).
#include <bit>
#include <cstring>
#include <type_traits>

#include "raycast/accel/bvh.h"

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
    // (Inlined by force: with two walks calling it, GCC kept it out of line.)
    template <typename BeyondReach>
    [[gnu::always_inline]] PacketBoxTest(const RayPacket& packet, LaneMask lanes, BeyondReach&& beyondReach) {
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

// One packet's walk of a tree, a node or a leaf per step, so that two walks
// can take turns (Bvh::traversePacketPair). Nearest child first, by the
// first lane's distance; a pending entry is skipped once hits have put it
// out of every lane's reach.
template <bool SameSides, typename Leaf, typename Prefetch>
class PacketWalk {
public:
    PacketWalk(const LargeVector<BvhNode>& nodes, const PacketBoxTest& test, const Real* tMax, Leaf& leaf,
               Prefetch& prefetchLeaf)
        : nodes_(nodes), test_(test), tMax_(tMax), leaf_(leaf), prefetchLeaf_(prefetchLeaf) {
        refresh(test.usable);
    }

    // Visits the current node or leaf and moves on; false when nothing is left.
    // (Inlined by force, as is enterNode: as calls, they would keep the walk's
    // state in memory between steps; one packet's walk took 10% longer.)
    [[gnu::always_inline]] bool step() {
        if (current_.count > 0) {
            const LaneMask active = laneBitsOf(current_.tNear <= bound_);
            if (active != 0) {
                leaf_(current_.index, current_.count, active);
                refresh(active);
            }
        } else if (enterNode()) {
            return true;
        }
        // Pop, skipping what hits found since the push have put out of reach.
        do {
            if (top_ == 0) return false;
            current_ = stack_[--top_];
        } while (laneBitsOf(current_.tNear <= bound_) == 0);
        return true;
    }

private:
    struct Pending {
        FloatP tNear;
        std::uint32_t index, count;  // a node (count 0) or a leaf's slots
        float key;                   // the distance that orders siblings
    };

    // Per lane the bound of RayBoxTest::searchBound; -1 (below every entry
    // distance) for lanes outside the walk.
    void refresh(LaneMask changed) {
        for (; changed != 0; changed &= changed - 1) {
            const int k = std::countr_zero(changed);
            bound_[k] = RayBoxTest::searchBound(tMax_[k]);
        }
    }

    // Tests the current node's children: true when exactly one is met (it
    // becomes the current entry), else the met ones are pushed.
    [[gnu::always_inline]] bool enterNode() {
        const BvhNode& node = nodes_[current_.index];
        Pending met[BvhNode::kWidth];
        int metCount = 0;
        for (int c = 0; c < BvhNode::kWidth; ++c) {
            if (!SameSides && !(node.bounds[0][0][c] <= node.bounds[1][0][c])) continue;  // an empty child
            FloatP tNear;
            test_.template enter<SameSides>(node, c, bound_, tNear);
            const LaneMask lanesIn = laneBitsOf(tNear <= bound_);
            if (lanesIn == 0) continue;
            // Siblings are ordered by one ray's distance, the first lane's in.
            met[metCount++] = {tNear, node.child[c], node.count[c], tNear[std::countr_zero(lanesIn)]};
            // Large trees are walked at memory speed: ask for the node, or
            // the leaf's primitives, early.
            if (node.count[c] == 0) {
                __builtin_prefetch(&nodes_[node.child[c]]);
                __builtin_prefetch(reinterpret_cast<const char*>(&nodes_[node.child[c]]) + 64);
            } else {
                prefetchLeaf_(node.child[c], node.count[c]);
            }
        }
        if (metCount == 1) {
            current_ = met[0];
            return true;
        }
        // Push farthest first, so that the nearest pops next (sorted by
        // index: an entry is a cache line or two, copied once).
        int order[BvhNode::kWidth];
        for (int m = 0; m < metCount; ++m) {
            int at = m;
            while (at > 0 && met[order[at - 1]].key < met[m].key) {
                order[at] = order[at - 1];
                --at;
            }
            order[at] = m;
        }
        for (int m = 0; m < metCount; ++m) stack_[top_++] = met[order[m]];
        return false;
    }

    const LargeVector<BvhNode>& nodes_;
    const PacketBoxTest& test_;
    const Real* tMax_;
    Leaf& leaf_;
    Prefetch& prefetchLeaf_;
    FloatP bound_ = FloatP{} - 1;
    Pending stack_[Bvh::kStackSize];
    int top_ = 0;
    Pending current_{FloatP{}, 0, 0, 0.0f};
};

template <typename Leaf>
void Bvh::traceUnusable(const PacketBoxTest& test, const RayPacket& packet, LaneMask lanes, const Real* tMax,
                        Leaf& leaf) const {
    for (LaneMask alone = lanes & ~test.usable; alone != 0; alone &= alone - 1) {
        const int k = std::countr_zero(alone);
        traverse(packet.rays[k], tMax[k], [&](std::uint32_t first, std::uint32_t count) { leaf(first, count, 1u << k); });
    }
}

// Calls body.template operator()<SameSides>() for the packet's test.
template <typename Body>
inline void withSides(const PacketBoxTest& test, Body&& body) {
    if (test.sameSides)
        body.template operator()<true>();
    else
        body.template operator()<false>();
}

template <typename Leaf, typename Prefetch>
void Bvh::traversePacket(const RayPacket& packet, LaneMask lanes, const Real* tMax, Leaf&& leaf,
                         Prefetch&& prefetchLeaf) const {
    if (nodes_.empty() || lanes == 0) return;
    const PacketBoxTest test(packet, lanes, reachTest());
    traceUnusable(test, packet, lanes, tMax, leaf);
    if (test.usable == 0) return;
    withSides(test, [&]<bool SameSides>() {
        PacketWalk<SameSides, std::remove_reference_t<Leaf>, std::remove_reference_t<Prefetch>> walk(
            nodes_, test, tMax, leaf, prefetchLeaf);
        while (walk.step()) {
        }
    });
}

template <typename LeafA, typename LeafB, typename Prefetch>
void Bvh::traversePacketPair(const RayPacket& packetA, LaneMask lanesA, const Real* tMaxA, LeafA&& leafA,
                             const RayPacket& packetB, LaneMask lanesB, const Real* tMaxB, LeafB&& leafB,
                             Prefetch&& prefetchLeaf) const {
    if (nodes_.empty()) return;
    if (lanesA == 0 || lanesB == 0) {
        traversePacket(packetA, lanesA, tMaxA, leafA, prefetchLeaf);
        traversePacket(packetB, lanesB, tMaxB, leafB, prefetchLeaf);
        return;
    }
    const PacketBoxTest testA(packetA, lanesA, reachTest()), testB(packetB, lanesB, reachTest());
    traceUnusable(testA, packetA, lanesA, tMaxA, leafA);
    traceUnusable(testB, packetB, lanesB, tMaxB, leafB);
    using Fetch = std::remove_reference_t<Prefetch>;
    withSides(testA, [&]<bool SidesA>() {
        withSides(testB, [&]<bool SidesB>() {
            PacketWalk<SidesA, std::remove_reference_t<LeafA>, Fetch> a(nodes_, testA, tMaxA, leafA, prefetchLeaf);
            PacketWalk<SidesB, std::remove_reference_t<LeafB>, Fetch> b(nodes_, testB, tMaxB, leafB, prefetchLeaf);
            // A packet without usable rays has nothing to walk.
            bool aOn = testA.usable != 0, bOn = testB.usable != 0;
            while (aOn && bOn) {
                aOn = a.step();
                bOn = b.step();
            }
            while (aOn) aOn = a.step();
            while (bOn) bOn = b.step();
        });
    });
}

}  // namespace raycast
