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

struct PacketBoxTest;

// Four floats in one SIMD register, by the GCC/Clang vector extension (not an
// intrinsics header): the compiler emits SSE, NEON or plain scalar code alike.
using Float4 = float __attribute__((vector_size(16)));
using Mask4 = std::int32_t __attribute__((vector_size(16)));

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
};

// One axis of a ray's set-up for slab tests in float (RayBoxTest below), for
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
        const R magnitude = magnitudeOf(toReal(inverse));
        const Flag inverseInRange = (magnitude >= kLow) & (magnitude <= kHigh);
        const Flag originInRange = magnitudeOf(toReal(toFloat(origin))) <= kHigh;
        outOfRange = ((!flat) & (!inverseInRange)) | (!originInRange);
    }
};

// The ray prepared for slab tests in float (after pbrt-v4's robust ray/box
// test, section 6.8.2): every distance carries at most three roundings (the
// difference, the product, the float inverse), so far distances are enlarged
// by 1 + 2 gamma(3) and the search bound likewise; the Real origin is bracketed
// by two floats, the near distance taken from one and the far from the other.
// A zero direction component has no slab distances: along it the ray is inside
// the slab for all t or for none, which a containment test of the bracketed
// origin decides (a huge finite inverse would not do: the origin may lie a
// denormal away from a face, and huge times tiny is tiny).
struct RayBoxTest {
    Float4 inv[3];
    Float4 nearOrigin[3], farOrigin[3];
    bool negative[3];  // per axis: the ray enters through the box's hi face
    int nearSide[3];   // per axis: the BvhNode::bounds side the ray enters by (1 when negative)
    bool flat[3];      // per axis: the direction component is zero
    bool anyFlat;
    // The ray's inverse or origin is beyond float's normal range (a Transform
    // by 1e40 or 1e-50, say): no float test is then conservative, so every box
    // counts as met and only the exact triangle tests decide.
    bool outOfRange = false;
    double largestInverse = 0, largestOrigin = 0;  // for the overflow check of Bvh::traverse

    explicit RayBoxTest(const Ray& ray) {
        for (int a = 0; a < 3; ++a) {
            const Real d = ray.direction[a];
            const SlabAxis<Real> axis(ray.origin[a], d);
            negative[a] = d < 0;  // -0 is flat, not negative
            nearSide[a] = negative[a] ? 1 : 0;
            flat[a] = axis.flat;
            nearOrigin[a] = Float4{} + (negative[a] ? axis.below : axis.above);
            farOrigin[a] = Float4{} + (negative[a] ? axis.above : axis.below);
            inv[a] = Float4{} + axis.inverse;
            anyFlat = a == 0 ? flat[0] : anyFlat || flat[a];
            largestInverse = std::max(largestInverse, double(std::abs(axis.inverse)));
            largestOrigin = std::max(largestOrigin, std::abs(double(ray.origin[a])));
            outOfRange = outOfRange || axis.outOfRange;
        }
    }

    // The bound to compare entry distances with: tMax enlarged for rounding,
    // finite so that an entry distance of +infinity never passes.
    static float searchBound(Real tMax) {
        constexpr float grow = 1 + 2 * gammaFloat(3);
        const float t = nextFloatUp(static_cast<float>(std::min<Real>(tMax, std::numeric_limits<float>::max() / 4)));
        // (Beyond max / 4 the clamp is harmless: traverse() has checked that no
        // box distance gets near it.)
        return t * grow;
    }

