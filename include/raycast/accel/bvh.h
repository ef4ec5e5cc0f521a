#pragma once
#include <bit>
#include <cstdint>
#include <functional>
#include <vector>

#include "raycast/core/bounds.h"
#include "raycast/core/lanes.h"
#include "raycast/core/memory.h"
#include "raycast/core/ray.h"
#include "raycast/core/ray_packet.h"
#include "raycast/core/robust.h"

namespace raycast {

// A node's four children side by side (core/lanes.h).
using Float4 = Lanes<float, 4>;
using Mask4 = Lanes<std::int32_t, 4>;

// A four-wide node: the children's boxes in float, rounded outward from the
// Real boxes (conservative for Real rays), laid out axis by axis so that one
// ray meets all four boxes at once. A child is an inner node (count 0) or a
// leaf (a run of `count` primitive slots); unused children have empty boxes,
// which no ray enters.
struct alignas(16) BvhNode {
    static constexpr int kWidth = 4;
    Float4 bounds[2][3];  // [0]: the low faces, [1]: the high faces, per axis
    std::uint32_t child[kWidth];  // inner: node index; leaf: first slot
    std::uint32_t count[kWidth];  // primitives in a leaf child; 0 for an inner child

    Bounds3 childBox(int c) const {
        return {{bounds[0][0][c], bounds[0][1][c], bounds[0][2][c]}, {bounds[1][0][c], bounds[1][1][c], bounds[1][2][c]}};
    }
};

// One axis of a ray's set-up for slab tests in float (BoxTest, bvh_packet.h), for
// a Real (one ray) or a RealLanes (rays of a packet, a register's worth: the
// same operations lane by lane, so the same bits): the float inverse of the
// direction component (0 where it is zero, "flat") and two floats bracketing
// the Real origin. `Flag` is bool for one ray, a mask vector for lanes.
template <typename R>
struct SlabAxis {
    using F = decltype(toFloat(R{}));
    using Flag = decltype(R{} == R{});
    F inverse;
    F below, above;  // below <= origin <= above
    Flag flat;
    Flag outOfRange;  // the inverse or the origin beyond float's normal range

    SlabAxis(R origin, R direction) {
        constexpr Real kLow = std::numeric_limits<float>::min(), kHigh = std::numeric_limits<float>::max();
        const R zero{};
        flat = direction == 0;
        inverse = toFloat(flat ? zero : (zero + 1) / direction);
        // Round to nearest lands within half an ulp (2^-24 relative) of the
        // origin; four ulps (2^-22) and the smallest denormal each way then
        // bracket it for certain, without branching on the bits.
        const R margin = magnitudeOf(origin) * Real(0x1p-22) + Real(std::numeric_limits<float>::denorm_min());
        below = toFloat(origin - margin);
        above = toFloat(origin + margin);
        // Compared in Real, where the floats are exact: | and &, no branches.
        // (The origin as it is: one that would round down to float's largest
        // counts as beyond it, which only sends it to the exact tests.)
        const R magnitude = magnitudeOf(toReal(inverse));
        const Flag inverseInRange = (magnitude >= kLow) & (magnitude <= kHigh);
        const Flag originInRange = magnitudeOf(origin) <= kHigh;
        outOfRange = ((!flat) & (!inverseInRange)) | (!originInRange);
    }
};

// The bound to compare entry distances with (bvh_packet.h's BoxTest): tMax
// enlarged for rounding, finite so that an entry distance of +infinity never
// passes. (Beyond max / 4 the clamp is harmless: Bvh::beyondReach sends rays
// whose box distances could get near it down the general path.)
inline float boxSearchBound(Real tMax) {
    constexpr float grow = 1 + 2 * gammaFloat(3);
    const float t = nextFloatUp(static_cast<float>(std::min<Real>(tMax, std::numeric_limits<float>::max() / 4)));
    return t * grow;
}

// How a Bvh is built. Both give conservative boxes, so a ray meets the same
// primitives' exact tests either way (the same hits); they differ in time:
// kSah: the binned surface area heuristic (Wald, "On fast Construction of
//   SAH-based Bounding Volume Hierarchies", 2007): the tighter tree, which
//   rays walk faster;
// kMorton: a linear build along a Morton curve (accel/morton_build.h): a
//   sort and a pass, half the SAH's time over a large mesh, a looser tree.
enum class BvhBuild { kSah, kMorton };

// A bounding volume hierarchy over primitives given by their boxes. The
// layout depends only on the boxes and the BvhBuild, never on the thread
// count.
class Bvh {
public:
    static constexpr int kMaxDepth = 96;  // the build falls back to median splits long before
    // Each level of the wide tree leaves at most three siblings waiting.
    static constexpr int kStackSize = 3 * kMaxDepth + 4;

    Bvh() = default;
    // `boundsOf(i)` is the box of primitive i < count; `threads` only sets how
    // many cores build, not the result.
    Bvh(std::size_t count, const std::function<Bounds3(std::size_t)>& boundsOf, int threads,
        BvhBuild build = BvhBuild::kSah);

