#pragma once
// Bvh's walks: a packet of rays walks the tree together, a ray per SIMD lane
// of each box test, and one ray is a packet of one lane. Every ray visits a
// superset of the leaves its box meets, so each gets its exact answer from
// the leaf tests: nearest hit with a fixed tie-break does not depend on the
// order in which leaves come; so, too, when two packets' walks take turns
// (Bvh::traversePair).
#include <bit>
#include <cstring>
#include <type_traits>

#include "raycast/accel/bvh.h"

namespace raycast {

// The lanes of a walk of N rays (N = 1: a single ray): a float and a mask per
// ray, and the Reals the set-up computes in (a register's worth at a time,
// or one Real for fewer rays).
template <int N>
struct WalkLanes {
    using Float = Lanes<float, N>;
    using Mask = Lanes<std::int32_t, N>;
    using Reals = std::conditional_t<(N < kRealLanes), Real, RealLanes>;
    static constexpr int kPerGroup = N < kRealLanes ? 1 : kRealLanes;
    static constexpr int kGroups = N / kPerGroup;
};

// Bit l of a flag: a bool for one Real, a mask's lane bits for lanes.
inline LaneMask flagBits(bool flag) { return flag ? 1u : 0u; }
inline LaneMask flagBits(MaskLanes flag) { return laneBitsOf(flag); }

// The rays of a walk prepared for slab tests in float (after pbrt-v4's robust
// ray/box test, section 6.8.2), a ray per lane, against one child box at a
// time: every distance carries at most three roundings (the difference, the
// product, the float inverse), so far distances are enlarged by
// 1 + 2 gamma(3), and the search bound likewise (boxSearchBound); the Real
// origin is bracketed by two floats, a box's low face met with the origin
// bracketed from above and its high face from below, so that the near
// distance comes from one and the far from the other. Lanes outside the
// walk copy its first ray.
//
// `General` rays, rare, are handled lane by lane with masks: a zero
// direction component has no slab distances (along it the ray is inside the
// slab for all t or for none, which a containment test of the bracketed
// origin decides: a huge finite inverse would not do, the origin may lie a
// denormal away from a face, and huge times tiny is tiny); a ray whose
// inverse or origin is beyond float's normal range, or whose distances in
// this tree would be (Bvh::beyondReach), has no conservative float test, so
// it meets every box at distance 0 and only the exact tests decide.
template <int N>
struct BoxTest {
    using Float = typename WalkLanes<N>::Float;
    using Mask = typename WalkLanes<N>::Mask;
    Float inv[3];
    Float originAbove[3], originBelow[3];
    LaneMask lanes;
    bool general = false;  // some lane is flat or out of range
    Mask flat[3] = {};     // per axis, with `general`: the lanes whose component is zero
    Mask outOfRange = {};  // with `general`: the lanes that meet every box
    // All rays point the same way along each axis (neighbouring primary
    // rays nearly always do): each box is then entered through the same
    // face by all of them.
    bool sameSides = false;
    int nearSide[3] = {};  // per axis: the BvhNode::bounds side the rays enter by (1: the high face)
    Float nearOrigin[3], farOrigin[3];

    // `beyondReach(largestOrigin, largestInverse)`: Bvh's test of a ray
    // against the tree's reach. (Inlined by force: with two walks calling
    // it, GCC kept it out of line.)
    // `rayAt(k)` is lane k's ray.
    template <typename RayAt, typename BeyondReach>
    [[gnu::always_inline]] BoxTest(const RayAt& rayAt, LaneMask inWalk, BeyondReach&& beyondReach) : lanes(inWalk) {
        LaneMask generalBits = 0, outBits = 0;
        setUp(rayAt, beyondReach, generalBits, outBits);
        general = (generalBits & lanes) != 0;
        if (general) {
            // A flat component has inverse 0; a lane whose inverse rounds to
            // 0 otherwise is out of range, and meets every box anyway.
            for (int a = 0; a < 3; ++a) flat[a] = inv[a] == Float{};
            for (int k = 0; k < N; ++k) outOfRange[k] = (outBits >> k) & 1u ? -1 : 0;
        }
        sameSides = !general;
        for (int a = 0; a < 3; ++a) {
            const bool negative = (laneBitsOf(inv[a] < 0) & lanes) == lanes;
            sameSides = sameSides && (negative || (laneBitsOf(inv[a] > 0) & lanes) == lanes);
            nearSide[a] = negative ? 1 : 0;
            nearOrigin[a] = negative ? originBelow[a] : originAbove[a];
            farOrigin[a] = negative ? originAbove[a] : originBelow[a];
        }
    }