    // Entry distances into the four child boxes; +infinity for a miss.
    // `General` rays (flat or out of range, rare) take the slower, careful path.
    template <bool General>
    Float4 enter(const BvhNode& node, float bound) const {
        constexpr float grow = 1 + 2 * gammaFloat(3);
        if (General && outOfRange) {
            // Met at distance 0, except the empty lanes (lo > hi) of a node.
            const Float4 zero{}, infinity = zero + std::numeric_limits<float>::infinity();
            return node.bounds[0][0] <= node.bounds[1][0] ? zero : infinity;
        }
        const int n0 = nearSide[0], n1 = nearSide[1], n2 = nearSide[2];
        Float4 nx = (node.bounds[n0][0] - nearOrigin[0]) * inv[0];
        Float4 ny = (node.bounds[n1][1] - nearOrigin[1]) * inv[1];
        Float4 nz = (node.bounds[n2][2] - nearOrigin[2]) * inv[2];
        Float4 fx = (node.bounds[1 - n0][0] - farOrigin[0]) * inv[0];
        Float4 fy = (node.bounds[1 - n1][1] - farOrigin[1]) * inv[1];
        Float4 fz = (node.bounds[1 - n2][2] - farOrigin[2]) * inv[2];
        const Float4 zero{}, limit = zero + bound;
        const Float4 infinity = zero + std::numeric_limits<float>::infinity();
        if (General && anyFlat) {
            Float4* nears[3] = {&nx, &ny, &nz};
            Float4* fars[3] = {&fx, &fy, &fz};
            for (int a = 0; a < 3; ++a) {
                if (!flat[a]) continue;
                // nearOrigin and farOrigin bracket the origin (above, below).
                const Mask4 inside = (node.bounds[0][a] <= nearOrigin[a]) & (node.bounds[1][a] >= farOrigin[a]);
                *nears[a] = inside ? -infinity : infinity;
                *fars[a] = inside ? infinity : -infinity;
            }
        }
        const Float4 enterT = max(max(nx, ny), max(nz, zero));
        const Float4 exitT = min(min(fx, fy), min(fz, limit)) * grow;
        return enterT <= exitT ? enterT : infinity;
    }

private:
    static Float4 max(Float4 a, Float4 b) { return a > b ? a : b; }
    static Float4 min(Float4 a, Float4 b) { return a < b ? a : b; }
};

// A bounding volume hierarchy over primitives given by their boxes, built with
// the binned surface area heuristic (Wald, "On fast Construction of SAH-based
// Bounding Volume Hierarchies", 2007). The layout depends only on the boxes,
// never on the thread count.
class Bvh {
public:
    static constexpr int kMaxDepth = 96;  // the build falls back to median splits long before
    // Each level of the wide tree leaves at most three siblings waiting.
    static constexpr int kStackSize = 3 * kMaxDepth + 4;

    Bvh() = default;
    // `boundsOf(i)` is the box of primitive i < count; `threads` only sets how
    // many cores build, not the result.
    Bvh(std::size_t count, const std::function<Bounds3(std::size_t)>& boundsOf, int threads);

    const LargeVector<BvhNode>& nodes() const { return nodes_; }
    // Slot -> primitive index: leaves cover runs of slots.
    const LargeVector<std::uint32_t>& order() const { return order_; }
    // The box around everything, as the tree stores it (rounded outward);
    // empty when some primitive lies beyond float's range, where the stored
    // boxes are clamped and bound nothing.
    Bounds3 bounds() const;

    // Visits, nearest first along the ray, every leaf whose box the ray meets
    // at some t <= tMax (inclusive: equal-t hits still compete); `tMax` may
    // shrink as `leaf(firstSlot, count)` finds hits.
    template <typename Leaf>
    void traverse(const Ray& ray, const Real& tMax, Leaf&& leaf) const {
        if (nodes_.empty()) return;
        const RayBoxTest test = prepare(ray);
        if (test.anyFlat || test.outOfRange)
            walk<true>(test, tMax, leaf);
        else
            walk<false>(test, tMax, leaf);
    }

