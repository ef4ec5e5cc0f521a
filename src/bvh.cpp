#include "raycast/bvh.h"

#include <algorithm>
#include <array>
#include <future>

namespace raycast {

namespace {

constexpr int kBins = 16;
constexpr std::uint32_t kMaxLeaf = 8;
// Below this depth the SAH decides; deeper ranges are halved at the median,
// which bounds the depth by kMedianDepth + log2(count) < Bvh::kMaxDepth.
constexpr int kMedianDepth = 48;
// Subtrees this large are worth a thread of their own.
constexpr std::uint32_t kParallelMin = 16384;

// Primitive boxes in float, already rounded outward, for a compact build.
struct PrimBox {
    float lo[3], hi[3];
    float centroid(int axis) const { return 0.5f * (lo[axis] + hi[axis]); }
};

struct Box {
    float lo[3] = {INFINITY, INFINITY, INFINITY};
    float hi[3] = {-INFINITY, -INFINITY, -INFINITY};

    void extend(const float plo[3], const float phi[3]) {
        for (int a = 0; a < 3; ++a) {
            lo[a] = std::min(lo[a], plo[a]);
            hi[a] = std::max(hi[a], phi[a]);
        }
    }
    void extend(const Box& b) { extend(b.lo, b.hi); }
    void extendPoint(int axis, float v) {
        lo[axis] = std::min(lo[axis], v);
        hi[axis] = std::max(hi[axis], v);
    }
    float area() const {
        if (lo[0] > hi[0]) return 0;
        const float dx = hi[0] - lo[0], dy = hi[1] - lo[1], dz = hi[2] - lo[2];
        return 2 * (dx * dy + dy * dz + dz * dx);
    }
};

class Builder {
public:
    // Subtrees are handed to new threads down to `spawnDepth` only.
    Builder(const std::vector<PrimBox>& boxes, std::vector<std::uint32_t>& order, int spawnDepth)
        : boxes_(boxes), order_(order), spawnDepth_(spawnDepth) {}

