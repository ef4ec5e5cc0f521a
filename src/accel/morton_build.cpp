#include "accel/morton_build.h"

#include <algorithm>
#include <array>
#include <bit>
#include <limits>
#include <utility>
#include <vector>

#include "raycast/core/threads.h"

namespace raycast::bvh_build {

namespace {

// Bits of a centroid's position per axis: 3 x 10 fill a 32-bit code. Finer
// cells would cost a fourth sort pass; ranges that share a cell are halved
// at the median instead, which bounds the depth all the same.
constexpr int kBitsPerAxis = 10;
constexpr int kRadixBits = 10;
constexpr int kRadixPasses = 3 * kBitsPerAxis / kRadixBits;
constexpr std::size_t kBuckets = std::size_t{1} << kRadixBits;

// The ten low bits of v moved to bits 0, 3, 6, ..., 27: each step moves the
// upper half of every group apart by shifting and masks off what it left
// behind (the usual bit interleave by magic masks).
std::uint32_t spreadBits(std::uint32_t v) {
    v &= 0x3ffu;
    v = (v | (v << 16)) & 0x030000ffu;
    v = (v | (v << 8)) & 0x0300f00fu;
    v = (v | (v << 4)) & 0x030c30c3u;
    v = (v | (v << 2)) & 0x09249249u;
    return v;
}

// Cells of the centroids' box: a centroid's cell per axis, 0 .. 2^10 - 1.
// An axis of no extent, or one whose scale is not a finite positive float
// (a denormal or an infinite extent), puts every centroid in cell 0 there.
struct Grid {
    float origin[3], scale[3];

    explicit Grid(const Box& centroids) {
        constexpr float kCells = 1 << kBitsPerAxis;
        for (int a = 0; a < 3; ++a) {
            const float extent = centroids.hi[a] - centroids.lo[a];
            const float s = kCells / extent;
            origin[a] = centroids.lo[a];
            scale[a] = extent > 0 && s > 0 && s < std::numeric_limits<float>::infinity() ? s : 0;
        }
    }
    std::uint32_t cell(Float4 c, int a) const {
        if (scale[a] == 0) return 0;
        // c - origin lies in [0, extent]: the product is at most 2^10 (and a
        // rounding), clamped to the last cell.
        constexpr float kLast = (1 << kBitsPerAxis) - 1;
        return static_cast<std::uint32_t>(std::min((c[a] - origin[a]) * scale[a], kLast));
    }
    std::uint32_t code(Float4 c) const {
        return (spreadBits(cell(c, 0)) << 2) | (spreadBits(cell(c, 1)) << 1) | spreadBits(cell(c, 2));
    }
};

// A pass over fewer keys than this takes less time than starting a thread
// for it on a busy machine: the sort of a smaller run stays on one thread.
constexpr std::size_t kSortChunkMin = std::size_t{1} << 18;

// Keys (code << 32 | primitive index) in code order, ties in index order:
// a stable least-significant-digit radix sort of the codes, whose result
// does not depend on how many chunks sort it. (Both arrays are written
// whole by the chunks, the first by the codes, the second by each pass.)
LargeArray<std::uint64_t> sortedKeys(std::span<const PrimRef> prims, const Box& centroids, int threads) {
    const std::size_t count = prims.size();
    const Chunks chunks(count, threads, kSortChunkMin);
    const Grid grid(centroids);
    LargeArray<std::uint64_t> keys(count), spare(count);
    runOnThreads(chunks.chunks, [&](int c) {
        for (std::size_t i = chunks.begin(c); i < chunks.end(c); ++i)
            keys[i] = (std::uint64_t{grid.code(prims[i].centroid())} << 32) | i;
    });
    std::vector<std::array<std::size_t, kBuckets>> offsets(chunks.chunks);
    for (int pass = 0; pass < kRadixPasses; ++pass) {
        const int shift = 32 + pass * kRadixBits;
        const auto digit = [shift](std::uint64_t key) { return (key >> shift) & (kBuckets - 1); };
        runOnThreads(chunks.chunks, [&](int c) {
            offsets[c].fill(0);
            for (std::size_t i = chunks.begin(c); i < chunks.end(c); ++i) ++offsets[c][digit(keys[i])];
        });
        // Bucket by bucket, chunk by chunk: where each chunk's keys of a bucket go.
        std::size_t next = 0;
        for (std::size_t b = 0; b < kBuckets; ++b)
            for (int c = 0; c < chunks.chunks; ++c) {
                const std::size_t n = offsets[c][b];
                offsets[c][b] = next;
                next += n;
            }
        runOnThreads(chunks.chunks, [&](int c) {
            for (std::size_t i = chunks.begin(c); i < chunks.end(c); ++i) spare[offsets[c][digit(keys[i])]++] = keys[i];
        });
        std::swap(keys, spare);
    }
    return keys;
}

class Hierarchy {
public:
    Hierarchy(std::span<const PrimRef> prims, std::span<const std::uint64_t> keys, int spawnDepth)
        : prims_(prims), keys_(keys), spawnDepth_(spawnDepth) {}