    // Entry distances into child `c` of `node` per lane; +infinity for a miss.
    // (Results by reference: a 64-byte vector by value has no stable ABI.)
    // With `SameSides`, the rays' shared near faces give the very distances
    // the lane-wise choice below would (and empty children, lo = +inf and
    // hi = -inf, come out as misses by themselves; the walk skips them
    // otherwise).
    template <bool SameSides, bool General>
    [[gnu::always_inline]] void enter(const BvhNode& node, int c, const Float& bound, Float& entry) const {
        constexpr float grow = 1 + 2 * gammaFloat(3);
        const Float infinity = Float{} + std::numeric_limits<float>::infinity();
        Float nearT{}, farT = bound;
        for (int a = 0; a < 3; ++a) {
            Float nearA, farA;
            if constexpr (SameSides) {
                nearA = (node.bounds[nearSide[a]][a][c] - nearOrigin[a]) * inv[a];
                farA = (node.bounds[1 - nearSide[a]][a][c] - farOrigin[a]) * inv[a];
            } else {
                const Float toLow = (node.bounds[0][a][c] - originAbove[a]) * inv[a];
                const Float toHigh = (node.bounds[1][a][c] - originBelow[a]) * inv[a];
                const Mask lowIsNear = toLow < toHigh;
                nearA = lowIsNear ? toLow : toHigh;
                farA = lowIsNear ? toHigh : toLow;
            }
            if constexpr (General) {
                const Mask inside = (node.bounds[0][a][c] <= originAbove[a]) & (node.bounds[1][a][c] >= originBelow[a]);
                nearA = flat[a] ? (inside ? -infinity : infinity) : nearA;
                farA = flat[a] ? (inside ? infinity : -infinity) : farA;
            }
            nearT = nearA > nearT ? nearA : nearT;
            farT = farA < farT ? farA : farT;
        }
        entry = nearT <= farT * grow ? nearT : infinity;
        if constexpr (General) entry = outOfRange ? Float{} : entry;
    }

    // The lanes that enter child c of `node` at a distance within `bound`
    // (per lane; -1 outside the walk), whichever form the test takes.
    LaneMask lanesEntering(const BvhNode& node, int c, const Float& bound) const {
        Float entry;
        if (general)
            enter<false, true>(node, c, bound, entry);
        else
            enter<false, false>(node, c, bound, entry);
        return laneBitsOf(entry <= bound) & lanes;
    }

private:
    // The slab set-up of every lane, a group of Reals at a time; as bits, the
    // lanes that need the general path and those out of range.
    template <typename RayAt, typename BeyondReach>
    [[gnu::always_inline]] void setUp(const RayAt& rayAt, BeyondReach& beyondReach, LaneMask& generalBits,
                                      LaneMask& outBits) {
        using Reals = typename WalkLanes<N>::Reals;
        constexpr int kPerGroup = WalkLanes<N>::kPerGroup, kGroups = WalkLanes<N>::kGroups;
        constexpr std::size_t kBytes = sizeof(float) * kPerGroup;
        Reals origin[kGroups][3], direction[kGroups][3];
        for (int k = 0; k < N; ++k) {
            const Ray& ray = rayAt((lanes >> k) & 1u ? k : std::countr_zero(lanes));
            for (int a = 0; a < 3; ++a) {
                const Real o = ray.origin[a], d = ray.direction[a];
                std::memcpy(reinterpret_cast<char*>(&origin[k / kPerGroup][a]) + sizeof(Real) * (k % kPerGroup), &o,
                            sizeof(Real));
                std::memcpy(reinterpret_cast<char*>(&direction[k / kPerGroup][a]) + sizeof(Real) * (k % kPerGroup),
                            &d, sizeof(Real));
            }
        }
        for (int g = 0; g < kGroups; ++g) {
            Reals largestInverse{}, largestOrigin{};
            decltype(Reals{} == Reals{}) flat{}, out{};
            for (int a = 0; a < 3; ++a) {
                const SlabAxis<Reals> axis(origin[g][a], direction[g][a]);
                std::memcpy(reinterpret_cast<char*>(&inv[a]) + kBytes * g, &axis.inverse, kBytes);
                std::memcpy(reinterpret_cast<char*>(&originAbove[a]) + kBytes * g, &axis.above, kBytes);
                std::memcpy(reinterpret_cast<char*>(&originBelow[a]) + kBytes * g, &axis.below, kBytes);
                flat = flat | axis.flat;
                out = out | axis.outOfRange;
                const Reals inverse = magnitudeOf(toReal(axis.inverse)), at = magnitudeOf(origin[g][a]);
                largestInverse = larger(largestInverse, inverse);
                largestOrigin = larger(largestOrigin, at);
            }
            outBits |= flagBits(beyondReach(largestOrigin, largestInverse)) << (g * kPerGroup);
            outBits |= flagBits(out) << (g * kPerGroup);
            generalBits |= (flagBits(flat) << (g * kPerGroup)) | outBits;
        }
    }
};

// One packet's walk of a tree, a node or a leaf per step, so that two walks
// can take turns (Bvh::traversePair). Nearest child first, by the first
// lane's distance; a pending entry is skipped once hits have put it out of
// every lane's reach.
template <int N, bool SameSides, bool General, typename TMaxAt, typename Leaf, typename Prefetch>
class PacketWalk {
    using Float = typename WalkLanes<N>::Float;

public:
    PacketWalk(const LargeVector<BvhNode>& nodes, const BoxTest<N>& test, const TMaxAt& tMaxAt, Leaf& leaf,
               Prefetch& prefetchLeaf)
        : nodes_(nodes), test_(test), tMaxAt_(tMaxAt), leaf_(leaf), prefetchLeaf_(prefetchLeaf) {
        refresh(test.lanes);
    }

