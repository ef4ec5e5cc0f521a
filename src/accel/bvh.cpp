#include "raycast/accel/bvh.h"

#include <algorithm>
#include <array>
#include <bit>
#include <memory>
#include <span>

#include "raycast/core/memory.h"
#include "raycast/core/threads.h"
#include "accel/bvh_build.h"
#include "accel/morton_build.h"

namespace raycast {

namespace {

using namespace bvh_build;

constexpr int kBins = 16;
// Below this depth the SAH decides; deeper ranges are halved at the median,
// which bounds the depth by kMedianDepth + log2(count) < Bvh::kMaxDepth.
constexpr int kMedianDepth = 48;

// A run of PrimRefs with the box around them and the box around their
// centroids: a parent's split yields both for its children, so no level of
// the build needs a pass of its own to find them.
struct Range {
    std::uint32_t begin = 0, end = 0;
    Box bounds, centroids;
    std::uint32_t size() const { return end - begin; }
};

class Builder {
public:
    // Subtrees are handed to new threads down to `spawnDepth` only.
    Builder(std::span<PrimRef> prims, int spawnDepth) : prims_(prims), spawnDepth_(spawnDepth) {}

    // Fills nodes[slot] with the subtree over `range`, appending its
    // descendants to `nodes` in depth-first order.
    void build(LargeVector<BinaryNode>& nodes, std::uint32_t slot, const Range& range, int depth) {
        BinaryNode& node = nodes[slot];
        for (int a = 0; a < 3; ++a) {
            node.lo[a] = range.bounds.lo[a];
            node.hi[a] = range.bounds.hi[a];
        }
        Range first, second;
        if (range.size() <= kSmallLeaf || !split(range, depth, first, second)) {
            node.first = range.begin;
            node.count = range.size();
            return;
        }
        const auto children = static_cast<std::uint32_t>(nodes.size());
        node.first = children;
        node.count = 0;
        nodes.resize(nodes.size() + 2);  // `node` is not used past this point
        if (depth < spawnDepth_ && first.size() >= kParallelMin && second.size() >= kParallelMin) {
            buildSiblingsAtOnce(
                nodes, children, second.size(), [&](auto& own) { build(own, children, first, depth + 1); },
                [&](auto& own) { build(own, 0, second, depth + 1); });
        } else {
            build(nodes, children, first, depth + 1);
            build(nodes, children + 1, second, depth + 1);
        }
    }

private:
    Range measure(std::uint32_t begin, std::uint32_t end) const {
        Range r{begin, end, {}, {}};
        for (std::uint32_t i = begin; i < end; ++i) {
            r.bounds.extend(prims_[i].lo, prims_[i].hi);
            r.centroids.extend(prims_[i].centroid());
        }
        return r;
    }

    // kBins equal slices of a range's centroid box along one axis.
    struct Binning {
        int axis;
        float origin, scale;
        int binOf(Float4 centroid) const {
            const int b = static_cast<int>((centroid[axis] - origin) * scale);
            return std::clamp(b, 0, kBins - 1);
        }
    };
    struct Bins {
        std::array<Box, kBins> bounds;
        std::array<std::uint32_t, kBins> counts{};
    };
    // The cheapest split by the SAH: before bin `bin` (-1: none), its cost
    // (A(left) N(left) + A(right) N(right)) and the two sides' boxes.
    struct Choice {
        int bin = -1;
        float cost = INFINITY;
        Box left, right;
    };

    // Splits `range` into two (reordering its PrimRefs), or returns false for a leaf.
    bool split(const Range& range, int depth, Range& first, Range& second) {
        const std::uint32_t count = range.size();
        const Box& centroids = range.centroids;
        const Float4 extents = centroids.hi - centroids.lo;
        int axis = 0;
        for (int a = 1; a < 3; ++a)
            if (extents[a] > extents[axis]) axis = a;
        const float extent = extents[axis];
        if (!(extent > 0)) {
            if (count <= kMaxLeaf) return false;
            return medianSplit(range, axis, first, second);
        }
        if (depth >= kMedianDepth) return medianSplit(range, axis, first, second);
        const Binning binning{axis, centroids.lo[axis], kBins / extent};
        // A denormal extent makes the scale infinite (and 0 * infinity a NaN
        // bin), an infinite one (centroids near both ends of float) makes it 0:
        // such ranges are halved at the median instead.
        if (!(binning.scale > 0 && binning.scale < std::numeric_limits<float>::infinity()))
            return count <= kMaxLeaf ? false : medianSplit(range, axis, first, second);
        const Choice choice = cheapestSplit(fill(range, binning), count);
        // SAH with intersection cost 1 per triangle and kTraversalCost per box pair.
        const float leafCost = static_cast<float>(count);
        const float splitCost = kTraversalCost + choice.cost / range.bounds.area();
        if (count <= kMaxLeaf && (choice.bin < 0 || leafCost <= splitCost)) return false;
        if (choice.bin < 0) return medianSplit(range, axis, first, second);
        partition(range, binning, choice, first, second);
        return true;
    }

