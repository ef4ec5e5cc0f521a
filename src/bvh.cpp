#include "raycast/bvh.h"

#include <algorithm>
#include <array>
#include <bit>
#include <memory>
#include <span>

#include "raycast/memory.h"
#include "raycast/threads.h"

namespace raycast {

namespace {

constexpr int kBins = 16;
constexpr std::uint32_t kMaxLeaf = 8;
// What a split costs, in triangle tests: packets test each child box for all
// their rays, while a leaf's triangles are tested only for the ray or two that
// reach it. Measured (2 threads, 1920x1080): against a cost of 1, 4 renders
// synth4m 8-9% faster (bunny to synth1m unchanged), builds 25-45% faster and
// leaves 3.3 times fewer nodes (peak RSS at 4M triangles 502 -> 318 MiB).
constexpr float kTraversalCost = 4;
// Ranges this small become leaves without an SAH evaluation: as a leaf they
// cost at most kTraversalCost, less than any split, so the SAH would make them
// leaves anyway, and the build is spared the sweep.
constexpr auto kSmallLeaf = static_cast<std::uint32_t>(kTraversalCost);
// Below this depth the SAH decides; deeper ranges are halved at the median,
// which bounds the depth by kMedianDepth + log2(count) < Bvh::kMaxDepth.
constexpr int kMedianDepth = 48;
// Subtrees this large are worth a thread of their own.
constexpr std::uint32_t kParallelMin = 16384;

// The binary tree the build makes, before it is collapsed into wide nodes.
struct BinaryNode {
    float lo[3], hi[3];
    std::uint32_t first;  // inner: the first of two adjacent children; leaf: first slot
    std::uint32_t count;  // 0 for an inner node
};

// The x, y and z lanes, the fourth set to zero by bits, not arithmetic: read
// as a float, a PrimRef's index lane is mostly a denormal, and arithmetic on
// denormals is slow on many CPUs (it cost the build a third of its time).
Float4 xyz(Float4 v) { return reinterpret_cast<Float4>(reinterpret_cast<Mask4>(v) & Mask4{-1, -1, -1, 0}); }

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

Float4 min4(Float4 a, Float4 b) { return a < b ? a : b; }
Float4 max4(Float4 a, Float4 b) { return a > b ? a : b; }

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
        return 2 * (d[0] * d[1] + d[1] * d[2] + d[2] * d[0]);
    }
};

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
            // The second child grows in a vector of its own and is relocated
            // after the first: the same layout as the serial order gives.
            LargeVector<BinaryNode> secondNodes;
            secondNodes.reserve(2 * second.size());
            secondNodes.resize(1);
            runOnThreads(2, [&](int half) {
                if (half == 0) {
                    build(nodes, children, first, depth + 1);
                } else {
                    build(secondNodes, 0, second, depth + 1);
                }
            });
            const auto base = static_cast<std::uint32_t>(nodes.size());
            for (BinaryNode& n : secondNodes)
                if (n.count == 0) n.first = n.first - 1 + base;
            nodes[children + 1] = secondNodes[0];
            nodes.insert(nodes.end(), secondNodes.begin() + 1, secondNodes.end());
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

        const float origin = centroids.lo[axis];
        const float scale = kBins / extent;
        // A denormal extent makes the scale infinite (and 0 * infinity a NaN
        // bin), an infinite one (centroids near both ends of float) makes it 0:
        // such ranges are halved at the median instead.
        if (!(scale > 0 && scale < std::numeric_limits<float>::infinity()))
            return count <= kMaxLeaf ? false : medianSplit(range, axis, first, second);
        auto binOf = [&](Float4 centroid) {
            const int b = static_cast<int>((centroid[axis] - origin) * scale);
            return std::clamp(b, 0, kBins - 1);
        };
        // Two sets of bins, for even and odd PrimRefs, merged after: neighbours
        // in a mesh mostly fall into the same bin, and one set would make each
        // box update wait for the previous one's store (as Embree's binner does).
        std::array<Box, kBins> binBounds, oddBounds;
        std::array<std::uint32_t, kBins> binCounts{}, oddCounts{};
        std::uint32_t i = range.begin;
        for (; i + 1 < range.end; i += 2) {
            const PrimRef& p = prims_[i];
            const PrimRef& q = prims_[i + 1];
            const int b = binOf(p.centroid()), c = binOf(q.centroid());
            binBounds[b].extend(p.lo, p.hi);
            ++binCounts[b];
            oddBounds[c].extend(q.lo, q.hi);
            ++oddCounts[c];
        }
        if (i < range.end) {
            const PrimRef& p = prims_[i];
            const int b = binOf(p.centroid());
            binBounds[b].extend(p.lo, p.hi);
            ++binCounts[b];
        }
        for (int b = 0; b < kBins; ++b) {
            binBounds[b].extend(oddBounds[b]);
            binCounts[b] += oddCounts[b];
        }
        // Sweep: cost of splitting before bin k = A(left) N(left) + A(right) N(right).
        std::array<Box, kBins - 1> leftBoxes;
        std::array<float, kBins - 1> leftCost{};
        Box left;
        std::uint32_t leftCount = 0;
        for (int k = 0; k < kBins - 1; ++k) {
            left.extend(binBounds[k]);
            leftCount += binCounts[k];
            leftBoxes[k] = left;
            leftCost[k] = left.area() * leftCount;
        }
        Box right, bestRight;
        std::uint32_t rightCount = 0;
        float bestCost = INFINITY;
        int bestBin = -1;
        for (int k = kBins - 1; k > 0; --k) {
            right.extend(binBounds[k]);
            rightCount += binCounts[k];
            const float cost = leftCost[k - 1] + right.area() * rightCount;
            if (rightCount > 0 && rightCount < count && cost < bestCost) {
                bestCost = cost;
                bestBin = k;
                bestRight = right;
            }
        }
        // SAH with intersection cost 1 per triangle and kTraversalCost per box pair.
        const float leafCost = static_cast<float>(count);
        const float splitCost = kTraversalCost + bestCost / range.bounds.area();
        if (count <= kMaxLeaf && (bestBin < 0 || leafCost <= splitCost)) return false;
        if (bestBin < 0) return medianSplit(range, axis, first, second);

        // Partition in place, gathering each side's centroid box on the way;
        // the bins are computed again rather than stored (a write to every
        // PrimRef would cost more than the arithmetic). Without branches
        // (Lomuto's scheme, every PrimRef swapped, the boundary advanced by
        // the side): which side a PrimRef goes to is a coin toss near the
        // root, and mispredicted branches cost more than the extra stores.
        // The two sides hold the same PrimRefs as any partition would, so
        // the tree does not depend on the scheme.
        const Float4 none = Float4{} + INFINITY;
        Float4 leftLo = none, leftHi = -none, rightLo = none, rightHi = -none;
        i = range.begin;
        for (std::uint32_t k = range.begin; k < range.end; ++k) {
            const PrimRef p = prims_[k];
            const Float4 c = p.centroid();
            const bool left = binOf(c) < bestBin;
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
        first = {range.begin, i, leftBoxes[bestBin - 1], leftCentroids};
        second = {i, range.end, bestRight, rightCentroids};
        return true;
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

float area(const BinaryNode& n) {
    const float dx = n.hi[0] - n.lo[0], dy = n.hi[1] - n.lo[1], dz = n.hi[2] - n.lo[2];
    return 2 * (dx * dy + dy * dz + dz * dx);
}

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

Bvh::Bvh(std::size_t count, const std::function<Bounds3(std::size_t)>& boundsOf, int threads) {
    if (count == 0) return;
    // Not value-initialized: the threads below write every PrimRef first, and
    // so fault its pages in on all cores rather than in one memset.
    const auto freePrims = [count](PrimRef* block) { freeLarge(block, count * sizeof(PrimRef)); };
    const std::unique_ptr<PrimRef[], decltype(freePrims)> primStorage(
        static_cast<PrimRef*>(allocateLarge(count * sizeof(PrimRef))), freePrims);
    const std::span<PrimRef> prims(primStorage.get(), count);
    // The PrimRefs, and the root's two boxes, in chunks on all threads.
    struct Chunk {
        Box bounds, centroids;
        bool exceedsFloat = false;
        double reach = 0;
    };
    const int chunks = static_cast<int>(std::clamp<std::size_t>(count / kParallelMin, 1, std::max(1, threads)));
    std::vector<Chunk> results(chunks);
    auto fill = [&](int c) {
        Chunk& out = results[c];
        const std::size_t begin = count * c / chunks, end = count * (c + 1) / chunks;
        constexpr float kMax = std::numeric_limits<float>::max();
        for (std::size_t i = begin; i < end; ++i) {
            const Bounds3 b = boundsOf(i);
            Float4 lo{floatBelow(b.lo.x), floatBelow(b.lo.y), floatBelow(b.lo.z), 0};
            Float4 hi{floatAbove(b.hi.x), floatAbove(b.hi.y), floatAbove(b.hi.z), 0};
            // Keep the build's arithmetic finite (centroids, areas, bins).
            for (int a = 0; a < 3; ++a)
                if (!(lo[a] >= -kMax && hi[a] <= kMax)) {
                    out.exceedsFloat = true;
                    lo[a] = std::clamp(lo[a], -kMax, kMax);  // NaN cannot arise: b is finite
                    hi[a] = std::clamp(hi[a], -kMax, kMax);
                }
            lo[3] = std::bit_cast<float>(static_cast<std::uint32_t>(i));
            prims[i] = {lo, hi};
            out.bounds.extend(lo, hi);
            out.centroids.extend(prims[i].centroid());
        }
        for (int a = 0; a < 3; ++a)
            out.reach = std::max({out.reach, std::abs(double(out.bounds.lo[a])), std::abs(double(out.bounds.hi[a]))});
    };
    runOnThreads(chunks, fill);
    Range whole{0, static_cast<std::uint32_t>(count), {}, {}};
    for (const Chunk& c : results) {
        whole.bounds.extend(c.bounds);
        whole.centroids.extend(c.centroids);
        exceedsFloat_ = exceedsFloat_ || c.exceedsFloat;
        reach_ = std::max(reach_, c.reach);
    }
    // A binary tree over n primitives has at most 2n - 1 nodes; capacity never
    // touched costs no memory.
    LargeVector<BinaryNode> binary;
    binary.reserve(2 * count);
    binary.resize(1);
    // A few subtrees per thread, so that uneven splits still keep every core busy.
    int spawnDepth = 0;
    while ((1 << spawnDepth) < threads) ++spawnDepth;
    if (threads > 1) spawnDepth += 2;
    Builder builder(prims, spawnDepth);
    builder.build(binary, 0, whole, 0);
    order_.reserve(count);
    for (std::size_t i = 0; i < count; ++i) order_.push_back(prims[i].index());
    if (binary[0].count > 0) {
        // A single leaf: a wide root with one child.
        BvhNode root{};
        for (int a = 0; a < 3; ++a)
            for (int k = 0; k < BvhNode::kWidth; ++k) {
                root.bounds[0][a][k] = k == 0 ? binary[0].lo[a] : INFINITY;
                root.bounds[1][a][k] = k == 0 ? binary[0].hi[a] : -INFINITY;
            }
        root.child[0] = binary[0].first;
        root.count[0] = binary[0].count;
        nodes_.push_back(root);
        oneLeaf_ = true;
        return;
    }
    nodes_.reserve(binary.size() / 3 + 1);
    collapse(binary, 0, nodes_);
}

}  // namespace raycast
