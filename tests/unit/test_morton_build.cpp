// The linear (Morton) BVH build on its own (accel/morton_build.h): its binary
// tree must hold every primitive in exactly one leaf, every box must contain
// what lies below it (the walk's only need: conservative boxes), leaves and
// depth stay within their bounds, and the tree is the same for any thread
// count. Boxes from a fixed-seed std::mt19937_64. And the rule by which the
// default picks a mesh tree's build.
#include <algorithm>
#include <cstring>
#include <random>
#include <vector>

#include "accel/morton_build.h"
#include "check.h"
#include "raycast/accel/scene_bvh.h"
#include "raycast/scene/group.h"
#include "raycast/scene/mesh.h"

using namespace raycast;
using namespace raycast::bvh_build;

namespace {

PrimRef refAt(std::uint32_t i, float x, float y, float z, float size) {
    PrimRef p{Float4{x, y, z, 0}, Float4{x + size, y + size, z + size, 0}};
    p.lo[3] = std::bit_cast<float>(i);
    return p;
}

// Random small boxes in a unit cube; `distinct` of them, each repeated so
// that many share a centroid (and so their Morton code).
std::vector<PrimRef> randomRefs(std::size_t count, std::size_t distinct, std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<float> unit(0, 1), size(0, 0.01f);
    std::vector<PrimRef> places;
    for (std::size_t i = 0; i < distinct; ++i) places.push_back(refAt(0, unit(rng), unit(rng), unit(rng), size(rng)));
    std::vector<PrimRef> refs;
    for (std::size_t i = 0; i < count; ++i) {
        PrimRef p = places[i % distinct];
        p.lo[3] = std::bit_cast<float>(static_cast<std::uint32_t>(i));
        refs.push_back(p);
    }
    return refs;
}

Box centroidsOf(const std::vector<PrimRef>& refs) {
    Box b;
    for (const PrimRef& p : refs) b.extend(p.centroid());
    return b;
}

MortonTree build(const std::vector<PrimRef>& refs, int threads) {
    return buildMorton(refs, centroidsOf(refs), threads);
}

bool contains(const BinaryNode& outer, Float4 lo, Float4 hi) {
    for (int a = 0; a < 3; ++a)
        if (!(outer.lo[a] <= lo[a] && hi[a] <= outer.hi[a])) return false;
    return true;
}

struct Walk {
    const MortonTree& tree;
    const std::vector<PrimRef>& refs;
    std::vector<int> slotSeen;
    int maxDepth = 0;
    bool boxesHold = true, leavesSmall = true;

    void visit(std::uint32_t n, int depth) {
        const BinaryNode& node = tree.nodes[n];
        maxDepth = std::max(maxDepth, depth);
        if (node.count > 0) {
            leavesSmall = leavesSmall && node.count <= kMaxLeaf;
            for (std::uint32_t s = node.first; s < node.first + node.count; ++s) {
                ++slotSeen.at(s);
                const PrimRef& p = refs.at(tree.order[s]);  // s < count: slotSeen.at checked it
                boxesHold = boxesHold && contains(node, p.lo, p.hi);
            }
            return;
        }
        for (std::uint32_t c = node.first; c < node.first + 2; ++c) {
            const BinaryNode& child = tree.nodes.at(c);
            boxesHold = boxesHold && contains(node, Float4{child.lo[0], child.lo[1], child.lo[2], 0},
                                              Float4{child.hi[0], child.hi[1], child.hi[2], 0});
            visit(c, depth + 1);
        }
    }
};

void checkTree(const std::vector<PrimRef>& refs, int threads) {
    const MortonTree tree = build(refs, threads);
    CHECK_EQ(tree.order.size(), refs.size());
    // The order is a permutation: every primitive in one slot.
    std::vector<std::uint32_t> sorted(tree.order.begin(), tree.order.end());
    std::sort(sorted.begin(), sorted.end());
    bool permutation = true;
    for (std::size_t i = 0; i < sorted.size(); ++i) permutation = permutation && sorted[i] == i;
    CHECK(permutation);
    // Every slot in exactly one leaf reachable from the root.
    Walk walk{tree, refs, std::vector<int>(refs.size(), 0)};
    walk.visit(0, 0);
    CHECK(std::all_of(walk.slotSeen.begin(), walk.slotSeen.end(), [](int n) { return n == 1; }));
    CHECK(walk.boxesHold);
    CHECK(walk.leavesSmall);
    // 30 bits of code, then halving: below 32 + log2(count), and Bvh's bound.
    CHECK(walk.maxDepth < 32 + static_cast<int>(std::bit_width(refs.size())));
    CHECK(walk.maxDepth < Bvh::kMaxDepth);
}

bool sameTree(const MortonTree& a, const MortonTree& b) {
    return a.nodes.size() == b.nodes.size() && std::ranges::equal(a.order, b.order) &&
           std::memcmp(a.nodes.data(), b.nodes.data(), a.nodes.size() * sizeof(BinaryNode)) == 0;
}

}  // namespace