    // Visits the current node or leaf and moves on; false when nothing is left.
    // (Inlined by force, as is enterNode: as calls, they would keep the walk's
    // state in memory between steps.)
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
        Float tNear;
        std::uint32_t index, count;  // a node (count 0) or a leaf's slots
        float key;                   // the distance that orders siblings
    };

    // Per lane boxSearchBound(tMaxAt(k)); -1 (below every entry distance) for
    // lanes outside the walk.
    void refresh(LaneMask changed) {
        for (; changed != 0; changed &= changed - 1) {
            const int k = std::countr_zero(changed);
            bound_[k] = boxSearchBound(tMaxAt_(k));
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
            Float tNear;
            test_.template enter<SameSides, General>(node, c, bound_, tNear);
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
    const BoxTest<N>& test_;
    const TMaxAt& tMaxAt_;
    Leaf& leaf_;
    Prefetch& prefetchLeaf_;
    Float bound_ = Float{} - 1;
    Pending stack_[Bvh::kStackSize];
    int top_ = 0;
    Pending current_{Float{}, 0, 0, 0.0f};
};

// Calls body.template operator()<SameSides>() for the test (never General).
template <typename Test, typename Body>
inline void withSides(const Test& test, Body&& body) {
    if (test.sameSides)
        body.template operator()<true>();
    else
        body.template operator()<false>();
}

template <int N, typename Test, typename TMaxAt, typename Leaf, typename Prefetch>
void Bvh::walkAlone(const Test& test, const TMaxAt& tMaxAt, Leaf& leaf, Prefetch& prefetchLeaf) const {
    const auto run = [&]<bool SameSides, bool General>() {
        PacketWalk<N, SameSides, General, TMaxAt, Leaf, Prefetch> walk(nodes_, test, tMaxAt, leaf, prefetchLeaf);
        while (walk.step()) {
        }
    };
    if (test.general)
        run.template operator()<false, true>();
    else if (test.sameSides)
        run.template operator()<true, false>();
    else
        run.template operator()<false, false>();
}

template <int N, typename RayAt, typename TMaxAt, typename Leaf, typename Prefetch>
void Bvh::traverse(const RayAt& rayAt, LaneMask lanes, const TMaxAt& tMaxAt, Leaf&& leaf, Prefetch&& prefetchLeaf) const {
    if (nodes_.empty() || lanes == 0) return;
    if (oneLeaf_) {
        leaf(nodes_[0].child[0], nodes_[0].count[0], lanes);
        return;
    }
    const BoxTest<N> test(rayAt, lanes, reachTest());
    walkAlone<N>(test, tMaxAt, leaf, prefetchLeaf);
}

template <int N, typename RayAt, typename TMaxAt, typename Leaf>
void Bvh::visitSlots(const RayAt& raysA, LaneMask lanesA, const TMaxAt& tMaxA, const RayAt& raysB, LaneMask lanesB,
                     const TMaxAt& tMaxB, Leaf& leaf) const {
    using Float = typename WalkLanes<N>::Float;
    // An empty packet's test borrows the other's rays and lanes (a test needs
    // some); its bounds, all -1, let none of them in.
    const BoxTest<N> testA(lanesA ? raysA : raysB, lanesA ? lanesA : lanesB, reachTest()),
        testB(lanesB ? raysB : raysA, lanesB ? lanesB : lanesA, reachTest());
    // The bounds as the walk's: found hits only lower them, so they hold for every slot.
    const auto boundsOf = [](LaneMask lanes, const TMaxAt& tMaxAt) {
        Float bound = Float{} - 1;
        for (; lanes != 0; lanes &= lanes - 1) bound[std::countr_zero(lanes)] = boxSearchBound(tMaxAt(std::countr_zero(lanes)));
        return bound;
    };
    const Float boundA = boundsOf(lanesA, tMaxA), boundB = boundsOf(lanesB, tMaxB);
    // Neighbouring slots met by the same lanes go to `leaf` as one run.
    std::uint32_t first = 0, count = 0;
    LaneMask inA = 0, inB = 0;
    for (const BvhNode& node : slotBoxes_)
        for (int c = 0; c < BvhNode::kWidth && node.count[c] != 0; ++c) {
            const LaneMask a = testA.lanesEntering(node, c, boundA), b = testB.lanesEntering(node, c, boundB);
            if (count > 0 && (a != inA || b != inB)) {
                if ((inA | inB) != 0) leaf(first, count, inA, inB);
                count = 0;
            }
            if (count == 0) first = node.child[c], inA = a, inB = b;
            ++count;
        }
    if (count > 0 && (inA | inB) != 0) leaf(first, count, inA, inB);
}

template <int N, typename RayAt, typename TMaxAt, typename Leaf, typename Prefetch>
void Bvh::traversePair(const RayAt& raysA, LaneMask lanesA, const TMaxAt& tMaxA, const RayAt& raysB,
                       LaneMask lanesB, const TMaxAt& tMaxB, Leaf&& leaf, Prefetch&& prefetchLeaf) const {
    if (nodes_.empty() || (lanesA | lanesB) == 0) return;
    // A lone primitive's own test culls as well as its box would.
    if (oneLeaf_ && nodes_[0].count[0] == 1) {
        leaf(nodes_[0].child[0], 1, lanesA, lanesB);
        return;
    }
    if (oneLeaf_) {
        visitSlots<N>(raysA, lanesA, tMaxA, raysB, lanesB, tMaxB, leaf);
        return;
    }
    auto leafA = [&](std::uint32_t first, std::uint32_t count, LaneMask active) { leaf(first, count, active, 0u); };
    auto leafB = [&](std::uint32_t first, std::uint32_t count, LaneMask active) { leaf(first, count, 0u, active); };
    if (lanesA == 0 || lanesB == 0) {
        traverse<N>(raysA, lanesA, tMaxA, leafA, prefetchLeaf);
        traverse<N>(raysB, lanesB, tMaxB, leafB, prefetchLeaf);
        return;
    }
    const BoxTest<N> testA(raysA, lanesA, reachTest()), testB(raysB, lanesB, reachTest());
    // A packet on the general path (rare) walks alone, the other after it.
    if (testA.general || testB.general) {
        walkAlone<N>(testA, tMaxA, leafA, prefetchLeaf);
        walkAlone<N>(testB, tMaxB, leafB, prefetchLeaf);
        return;
    }
    using Fetch = std::remove_reference_t<Prefetch>;
    withSides(testA, [&]<bool SidesA>() {
        withSides(testB, [&]<bool SidesB>() {
            PacketWalk<N, SidesA, false, TMaxAt, decltype(leafA), Fetch> a(nodes_, testA, tMaxA, leafA, prefetchLeaf);
            PacketWalk<N, SidesB, false, TMaxAt, decltype(leafB), Fetch> b(nodes_, testB, tMaxB, leafB, prefetchLeaf);
            bool aOn = true, bOn = true;
            while (aOn && bOn) {
                aOn = a.step();
                bOn = b.step();
            }
            while (aOn) aOn = a.step();
            while (bOn) bOn = b.step();
        });
    });
}

template <typename MayHold, typename Leaf>
void Bvh::visitMeeting(const MayHold& mayHold, Leaf&& leaf) const {
    if (nodes_.empty()) return;
    if (oneLeaf_) {
        leaf(nodes_[0].child[0], nodes_[0].count[0]);
        return;
    }
    // Boxes clamped to float's range bound nothing: each is then met.
    const auto met = [&](std::uint32_t n, int c) {
        return exceedsFloat_ || mayHold(std::size_t(n) * BvhNode::kWidth + c, nodes_[n].childBox(c));
    };
    std::uint32_t stack[kStackSize];
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
        const std::uint32_t n = stack[--top];
        const BvhNode& node = nodes_[n];
        for (int c = 0; c < BvhNode::kWidth; ++c) {
            if (!(node.bounds[0][0][c] <= node.bounds[1][0][c]) || !met(n, c)) continue;  // empty, or out
            if (node.count[c] == 0)
                stack[top++] = node.child[c];
            else
                leaf(node.child[c], node.count[c]);
        }
    }
}

}  // namespace raycast