    // The same for the rays of a packet, defined in bvh_packet.h: visits each
    // leaf once, with the lanes whose rays meet its box at t <= tMax[k];
    // `leaf(firstSlot, count, lanes)` may lower tMax[k] of those lanes.
    // `prefetchLeaf(firstSlot, count)` hears of a leaf as soon as some lane
    // meets its box, so that its primitives can be on their way.
    template <typename Leaf, typename Prefetch>
    void traversePacket(const RayPacket& packet, LaneMask lanes, const Real* tMax, Leaf&& leaf,
                        Prefetch&& prefetchLeaf) const;
    // Two packets' walks at once, a step of one and then of the other: each
    // packet's arithmetic fills the time the other waits for memory or for
    // its own long chains of dependent operations. Each leaf call is that of
    // traversePacket for its own packet.
    template <typename LeafA, typename LeafB, typename Prefetch>
    void traversePacketPair(const RayPacket& packetA, LaneMask lanesA, const Real* tMaxA, LeafA&& leafA,
                            const RayPacket& packetB, LaneMask lanesB, const Real* tMaxB, LeafB&& leafB,
                            Prefetch&& prefetchLeaf) const;

private:
    // The ray's box test against this tree: out of range also where this
    // tree's distances of up to (reach + |origin|) / |direction| would not
    // stay far inside float's range (a far box would seem out of reach).
    RayBoxTest prepare(const Ray& ray) const {
        RayBoxTest test(ray);
        if (beyondReach(test.largestOrigin, test.largestInverse)) test.outOfRange = true;
        return test;
    }
    // Traces alone, here and now, the rays of `lanes` that the packet's box
    // test cannot take.
    template <typename Leaf>
    void traceUnusable(const PacketBoxTest& test, const RayPacket& packet, LaneMask lanes, const Real* tMax,
                       Leaf& leaf) const;
    // PacketBoxTest's check of a ray against this tree's reach.
    auto reachTest() const {
        return [this](double largestOrigin, double largestInverse) { return beyondReach(largestOrigin, largestInverse); };
    }
    bool beyondReach(double largestOrigin, double largestInverse) const {
        constexpr double kLargestDistance = std::numeric_limits<float>::max() / 16.0;
        return exceedsFloat_ || (reach_ + largestOrigin) * largestInverse > kLargestDistance;
    }

    template <bool General, typename Leaf>
    void walk(const RayBoxTest& test, const Real& tMax, Leaf& leaf) const {
        struct Pending {
            std::uint32_t index, count;  // a node (count 0) or a leaf's slots
            float tNear;
        };
        Pending stack[kStackSize];
        int top = 0;
        Pending current{0, 0, 0.0f};
        float bound = RayBoxTest::searchBound(tMax);
        for (;;) {
            if (current.count > 0) {
                const Real before = tMax;
                leaf(current.index, current.count);
                if (tMax != before) bound = RayBoxTest::searchBound(tMax);
            } else {
                const BvhNode& node = nodes_[current.index];
                const Float4 tNear = test.template enter<General>(node, bound);
                const Mask4 met = tNear <= (Float4{} + bound);
                const unsigned bits = laneBitsOf(met);
                if (bits != 0 && (bits & (bits - 1)) == 0) {
                    // One child met, the usual case deep in the tree: go straight on.
                    const int k = std::countr_zero(bits);
                    current = {node.child[k], node.count[k], tNear[k]};
                    continue;
                }
                // Several: push them farthest first, so that the nearest pops next.
                const int base = top;
                for (unsigned rest = bits; rest != 0; rest &= rest - 1) {
                    const int k = std::countr_zero(rest);
                    const Pending p{node.child[k], node.count[k], tNear[k]};
                    int at = top++;
                    while (at > base && stack[at - 1].tNear < p.tNear) {
                        stack[at] = stack[at - 1];
                        --at;
                    }
                    stack[at] = p;
                }
            }
            // Pop, skipping what a hit found since the push has put out of reach.
            do {
                if (top == 0) return;
                current = stack[--top];
            } while (current.tNear > bound);
        }
    }

    LargeVector<BvhNode> nodes_;
    LargeVector<std::uint32_t> order_;
    // Some primitive reaches beyond float's range (|coordinate| > 3.4e38): its
    // box is clamped to the largest floats, which no longer bound it, so every
    // box counts as met and only the exact tests decide.
    bool exceedsFloat_ = false;
    double reach_ = 0;  // the largest |coordinate| of any box
};

}  // namespace raycast