    // Two sets of bins, for even and odd PrimRefs, merged after: neighbours
    // in a mesh mostly fall into the same bin, and one set would make each
    // box update wait for the previous one's store (as Embree's binner does).
    Bins fill(const Range& range, const Binning& binning) const {
        Bins even, odd;
        std::uint32_t i = range.begin;
        for (; i + 1 < range.end; i += 2) {
            const PrimRef& p = prims_[i];
            const PrimRef& q = prims_[i + 1];
            const int b = binning.binOf(p.centroid()), c = binning.binOf(q.centroid());
            even.bounds[b].extend(p.lo, p.hi);
            ++even.counts[b];
            odd.bounds[c].extend(q.lo, q.hi);
            ++odd.counts[c];
        }
        if (i < range.end) {
            const PrimRef& p = prims_[i];
            const int b = binning.binOf(p.centroid());
            even.bounds[b].extend(p.lo, p.hi);
            ++even.counts[b];
        }
        for (int b = 0; b < kBins; ++b) {
            even.bounds[b].extend(odd.bounds[b]);
            even.counts[b] += odd.counts[b];
        }
        return even;
    }

    // Sweeps the bins from the left (boxes and costs of every prefix), then
    // from the right, keeping the cheapest split that leaves both sides some.
    static Choice cheapestSplit(const Bins& bins, std::uint32_t count) {
        std::array<Box, kBins - 1> leftBoxes;
        std::array<float, kBins - 1> leftCost{};
        Box left;
        std::uint32_t leftCount = 0;
        for (int k = 0; k < kBins - 1; ++k) {
            left.extend(bins.bounds[k]);
            leftCount += bins.counts[k];
            leftBoxes[k] = left;
            leftCost[k] = left.area() * leftCount;
        }
        Choice best;
        Box right;
        std::uint32_t rightCount = 0;
        for (int k = kBins - 1; k > 0; --k) {
            right.extend(bins.bounds[k]);
            rightCount += bins.counts[k];
            const float cost = leftCost[k - 1] + right.area() * rightCount;
            if (rightCount > 0 && rightCount < count && cost < best.cost) {
                best.cost = cost;
                best.bin = k;
                best.right = right;
            }
        }
        if (best.bin > 0) best.left = leftBoxes[best.bin - 1];
        return best;
    }

    // Partitions in place, gathering each side's centroid box on the way;
    // the bins are computed again rather than stored (a write to every
    // PrimRef would cost more than the arithmetic). Without branches
    // (Lomuto's scheme, every PrimRef swapped, the boundary advanced by
    // the side): which side a PrimRef goes to is a coin toss near the
    // root, and mispredicted branches cost more than the extra stores.
    // The two sides hold the same PrimRefs as any partition would, so
    // the tree does not depend on the scheme.
    void partition(const Range& range, const Binning& binning, const Choice& choice, Range& first,
                   Range& second) {
        const Float4 none = Float4{} + INFINITY;
        Float4 leftLo = none, leftHi = -none, rightLo = none, rightHi = -none;
        std::uint32_t i = range.begin;
        for (std::uint32_t k = range.begin; k < range.end; ++k) {
            const PrimRef p = prims_[k];
            const Float4 c = p.centroid();
            const bool left = binning.binOf(c) < choice.bin;
            prims_[k] = prims_[i];
            prims_[i] = p;
            i += left;
            const Mask4 toLeft = Mask4{} - static_cast<std::int32_t>(left);
            leftLo = min4(leftLo, toLeft ? c : none);
            leftHi = max4(leftHi, toLeft ? c : -none);
            rightLo = min4(rightLo, toLeft ? none : c);
            rightHi = max4(rightHi, toLeft ? -none : c);
        }
        Box leftCentroids, rightCentroids;
        leftCentroids.extend(leftLo, leftHi);
        rightCentroids.extend(rightLo, rightHi);
        first = {range.begin, i, choice.left, leftCentroids};
        second = {i, range.end, choice.right, rightCentroids};
    }

    bool medianSplit(const Range& range, int axis, Range& first, Range& second) {
        const std::uint32_t mid = range.begin + range.size() / 2;
        // Ties in the centroid fall back to the primitive index: a total order,
        // so the split does not depend on the standard library's algorithm.
        std::nth_element(prims_.begin() + range.begin, prims_.begin() + mid, prims_.begin() + range.end,
                         [&](const PrimRef& a, const PrimRef& b) {
                             const float ca = a.centroid()[axis], cb = b.centroid()[axis];
                             return ca < cb || (ca == cb && a.index() < b.index());
                         });
        first = measure(range.begin, mid);
        second = measure(mid, range.end);
        return true;
    }

