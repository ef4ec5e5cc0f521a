#pragma once
#include <cstdint>
#include <functional>
#include <vector>

#include "raycast/bounds.h"
#include "raycast/ray.h"
#include "raycast/robust.h"

namespace raycast {

// 32 bytes: a box in float rounded outward (conservative for Real rays), and
// either two adjacent children or a run of primitive slots.
struct BvhNode {
    float lo[3], hi[3];
    std::uint32_t first;  // interior: index of the first child (the second follows); leaf: first slot
    std::uint32_t count;  // primitives in a leaf; 0 for an interior node
};

// The slab test prepared once per ray (pbrt-v4's robust ray/box test: the far
// distances are enlarged by 1 + 2 gamma(3) so rounding never culls a box the
// ray touches). A zero direction component becomes the largest finite inverse,
// which keeps NaN (0 * inf) out of the test.
struct RayBoxTest {
    Vec3 origin;
    Real inv[3];
    bool negative[3];  // per axis: the ray enters through the box's hi face

    explicit RayBoxTest(const Ray& ray) : origin(ray.origin) {
        for (int a = 0; a < 3; ++a) {
            const Real d = ray.direction[a];
            inv[a] = d != 0 ? 1 / d : std::copysign(std::numeric_limits<Real>::max(), d);
            negative[a] = inv[a] < 0;
        }
    }

    // The entry distance when the ray meets the box within [0, tMax], else NaN,
    // so that `enter(...) <= tMax` is false for a miss even when tMax is infinite.
    Real enter(const BvhNode& node, Real tMax) const {
        constexpr Real grow = 1 + 2 * gamma(3);
        Real tNear = 0, tFar = tMax;
        for (int a = 0; a < 3; ++a) {
            Real t0 = (Real(node.lo[a]) - origin[a]) * inv[a];
            Real t1 = (Real(node.hi[a]) - origin[a]) * inv[a];
            if (negative[a]) std::swap(t0, t1);
            tNear = t0 > tNear ? t0 : tNear;
            t1 *= grow;
            tFar = t1 < tFar ? t1 : tFar;
        }
        return tNear <= tFar ? tNear : std::numeric_limits<Real>::quiet_NaN();
    }
};

// A bounding volume hierarchy over primitives given by their boxes, built with
// the binned surface area heuristic (Wald, "On fast Construction of SAH-based
// Bounding Volume Hierarchies", 2007). The layout depends only on the boxes,
// never on the thread count.
class Bvh {
public:
    static constexpr int kMaxDepth = 96;  // the build falls back to median splits long before

    Bvh() = default;
    // `boundsOf(i)` is the box of primitive i < count; `threads` only sets how
    // many cores build, not the result.
    Bvh(std::size_t count, const std::function<Bounds3(std::size_t)>& boundsOf, int threads);

    const std::vector<BvhNode>& nodes() const { return nodes_; }
    // Slot -> primitive index: leaves cover runs of slots.
    const std::vector<std::uint32_t>& order() const { return order_; }
    bool empty() const { return nodes_.empty(); }

    // Visits, nearest first along the ray, every leaf whose box the ray meets
    // at some t <= tMax (inclusive: equal-t hits still compete); `tMax` may
    // shrink as `leaf(firstSlot, count)` finds hits.
    template <typename Leaf>
    void traverse(const Ray& ray, const Real& tMax, Leaf&& leaf) const {
        if (nodes_.empty()) return;
        const RayBoxTest test(ray);
        struct Pending {
            std::uint32_t node;
            Real tNear;
        };
        Pending stack[kMaxDepth];
        int top = 0;
        Real tNear = test.enter(nodes_[0], tMax);
        std::uint32_t current = 0;
        for (;;) {
            if (tNear <= tMax) {
                const BvhNode& node = nodes_[current];
                if (node.count == 0) {
                    const std::uint32_t a = node.first, b = node.first + 1;
                    const Real ta = test.enter(nodes_[a], tMax), tb = test.enter(nodes_[b], tMax);
                    const bool hitA = ta <= tMax, hitB = tb <= tMax;
                    if (hitA && hitB) {
                        // Nearer child first; the other waits with its entry distance,
                        // so that a hit found meanwhile can discard it unvisited.
                        const bool aFirst = ta <= tb;
                        stack[top++] = {aFirst ? b : a, aFirst ? tb : ta};
                        current = aFirst ? a : b;
                        tNear = aFirst ? ta : tb;
                        continue;
                    }
                    if (hitA || hitB) {
                        current = hitA ? a : b;
                        tNear = hitA ? ta : tb;
                        continue;
                    }
                }
                leaf(node.first, node.count);
            }
            if (top == 0) return;
            --top;
            current = stack[top].node;
            tNear = stack[top].tNear;
        }
    }

private:
    std::vector<BvhNode> nodes_;
    std::vector<std::uint32_t> order_;
};

}  // namespace raycast
