#pragma once
// What the two builders of Bvh (bvh.cpp's binned SAH, morton_build.cpp's
// linear build) share: the primitives' boxes they start from, the binary tree
// they both emit (collapsed into four-wide BvhNodes after), and the leaf rule.
// Internal to the accel layer.
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>

#include "raycast/accel/bvh.h"
#include "raycast/core/memory.h"
#include "raycast/core/threads.h"

namespace raycast::bvh_build {

constexpr std::uint32_t kMaxLeaf = 8;
// What a split costs, in triangle tests: packets test each child box for all
// their rays, while a leaf's triangles are tested only for the ray or two that
// reach it. Against a cost of 1, 4 renders the largest meshes faster, builds
// faster and leaves a third of the nodes (docs/PERFORMANCE.md has the figures).
constexpr float kTraversalCost = 4;
// Ranges this small become leaves without an SAH evaluation: as a leaf they
// cost at most kTraversalCost, less than any split, so the SAH would make them
// leaves anyway, and the build is spared the sweep.
constexpr auto kSmallLeaf = static_cast<std::uint32_t>(kTraversalCost);
// Subtrees this large are worth a thread of their own.
constexpr std::uint32_t kParallelMin = 16384;

// [0, count) cut into as many runs as there are threads, but none shorter
// than `minimum` (one run at least): the runs of a loop written in chunks on
// all threads, the same for every pass over the same count.
struct Chunks {
    std::size_t count;
    int chunks;
    Chunks(std::size_t n, int threads, std::size_t minimum)
        : count(n), chunks(static_cast<int>(std::clamp<std::size_t>(n / minimum, 1, std::max(1, threads)))) {}
    std::size_t begin(int c) const { return count * c / chunks; }
    std::size_t end(int c) const { return count * (c + 1) / chunks; }
};

// The binary tree the build makes, before it is collapsed into wide nodes.
struct BinaryNode {
    float lo[3], hi[3];
    std::uint32_t first;  // inner: the first of two adjacent children; leaf: first slot
    std::uint32_t count;  // 0 for an inner node
};

// The x, y and z lanes, the fourth set to zero by bits, not arithmetic: read
// as a float, a PrimRef's index lane is mostly a denormal, and arithmetic on
// denormals is slow on many CPUs (it cost the build a third of its time).
inline Float4 xyz(Float4 v) { return reinterpret_cast<Float4>(reinterpret_cast<Mask4>(v) & Mask4{-1, -1, -1, 0}); }

// A primitive's box in float, already rounded outward, with the primitive's
// index in the unused fourth lane of `lo` (as Embree's PrimRef does): the
// build moves these 32 bytes, not indices into another array. The fourth lane
// of `hi` is zero.
struct PrimRef {
    Float4 lo, hi;
    std::uint32_t index() const { return std::bit_cast<std::uint32_t>(lo[3]); }
    // The centroid, halved before the sum so that boxes reaching the largest
    // floats do not overflow.
    // (The index lane is zeroed first: read as a float it is mostly a
    // denormal, which would make every centroid slow on some CPUs.)
    Float4 centroid() const { return xyz(lo) * 0.5f + hi * 0.5f; }
};

// The surface area of a box of extents dx, dy, dz: the SAH's cost measure.
inline float surfaceArea(float dx, float dy, float dz) { return 2 * (dx * dy + dy * dz + dz * dx); }

inline Float4 min4(Float4 a, Float4 b) { return a < b ? a : b; }
inline Float4 max4(Float4 a, Float4 b) { return a > b ? a : b; }

struct Box {
    Float4 lo = Float4{} + INFINITY;
    Float4 hi = Float4{} - INFINITY;

    void extend(Float4 plo, Float4 phi) {
        lo = min4(lo, plo);
        hi = max4(hi, phi);
    }
    void extend(const Box& b) { extend(b.lo, b.hi); }
    void extend(Float4 point) { extend(point, point); }
    float area() const {
        if (lo[0] > hi[0]) return 0;
        const Float4 d = xyz(hi) - xyz(lo);
        return surfaceArea(d[0], d[1], d[2]);
    }
};

// Builds two sibling subtrees at once: `buildFirst(nodes)` fills
// nodes[children] and appends its descendants, while `buildSecond(own)`
// fills own[0] of a vector of its own (reserved for a subtree over
// `secondSize` primitives), which is then relocated after the first's nodes:
// the same layout as building the two one after the other gives.
template <typename First, typename Second>
void buildSiblingsAtOnce(LargeVector<BinaryNode>& nodes, std::uint32_t children, std::size_t secondSize,
                         const First& buildFirst, const Second& buildSecond) {
    LargeVector<BinaryNode> secondNodes;
    secondNodes.reserve(2 * secondSize);
    secondNodes.resize(1);
    // Each half may split again on threads of its own: placed anywhere.
    runOnThreads(
        2,
        [&](int half) {
            if (half == 0) {
                buildFirst(nodes);
            } else {
                buildSecond(secondNodes);
            }
        },
        Spread::kAnywhere);
    const auto base = static_cast<std::uint32_t>(nodes.size());
    for (BinaryNode& n : secondNodes)
        if (n.count == 0) n.first = n.first - 1 + base;
    nodes[children + 1] = secondNodes[0];
    nodes.insert(nodes.end(), secondNodes.begin() + 1, secondNodes.end());
}

// How deep a build hands subtrees to new threads: a few subtrees per
// thread, so that uneven splits still keep every core busy.
inline int spawnDepthFor(int threads) {
    int depth = 0;
    while ((1 << depth) < threads) ++depth;
    return threads > 1 ? depth + 2 : depth;
}

}  // namespace raycast::bvh_build