    // Fills nodes[slot] with the subtree over slots [begin, end), appending
    // its descendants to `nodes` in depth-first order.
    void build(std::vector<BvhNode>& nodes, std::uint32_t slot, std::uint32_t begin, std::uint32_t end, int depth) {
        Box bounds, centroids;
        for (std::uint32_t i = begin; i < end; ++i) {
            const PrimBox& p = boxes_[order_[i]];
            bounds.extend(p.lo, p.hi);
            for (int a = 0; a < 3; ++a) centroids.extendPoint(a, p.centroid(a));
        }
        BvhNode& node = nodes[slot];
        std::copy(bounds.lo, bounds.lo + 3, node.lo);
        std::copy(bounds.hi, bounds.hi + 3, node.hi);
        const std::uint32_t count = end - begin;
        const std::uint32_t mid = count <= 1 ? end : split(begin, end, depth, bounds, centroids);
        if (mid == end) {
            node.first = begin;
            node.count = count;
            return;
        }
        const auto children = static_cast<std::uint32_t>(nodes.size());
        node.first = children;
        node.count = 0;
        nodes.resize(nodes.size() + 2);  // `node` is not used past this point
        if (depth < spawnDepth_ && end - mid >= kParallelMin && mid - begin >= kParallelMin) {
            // The second child grows in a vector of its own and is relocated
            // after the first: the same layout as the serial order gives.
            std::vector<BvhNode> second(1);
            auto task = std::async(std::launch::async, [&] { build(second, 0, mid, end, depth + 1); });
            build(nodes, children, begin, mid, depth + 1);
            task.get();
            const auto base = static_cast<std::uint32_t>(nodes.size());
            for (BvhNode& n : second)
                if (n.count == 0) n.first = n.first - 1 + base;
            nodes[children + 1] = second[0];
            nodes.insert(nodes.end(), second.begin() + 1, second.end());
        } else {
            build(nodes, children, begin, mid, depth + 1);
            build(nodes, children + 1, mid, end, depth + 1);
        }
    }

private:
    // The slot where the second child starts, or `end` for a leaf.
    std::uint32_t split(std::uint32_t begin, std::uint32_t end, int depth, const Box& bounds, const Box& centroids) {
        const std::uint32_t count = end - begin;
        int axis = 0;
        for (int a = 1; a < 3; ++a)
            if (centroids.hi[a] - centroids.lo[a] > centroids.hi[axis] - centroids.lo[axis]) axis = a;
        const float extent = centroids.hi[axis] - centroids.lo[axis];
        if (!(extent > 0)) return count <= kMaxLeaf ? end : medianSplit(begin, end, axis);
        if (depth >= kMedianDepth) return medianSplit(begin, end, axis);

        const float origin = centroids.lo[axis];
        const float scale = kBins / extent;
        auto binOf = [&](std::uint32_t prim) {
            const int b = static_cast<int>((boxes_[prim].centroid(axis) - origin) * scale);
            return std::clamp(b, 0, kBins - 1);
        };
        std::array<Box, kBins> binBounds;
        std::array<std::uint32_t, kBins> binCounts{};
        for (std::uint32_t i = begin; i < end; ++i) {
            const std::uint32_t prim = order_[i];
            const int b = binOf(prim);
            binBounds[b].extend(boxes_[prim].lo, boxes_[prim].hi);
            ++binCounts[b];
        }
        // Sweep: cost of splitting after bin k = A(left) N(left) + A(right) N(right).
        std::array<float, kBins - 1> leftCost{};
        Box left;
        std::uint32_t leftCount = 0;
        for (int k = 0; k < kBins - 1; ++k) {
            left.extend(binBounds[k]);
            leftCount += binCounts[k];
            leftCost[k] = left.area() * leftCount;
        }
        Box right;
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
            }
        }
        // SAH with intersection cost 1 and traversal cost 1 per box pair.
        const float leafCost = static_cast<float>(count);
        const float splitCost = 1 + bestCost / bounds.area();
        if (count <= kMaxLeaf && (bestBin < 0 || leafCost <= splitCost)) return end;
        if (bestBin < 0) return medianSplit(begin, end, axis);
        const auto middle = std::partition(order_.begin() + begin, order_.begin() + end,
                                           [&](std::uint32_t prim) { return binOf(prim) < bestBin; });
        return static_cast<std::uint32_t>(middle - order_.begin());
    }

    std::uint32_t medianSplit(std::uint32_t begin, std::uint32_t end, int axis) {
        const std::uint32_t mid = begin + (end - begin) / 2;
        // Ties in the centroid fall back to the primitive index: a total order,
        // so the split does not depend on the standard library's algorithm.
        std::nth_element(order_.begin() + begin, order_.begin() + mid, order_.begin() + end,
                         [&](std::uint32_t a, std::uint32_t b) {
                             const float ca = boxes_[a].centroid(axis), cb = boxes_[b].centroid(axis);
                             return ca < cb || (ca == cb && a < b);
                         });
        return mid;
    }

    const std::vector<PrimBox>& boxes_;
    std::vector<std::uint32_t>& order_;
    int spawnDepth_;
};

}  // namespace

Bvh::Bvh(std::size_t count, const std::function<Bounds3(std::size_t)>& boundsOf, int threads) {
    if (count == 0) return;
    std::vector<PrimBox> boxes(count);
    for (std::size_t i = 0; i < count; ++i) {
        const Bounds3 b = boundsOf(i);
        boxes[i] = {{floatBelow(b.lo.x), floatBelow(b.lo.y), floatBelow(b.lo.z)},
                    {floatAbove(b.hi.x), floatAbove(b.hi.y), floatAbove(b.hi.z)}};
    }
    order_.resize(count);
    for (std::size_t i = 0; i < count; ++i) order_[i] = static_cast<std::uint32_t>(i);
    nodes_.resize(1);
    nodes_.reserve(count / 2 + 1);
    int spawnDepth = 0;
    while ((1 << spawnDepth) < threads) ++spawnDepth;
    Builder(boxes, order_, spawnDepth).build(nodes_, 0, 0, static_cast<std::uint32_t>(count), 0);
    nodes_.shrink_to_fit();
}

}  // namespace raycast
