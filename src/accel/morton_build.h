#pragma once
// The linear BVH build (Lauterbach et al., "Fast BVH Construction on GPUs",
// 2009; Karras, "Maximizing Parallelism in the Construction of BVHs, Octrees,
// and k-d Trees", 2012): the primitives sorted along a Morton curve through
// their centroids, each range split where its codes first differ. It costs
// a sort and a pass, against the SAH build's sweep of every level; its boxes
// are looser, so rays cost more. Internal to the accel layer.
#include <span>

#include "accel/bvh_build.h"
#include "raycast/core/memory.h"

namespace raycast::bvh_build {

struct MortonTree {
    LargeVector<BinaryNode> nodes;       // node 0 the root, depth first as bvh.cpp's Builder emits them
    LargeArray<std::uint32_t> order;     // slot -> primitive index
};

// The binary tree over `prims` (primitive i's PrimRef at i, left in place:
// the leaves reach them through `order`), `centroids` the box around their
// centroids. Leaves hold at most kMaxLeaf primitives and the depth stays
// below 32 + log2(count) (ranges of equal codes are halved at the median).
// `threads` sets only how many cores build, never the result.
MortonTree buildMorton(std::span<const PrimRef> prims, const Box& centroids, int threads);

}  // namespace raycast::bvh_build