TEST(morton_tree_covers_every_primitive_once) {
    for (const std::size_t count : {1, 2, 5, 9, 100, 4097}) checkTree(randomRefs(count, count, 1), 1);
    checkTree(randomRefs(70000, 70000, 2), 2);
}

TEST(morton_equal_codes_split_at_the_median) {
    // 50,000 boxes at a single place: one code, halved down to leaves.
    checkTree(randomRefs(50000, 1, 3), 2);
    // Ten places, many repeats each.
    checkTree(randomRefs(50000, 10, 4), 2);
}

TEST(morton_flat_and_degenerate_extents) {
    // All centroids on a plane (one axis of no extent) and on a line.
    std::vector<PrimRef> plane, line;
    for (std::uint32_t i = 0; i < 20000; ++i) {
        plane.push_back(refAt(i, float(i % 141), float(i / 141), 0, 0.5f));
        line.push_back(refAt(i, float(i), 0, 0, 0));
    }
    checkTree(plane, 2);
    checkTree(line, 2);
    // Centroids across float's whole range: an infinite extent.
    constexpr float kMax = std::numeric_limits<float>::max();
    checkTree({refAt(0, -kMax, 0, 0, 0), refAt(1, kMax, 0, 0, 0), refAt(2, 0, 1, 0, 0), refAt(3, 1, 0, 0, 0),
               refAt(4, 0, 0, 1, 0), refAt(5, 2, 2, 2, 0)},
              1);
}

TEST(morton_tree_does_not_depend_on_threads) {
    // Large enough for the sort to run in three chunks (of 2^18 keys at
    // least) and the hierarchy's subtrees to go to threads of their own.
    const std::vector<PrimRef> refs = randomRefs(800000, 600000, 5);
    const MortonTree one = build(refs, 1);
    CHECK(sameTree(one, build(refs, 2)));
    CHECK(sameTree(one, build(refs, 3)));
}

// A bumpy grid of 2 n^2 triangles, its vertices jittered (a regular grid
// gives both builds the same balanced tree).
MeshData bumpyGrid(int n) {
    MeshData m;
    std::mt19937_64 rng(6);
    std::uniform_real_distribution<double> jitter(-0.3, 0.3);
    for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i) m.vertices.push_back({i + jitter(rng), j + jitter(rng), jitter(rng)});
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            const int a = j * (n + 1) + i, b = a + 1, c = a + n + 2, d = a + n + 1;
            m.faces.push_back({a, b, c});
            m.faces.push_back({a, c, d});
        }
    return m;
}

// The default build of a mesh tree (no BvhBuild asked for) follows
// meshBuildFor: the SAH below kMortonFromTriangles, the Morton build from
// there on; told apart by their node counts.
TEST(default_mesh_build_follows_the_triangle_rule) {
    CHECK(meshBuildFor(0) == BvhBuild::kSah);
    CHECK(meshBuildFor(kMortonFromTriangles - 1) == BvhBuild::kSah);
    CHECK(meshBuildFor(kMortonFromTriangles) == BvhBuild::kMorton);
    CHECK(meshBuildFor(std::size_t{4} << 20) == BvhBuild::kMorton);
    // 2 x 500 x 500 triangles: the rule's bound, and one fewer.
    static_assert(kMortonFromTriangles == 2 * 500 * 500);
    MeshData atBound = bumpyGrid(500);
    MeshData below = atBound;
    below.faces.pop_back();
    for (const MeshData* m : {&atBound, &below}) {
        std::vector<std::unique_ptr<Object3D>> objects;
        objects.push_back(std::make_unique<Mesh>(*m, 0));
        const Group group(std::move(objects));
        const std::size_t sah = SceneBvh(group, 2, nullptr, BvhBuild::kSah).nodeCount();
        const std::size_t morton = SceneBvh(group, 2, nullptr, BvhBuild::kMorton).nodeCount();
        CHECK(sah != morton);
        CHECK_EQ(SceneBvh(group, 2).nodeCount(), meshBuildFor(m->faces.size()) == BvhBuild::kSah ? sah : morton);
    }
}

CHECK_MAIN()