    // Fills nodes[slot] with the subtree over slots [begin, end), appending
    // its descendants to `nodes` in depth-first order; returns its box.
    Box build(LargeVector<BinaryNode>& nodes, std::uint32_t slot, std::uint32_t begin, std::uint32_t end,
              int depth) const {
        const std::uint32_t count = end - begin;
        const std::uint32_t mid = count <= kSmallLeaf ? begin : splitOf(begin, end);
        if (mid == begin) return leaf(nodes[slot], begin, end);
        const auto children = static_cast<std::uint32_t>(nodes.size());
        nodes.resize(nodes.size() + 2);
        Box first, second;
        if (depth < spawnDepth_ && mid - begin >= kParallelMin && end - mid >= kParallelMin) {
            buildSiblingsAtOnce(
                nodes, children, end - mid, [&](auto& own) { first = build(own, children, begin, mid, depth + 1); },
                [&](auto& own) { second = build(own, 0, mid, end, depth + 1); });
        } else {
            first = build(nodes, children, begin, mid, depth + 1);
            second = build(nodes, children + 1, mid, end, depth + 1);
        }
        Box box = first;
        box.extend(second);
        // The SAH's verdict on a small range, from the boxes at hand: as a
        // leaf its primitives cost `count` tests, split a box pair more.
        // Its descendants are the last nodes, so dropping them leaves no gap.
        const float splitCost =
            kTraversalCost + (first.area() * float(mid - begin) + second.area() * float(end - mid)) / box.area();
        if (count <= kMaxLeaf && float(count) <= splitCost) {
            nodes.resize(children);
            return leaf(nodes[slot], begin, end);
        }
        store(nodes[slot], box, children, 0);
        return box;
    }

private:
    std::uint32_t codeAt(std::uint32_t slot) const { return static_cast<std::uint32_t>(keys_[slot] >> 32); }

    // Where [begin, end) splits: at the first code with the highest bit in
    // which the range's codes differ (they share every bit above it), or at
    // the median when they are all equal; `begin` for a leaf of equal codes.
    std::uint32_t splitOf(std::uint32_t begin, std::uint32_t end) const {
        const std::uint32_t differ = codeAt(begin) ^ codeAt(end - 1);
        if (differ == 0) return end - begin <= kMaxLeaf ? begin : begin + (end - begin) / 2;
        const std::uint32_t bit = std::uint32_t{1} << (31 - std::countl_zero(differ));
        std::uint32_t lo = begin + 1, hi = end - 1;  // codeAt(hi) has the bit, codeAt(begin) has not
        while (lo < hi) {
            const std::uint32_t m = lo + (hi - lo) / 2;
            if (codeAt(m) & bit) {
                hi = m;
            } else {
                lo = m + 1;
            }
        }
        return lo;
    }

    Box leaf(BinaryNode& node, std::uint32_t begin, std::uint32_t end) const {
        Box box;
        for (std::uint32_t slot = begin; slot < end; ++slot) {
            const PrimRef& p = prims_[static_cast<std::uint32_t>(keys_[slot])];
            box.extend(p.lo, p.hi);
        }
        store(node, box, begin, end - begin);
        return box;
    }

    static void store(BinaryNode& node, const Box& box, std::uint32_t first, std::uint32_t count) {
        for (int a = 0; a < 3; ++a) {
            node.lo[a] = box.lo[a];
            node.hi[a] = box.hi[a];
        }
        node.first = first;
        node.count = count;
    }

    std::span<const PrimRef> prims_;
    std::span<const std::uint64_t> keys_;
    int spawnDepth_;
};

}  // namespace

MortonTree buildMorton(std::span<const PrimRef> prims, const Box& centroids, int threads) {
    const std::size_t count = prims.size();
    const LargeArray<std::uint64_t> keys = sortedKeys(prims, centroids, threads);
    MortonTree tree;
    // A binary tree over n primitives has at most 2n - 1 nodes; capacity never
    // touched costs no memory.
    tree.nodes.reserve(2 * count);
    tree.nodes.resize(1);
    Hierarchy(prims, keys.span(), spawnDepthFor(threads)).build(tree.nodes, 0, 0, static_cast<std::uint32_t>(count), 0);
    tree.order = LargeArray<std::uint32_t>(count);
    const Chunks chunks(count, threads, kSortChunkMin);
    runOnThreads(chunks.chunks, [&](int c) {
        for (std::size_t slot = chunks.begin(c), end = chunks.end(c); slot < end; ++slot)
            tree.order[slot] = static_cast<std::uint32_t>(keys[slot]);
    });
    return tree;
}

}  // namespace raycast::bvh_build