    const LargeVector<BvhNode>& nodes() const { return nodes_; }
    // Slot -> primitive index: leaves cover runs of slots.
    const LargeArray<std::uint32_t>& order() const { return order_; }
    // The box around everything, as the tree stores it (rounded outward);
    // empty when some primitive lies beyond float's range, where the stored
    // boxes are clamped and bound nothing.
    Bounds3 bounds() const;

    // Visits, nearest first along the first lane's ray, every leaf whose box
    // some ray of a packet of N lanes (`rayAt(k)`: lane k's ray; one ray is a
    // packet of one lane) meets at t <= tMaxAt(k) (inclusive: equal-t hits
    // still compete), once, with the lanes that meet it; `leaf(firstSlot,
    // count, lanes)` may lower tMaxAt(k) of those lanes. `prefetchLeaf(firstSlot, count)` hears of a leaf as soon as some
    // lane meets its box, so that its primitives can be on their way.
    template <int N, typename RayAt, typename TMaxAt, typename Leaf, typename Prefetch>
    void traverse(const RayAt& rayAt, LaneMask lanes, const TMaxAt& tMaxAt, Leaf&& leaf, Prefetch&& prefetchLeaf) const;
    // Two packets' walks at once, a step of one and then of the other: each
    // packet's arithmetic fills the time the other waits for memory or for
    // its own long chains of dependent operations. `leaf(firstSlot, count,
    // lanesA, lanesB)` hears of each leaf with the lanes of each packet that
    // meet it, as traverse() would for each packet (one of the two is empty,
    // except in a tree of one leaf, which both visit at once: see
    // visitSlots).
    template <int N, typename RayAt, typename TMaxAt, typename Leaf, typename Prefetch>
    void traversePair(const RayAt& raysA, LaneMask lanesA, const TMaxAt& tMaxA, const RayAt& raysB,
                      LaneMask lanesB, const TMaxAt& tMaxB, Leaf&& leaf, Prefetch&& prefetchLeaf) const;

    // Visits, in no particular order, every leaf whose box `mayHold(child,
    // box)` does not rule out, once: `leaf(firstSlot, count)`; a tree of one
    // leaf, that leaf without asking (its few slots are the caller's to
    // test). `child` numbers the boxes as node index * kWidth + child, for
    // what a caller keeps beside them; `box` is nodes()[child / kWidth]'s
    // childBox. For a query that bounds all its rays at once (a frustum).
    // Boxes clamped to float's range are not asked about: they are met.
    template <typename MayHold, typename Leaf>
    void visitMeeting(const MayHold& mayHold, Leaf&& leaf) const;
    // The tree is one leaf, whose slots no box test has culled.
    bool isOneLeaf() const { return oneLeaf_; }

private:
    // A tree of one leaf of several slots, walked by a pair: its slots, runs
    // of them at a time, each with the lanes of both packets that meet the
    // slots' own boxes. Rays skip the primitives they cannot hit, while
    // those that may be hit (a mesh, say) still hear of both packets at
    // once, so that their own walks go on in turns.
    template <int N, typename RayAt, typename TMaxAt, typename Leaf>
    void visitSlots(const RayAt& raysA, LaneMask lanesA, const TMaxAt& tMaxA, const RayAt& raysB,
                    LaneMask lanesB, const TMaxAt& tMaxB, Leaf& leaf) const;
    // The walk of one packet, in whichever form its box test needs.
    template <int N, typename Test, typename TMaxAt, typename Leaf, typename Prefetch>
    void walkAlone(const Test& test, const TMaxAt& tMaxAt, Leaf& leaf, Prefetch& prefetchLeaf) const;
    // The box test's check of rays (a Real or RealLanes at a time) against
    // this tree's reach.
    auto reachTest() const {
        return [this](auto largestOrigin, auto largestInverse) { return beyondReach(largestOrigin, largestInverse); };
    }
    // A ray's box distances in this tree, of up to (reach + |origin|) /
    // |direction|, would not stay far inside float's range (a far box would
    // seem out of reach): the box test then counts every box as met. A bool
    // for one Real, a mask for lanes.
    template <typename R>
    auto beyondReach(R largestOrigin, R largestInverse) const {
        constexpr Real kLargestDistance = std::numeric_limits<float>::max() / 16;
        const auto beyond = (Real(reach_) + largestOrigin) * largestInverse > kLargestDistance;
        return exceedsFloat_ ? beyond == beyond : beyond;  // (every lane, or those beyond)
    }

    LargeVector<BvhNode> nodes_;
    LargeArray<std::uint32_t> order_;
    // Some primitive reaches beyond float's range (|coordinate| > 3.4e38): its
    // box is clamped to the largest floats, which no longer bound it, so every
    // box counts as met and only the exact tests decide.
    bool exceedsFloat_ = false;
    double reach_ = 0;  // the largest |coordinate| of any box
    // The tree is one leaf (a few primitives): a packet alone visits it with
    // every lane, without a box test, as the primitives' own tests cull.
    bool oneLeaf_ = false;
    // For one leaf: its slots' boxes, four to a node (slot 4 n + c is child c
    // of node n, a leaf of one), for visitSlots.
    std::vector<BvhNode> slotBoxes_;
};

}  // namespace raycast