    std::span<PrimRef> prims_;
    int spawnDepth_;
};

float area(const BinaryNode& n) { return surfaceArea(n.hi[0] - n.lo[0], n.hi[1] - n.lo[1], n.hi[2] - n.lo[2]); }

// Makes the wide node for binary node `b` (an inner one) and, depth first,
// those below it: the children of `b` are opened, largest box first, until
// four grandchildren or leaves stand in their place (as in Embree's BVH4).
std::uint32_t collapse(const LargeVector<BinaryNode>& binary, std::uint32_t b, LargeVector<BvhNode>& wide) {
    std::uint32_t members[BvhNode::kWidth] = {binary[b].first, binary[b].first + 1};
    int count = 2;
    while (count < BvhNode::kWidth) {
        int widest = -1;
        for (int k = 0; k < count; ++k)
            if (binary[members[k]].count == 0 && (widest < 0 || area(binary[members[k]]) > area(binary[members[widest]])))
                widest = k;
        if (widest < 0) break;
        const std::uint32_t opened = members[widest];
        for (int k = count; k > widest + 1; --k) members[k] = members[k - 1];
        members[widest] = binary[opened].first;
        members[widest + 1] = binary[opened].first + 1;
        ++count;
    }
    const auto index = static_cast<std::uint32_t>(wide.size());
    wide.emplace_back();
    for (int k = 0; k < BvhNode::kWidth; ++k) {
        for (int a = 0; a < 3; ++a) {
            wide[index].bounds[0][a][k] = k < count ? binary[members[k]].lo[a] : std::numeric_limits<float>::infinity();
            wide[index].bounds[1][a][k] = k < count ? binary[members[k]].hi[a] : -std::numeric_limits<float>::infinity();
        }
        wide[index].child[k] = 0;
        wide[index].count[k] = 0;
    }
    for (int k = 0; k < count; ++k) {
        const BinaryNode& member = binary[members[k]];
        if (member.count > 0) {
            wide[index].child[k] = member.first;
            wide[index].count[k] = member.count;
        } else {
            const std::uint32_t child = collapse(binary, members[k], wide);
            wide[index].child[k] = child;
        }
    }
    return index;
}

}  // namespace

Bounds3 Bvh::bounds() const {
    Bounds3 b;
    if (nodes_.empty() || exceedsFloat_) return b;
    const BvhNode& root = nodes_[0];
    for (int k = 0; k < BvhNode::kWidth; ++k) {
        if (!(root.bounds[0][0][k] <= root.bounds[1][0][k])) continue;  // an empty lane
        b.extend(Vec3{root.bounds[0][0][k], root.bounds[0][1][k], root.bounds[0][2][k]});
        b.extend(Vec3{root.bounds[1][0][k], root.bounds[1][1][k], root.bounds[1][2][k]});
    }
    return b;
}

namespace {

// The root's range over all PrimRefs, and what Bvh keeps of their extremes.
struct RootRange {
    Range whole;
    bool exceedsFloat = false;
    double reach = 0;
};

// The PrimRef of primitive i: its box rounded outward to float, clamped to
// float's range (keeping the build's arithmetic finite: centroids, areas,
// bins), its index in the spare lane. Sets `exceedsFloat` when it clamped.
PrimRef primRefOf(std::size_t i, const Bounds3& b, bool& exceedsFloat) {
    constexpr float kMax = std::numeric_limits<float>::max();
    Float4 lo{floatBelow(b.lo.x), floatBelow(b.lo.y), floatBelow(b.lo.z), 0};
    Float4 hi{floatAbove(b.hi.x), floatAbove(b.hi.y), floatAbove(b.hi.z), 0};
    for (int a = 0; a < 3; ++a)
        if (!(lo[a] >= -kMax && hi[a] <= kMax)) {
            exceedsFloat = true;
            lo[a] = std::clamp(lo[a], -kMax, kMax);  // NaN cannot arise: b is finite
            hi[a] = std::clamp(hi[a], -kMax, kMax);
        }
    lo[3] = std::bit_cast<float>(static_cast<std::uint32_t>(i));
    return {lo, hi};
}

// Writes every PrimRef, in chunks on all threads (so their pages fault in on
// all cores), and gathers the root's two boxes on the way.
RootRange makePrimRefs(std::span<PrimRef> prims, const std::function<Bounds3(std::size_t)>& boundsOf, int threads) {
    const std::size_t count = prims.size();
    const Chunks chunks(count, threads, kParallelMin);
    std::vector<RootRange> results(chunks.chunks);
    runOnThreads(chunks.chunks, [&](int c) {
        RootRange& out = results[c];
        for (std::size_t i = chunks.begin(c), end = chunks.end(c); i < end; ++i) {
            prims[i] = primRefOf(i, boundsOf(i), out.exceedsFloat);
            out.whole.bounds.extend(prims[i].lo, prims[i].hi);
            out.whole.centroids.extend(prims[i].centroid());
        }
        for (int a = 0; a < 3; ++a)
            out.reach = std::max(
                {out.reach, std::abs(double(out.whole.bounds.lo[a])), std::abs(double(out.whole.bounds.hi[a]))});
    });
    RootRange root{{0, static_cast<std::uint32_t>(count), {}, {}}};
    for (const RootRange& c : results) {
        root.whole.bounds.extend(c.whole.bounds);
        root.whole.centroids.extend(c.whole.centroids);
        root.exceedsFloat = root.exceedsFloat || c.exceedsFloat;
        root.reach = std::max(root.reach, c.reach);
    }
    return root;
}

// A tree that is a single leaf: a wide root with one child.
BvhNode singleLeafRoot(const BinaryNode& leaf) {
    BvhNode root{};
    for (int a = 0; a < 3; ++a)
        for (int k = 0; k < BvhNode::kWidth; ++k) {
            root.bounds[0][a][k] = k == 0 ? leaf.lo[a] : INFINITY;
            root.bounds[1][a][k] = k == 0 ? leaf.hi[a] : -INFINITY;
        }
    root.child[0] = leaf.first;
    root.count[0] = leaf.count;
    return root;
}

// The boxes of a one-leaf tree's slots (prims in slot order), each slot a
// child of its own, four to a node.
std::vector<BvhNode> slotBoxesOf(const std::vector<PrimRef>& prims) {
    std::vector<BvhNode> nodes((prims.size() + BvhNode::kWidth - 1) / BvhNode::kWidth);
    for (BvhNode& node : nodes)
        for (int a = 0; a < 3; ++a) {
            node.bounds[0][a] = Float4{} + INFINITY;
            node.bounds[1][a] = Float4{} - INFINITY;
        }
    for (std::size_t slot = 0; slot < prims.size(); ++slot) {
        BvhNode& node = nodes[slot / BvhNode::kWidth];
        const std::size_t c = slot % BvhNode::kWidth;
        for (int a = 0; a < 3; ++a) {
            node.bounds[0][a][c] = prims[slot].lo[a];
            node.bounds[1][a][c] = prims[slot].hi[a];
        }
        node.child[c] = static_cast<std::uint32_t>(slot);
        node.count[c] = 1;
    }
    return nodes;
}

// What a build gives the wide tree: the binary tree and the slots' primitives.
struct Built {
    LargeVector<BinaryNode> binary;
    LargeArray<std::uint32_t> order;
};

Built buildBySah(std::span<PrimRef> prims, const Range& whole, int threads) {
    Built built;
    // A binary tree over n primitives has at most 2n - 1 nodes; capacity never
    // touched costs no memory.
    built.binary.reserve(2 * prims.size());
    built.binary.resize(1);
    Builder(prims, spawnDepthFor(threads)).build(built.binary, 0, whole, 0);
    built.order = LargeArray<std::uint32_t>(prims.size());
    for (std::size_t slot = 0; slot < prims.size(); ++slot) built.order[slot] = prims[slot].index();
    return built;
}

}  // namespace

Bvh::Bvh(std::size_t count, const std::function<Bounds3(std::size_t)>& boundsOf, int threads, BvhBuild build) {
    if (count == 0) return;
    LargeArray<PrimRef> primStorage(count);  // makePrimRefs writes every PrimRef first
    const std::span<PrimRef> prims = primStorage.span();
    const RootRange root = makePrimRefs(prims, boundsOf, threads);
    exceedsFloat_ = root.exceedsFloat;
    reach_ = root.reach;
    Built built;
    if (build == BvhBuild::kMorton) {
        MortonTree tree = buildMorton(prims, root.whole.centroids, threads);
        built = {std::move(tree.nodes), std::move(tree.order)};
    } else {
        built = buildBySah(prims, root.whole, threads);
    }
    order_ = std::move(built.order);
    const LargeVector<BinaryNode>& binary = built.binary;
    if (binary[0].count > 0) {
        nodes_.push_back(singleLeafRoot(binary[0]));
        oneLeaf_ = true;
        // The SAH build sorts the PrimRefs into slot order, the Morton build
        // leaves them in place.
        std::vector<PrimRef> slots;
        for (std::size_t slot = 0; slot < count; ++slot)
            slots.push_back(build == BvhBuild::kMorton ? prims[order_[slot]] : prims[slot]);
        slotBoxes_ = slotBoxesOf(slots);
        return;
    }
    nodes_.reserve(binary.size() / 3 + 1);
    collapse(binary, 0, nodes_);
}

}  // namespace raycast
