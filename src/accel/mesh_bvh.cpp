#include "raycast/accel/mesh_bvh.h"

#include <algorithm>
#include <bit>
#include <optional>

#include "accel/bvh_build.h"
#include "accel/bvh_packet.h"
#include "raycast/core/intersect.h"
#include "raycast/core/memory.h"
#include "raycast/core/threads.h"

namespace raycast {

Bounds3 faceBounds(const MeshData& data, std::size_t face) {
    Bounds3 b;
    for (const int v : data.faces[face]) b.extend(data.vertices[v]);
    return b;
}

MeshBvh::MeshBvh(const MeshData& data, int threads, const std::vector<std::uint32_t>* faces, BvhBuild build)
    : data_(data),
      vertices_(data.vertices),
      bvh_(faces ? faces->size() : data.faces.size(),
           [&](std::size_t i) { return faceBounds(data, faces ? (*faces)[i] : i); },
           threads, build),
      triangles_(slotTriangles(data, bvh_, faces, threads)) {}

LargeArray<MeshBvh::SlotTriangle> MeshBvh::slotTriangles(const MeshData& data, const Bvh& bvh,
                                                         const std::vector<std::uint32_t>* faces, int threads) {
    const LargeArray<std::uint32_t>& order = bvh.order();
    LargeArray<SlotTriangle> triangles(order.size());
    const bvh_build::Chunks chunks(order.size(), threads, bvh_build::kParallelMin);
    runOnThreads(chunks.chunks, [&](int c) {
        for (std::size_t slot = chunks.begin(c), end = chunks.end(c); slot < end; ++slot) {
            const std::uint32_t face = faces ? (*faces)[order[slot]] : order[slot];
            const auto& f = data.faces[face];
            triangles[slot] = {static_cast<std::uint32_t>(f[0]), static_cast<std::uint32_t>(f[1]),
                               static_cast<std::uint32_t>(f[2]), face};
        }
    });
    return triangles;
}

Bounds3 MeshBvh::bounds() const {
    Bounds3 b = bvh_.bounds();
    if (!b.empty()) return b;
    // Beyond float's range: the exact box, from the vertices.
    for (const SlotTriangle& t : triangles_) {
        b.extend(vertices_[t.v0]);
        b.extend(vertices_[t.v1]);
        b.extend(vertices_[t.v2]);
    }
    return b;
}

Hit MeshBvh::hitOf(Real t, std::uint32_t slot, int material) const {
    const SlotTriangle& tri = triangles_[slot];
    const Vec3& v0 = vertices_[tri.v0];
    return {t, normalize(cross(vertices_[tri.v1] - v0, vertices_[tri.v2] - v0)), material};
}

MeshBvh::PacketShear::PacketShear(const RayPacket& packet, LaneMask lanes, const WatertightRay* shears) {
    for (int k = 0; k < kPacketSize; ++k) {
        const int from = (lanes >> k) & 1u ? k : std::countr_zero(lanes);
        const int g = k / kRealLanes, l = k % kRealLanes;
        for (int a = 0; a < 3; ++a) origin[g][a][l] = packet.rays[from].origin[a];
        sx[g][l] = shears[from].sx;
        sy[g][l] = shears[from].sy;
        sz[g][l] = shears[from].sz;
    }
}

namespace {
// Fewer rays of a group than this never test a triangle together.
constexpr int kLanesWorthIt = 2;
// Below this many triangles in a leaf, they are tested ray by ray.
constexpr std::uint32_t kTrianglesWorthIt = 2;
}  // namespace

MeshBvh::LaneNearest::LaneNearest(const Real* tMax) {
    for (int l = 0; l < kRealLanes; ++l) t[l] = bound[l] = tMax[l];
}

// The leaf's triangles one at a time against the lanes `inGroup` of a group
// at once (their rays share the permutation Kx, Ky, Kz).
template <int Kx, int Ky, int Kz>
void MeshBvh::testSlotsLanes(const PacketShear& shear, int g, LaneMask inGroup, std::uint32_t first,
                             std::uint32_t count, LaneNearest& nearest, Real* tMax) const {
    MaskLanes active;
    for (int l = 0; l < kRealLanes; ++l) active[l] = (inGroup >> l) & 1u ? -1 : 0;
    for (std::uint32_t slot = first; slot < first + count; ++slot) {
        const SlotTriangle& tri = triangles_[slot];
        RealLanes t = nearest.t;
        const MaskLanes hit = active & intersectTriangleSheared<Kx, Ky, Kz>(
                                           shear.origin[g], shear.sx[g], shear.sy[g], shear.sz[g], vertices_[tri.v0],
                                           vertices_[tri.v1], vertices_[tri.v2], nearest.bound, t);
        for (unsigned lanes = laneBitsOf(hit); lanes != 0; lanes &= lanes - 1) {
            const int l = std::countr_zero(lanes);
            if (!nearest.beatenBy(l, t[l], tri.face)) continue;
            nearest.take(l, t[l], slot, tri.face);
            tMax[g * kRealLanes + l] = t[l];
        }
    }
}

template <int Kx, int Ky, int Kz>
void MeshBvh::testTrianglesLanes(const RayPacket& packet, const WatertightRay* shears, LaneMask rays,
                                 std::uint32_t first, std::uint32_t count, LaneNearest* groups, Real* tMax) const {
    for (std::uint32_t chunk = first; chunk < first + count; chunk += kRealLanes) {
        const int inChunk = static_cast<int>(std::min<std::uint32_t>(kRealLanes, first + count - chunk));
        VertexLanes v0, v1, v2;
        std::uint32_t face[kRealLanes];
        MaskLanes valid;
        for (int j = 0; j < kRealLanes; ++j) {
            // Lanes past the leaf repeat its last triangle, masked off.
            const SlotTriangle& tri = triangles_[chunk + std::min(j, inChunk - 1)];
            for (int a = 0; a < 3; ++a) {
                v0.axis[a][j] = vertices_[tri.v0][a];
                v1.axis[a][j] = vertices_[tri.v1][a];
                v2.axis[a][j] = vertices_[tri.v2][a];
            }
            face[j] = tri.face;
            valid[j] = j < inChunk ? -1 : 0;
        }
        for (LaneMask rest = rays; rest != 0; rest &= rest - 1) {
            const int k = std::countr_zero(rest), l = k % kRealLanes;
            LaneNearest& nearest = groups[k / kRealLanes];
            const Ray& ray = packet.rays[k];
            const RealLanes origin[3] = {RealLanes{} + ray.origin.x, RealLanes{} + ray.origin.y,
                                         RealLanes{} + ray.origin.z};
            RealLanes t = RealLanes{} + nearest.t[l];
            const MaskLanes hit =
                valid & intersectTriangleSheared<Kx, Ky, Kz>(origin, RealLanes{} + shears[k].sx,
                                                             RealLanes{} + shears[k].sy, RealLanes{} + shears[k].sz,
                                                             v0, v1, v2, RealLanes{} + nearest.bound[l], t);
            // The chunk shares one bound: the nearest of its hits wins, and
            // among equal t the lowest face, as ray by ray.
            for (unsigned lanes = laneBitsOf(hit); lanes != 0; lanes &= lanes - 1) {
                const int j = std::countr_zero(lanes);
                if (!nearest.beatenBy(l, t[j], face[j])) continue;
                nearest.take(l, t[j], chunk + j, face[j]);
                tMax[k] = t[j];
            }
        }
    }
}

// What a packet's walk through the mesh keeps: its rays' bounds, nearest
// hits and shears.
struct MeshBvh::PacketQuery {
    const RayPacket& packet;
    LaneMask lanes;
    Real tMax[kPacketSize] = {};
    LaneNearest groups[PacketShear::kGroups];
    int firstLane;
    // The shears are set up at the first leaf (setUp): packets that miss the
    // mesh (most of a frame, on a small one) never need them.
    WatertightRay shears[kPacketSize];
    std::optional<PacketShear> shear;
    bool onePermutation = true;

    PacketQuery(const RayPacket& rays, LaneMask inPacket, const Hit* hits)
        : packet(rays), lanes(inPacket), firstLane(std::countr_zero(inPacket)) {
        for (LaneMask rest = lanes; rest != 0; rest &= rest - 1) {
            const int k = std::countr_zero(rest);
            tMax[k] = hits[k].t;
        }
        for (int g = 0; g < PacketShear::kGroups; ++g) groups[g] = LaneNearest(tMax + g * kRealLanes);
        shears[firstLane] = WatertightRay(packet.rays[firstLane].direction);
    }
    int permutation() const { return shears[firstLane].permutation(); }
    void setUp() {
        for (LaneMask rest = lanes & (lanes - 1); rest != 0; rest &= rest - 1) {
            const int k = std::countr_zero(rest);
            shears[k] = WatertightRay(packet.rays[k].direction);
            onePermutation = onePermutation && shears[k].permutation() == permutation();
        }
        shear.emplace(packet, lanes, shears);
    }
};

// Rays of several permutations: each permutation's lanes together.
void MeshBvh::testByPermutation(PacketQuery& query, int g, LaneMask inGroup, std::uint32_t first,
                                std::uint32_t count) const {
    const WatertightRay* shears = query.shears + g * kRealLanes;
    for (LaneMask rest = inGroup; rest != 0;) {
        const int permutation = shears[std::countr_zero(rest)].permutation();
        LaneMask same = 0;
        for (LaneMask r = rest; r != 0; r &= r - 1)
            if (shears[std::countr_zero(r)].permutation() == permutation) same |= 1u << std::countr_zero(r);
        withPermutation(shears[std::countr_zero(rest)], [&]<int Kx, int Ky, int Kz>() {
            testSlotsLanes<Kx, Ky, Kz>(*query.shear, g, same, first, count, query.groups[g], query.tMax);
        });
        rest &= ~same;
    }
}

// Kx, Ky, Kz: the permutation of the query's first lane.
template <int Kx, int Ky, int Kz>
void MeshBvh::testLeaf(PacketQuery& query, std::uint32_t first, std::uint32_t count, LaneMask active) const {
    if (!query.shear) query.setUp();
    LaneMask fewInGroup = 0;
    for (int g = 0; g < PacketShear::kGroups; ++g) {
        LaneNearest& group = query.groups[g];
        const LaneMask inGroup = (active >> (g * kRealLanes)) & ((LaneMask{1} << kRealLanes) - 1);
        // Rays sharing one axis permutation (the usual case for neighbouring
        // pixels) test a triangle together when they are at least as many as
        // the leaf's triangles, else each tests the triangles side by side:
        // whichever takes fewer vector tests. (The leaf's triangles are
        // gathered once for all.)
        const int raysInGroup = std::popcount(inGroup);
        if (query.onePermutation && raysInGroup >= kLanesWorthIt && std::uint32_t(raysInGroup) >= count) {
            testSlotsLanes<Kx, Ky, Kz>(*query.shear, g, inGroup, first, count, group, query.tMax);
            continue;
        }
        if (query.onePermutation && count >= kTrianglesWorthIt) {
            fewInGroup |= inGroup << (g * kRealLanes);
            continue;
        }
        testByPermutation(query, g, inGroup, first, count);
    }
    if (fewInGroup != 0)
        testTrianglesLanes<Kx, Ky, Kz>(query.packet, query.shears, fewInGroup, first, count, query.groups,
                                       query.tMax);
}

LaneMask MeshBvh::foundHits(const PacketQuery& query, Hit* hits, int material) const {
    LaneMask found = 0;
    for (LaneMask rest = query.lanes; rest != 0; rest &= rest - 1) {
        const int k = std::countr_zero(rest);
        const LaneNearest& group = query.groups[k / kRealLanes];
        const int l = k % kRealLanes;
        if (!group.found[l]) continue;
        hits[k] = hitOf(group.t[l], group.slot[l], material);
        found |= 1u << k;
    }
    return found;
}

void MeshBvh::prefetchSlots(std::uint32_t first, std::uint32_t count) const {
    // A leaf's triangles span up to three cache lines.
    __builtin_prefetch(&triangles_[first]);
    __builtin_prefetch(&triangles_[first + count - 1]);
}

void MeshBvh::walk(PacketQuery& query) const {
    const auto prefetch = [this](std::uint32_t first, std::uint32_t count) { prefetchSlots(first, count); };
    withPermutation(query.shears[query.firstLane], [&]<int Kx, int Ky, int Kz>() {
        bvh_.traverse<kPacketSize>(
            [&](int k) -> const Ray& { return query.packet.rays[k]; }, query.lanes,
            [&](int k) { return query.tMax[k]; },
            [&](std::uint32_t first, std::uint32_t count, LaneMask active) {
                testLeaf<Kx, Ky, Kz>(query, first, count, active);
            },
            prefetch);
    });
}

bool MeshBvh::intersect(const Ray& ray, Hit& hit, int material) const {
    // One ray is a packet of one lane: the same walk and leaf tests.
    RayPacket packet;
    packet.rays[0] = ray;
    return intersectOne(packet, 1u, &hit, material) != 0;
}

LaneMask MeshBvh::intersectOne(const RayPacket& packet, LaneMask lanes, Hit* hits, int material) const {
    PacketQuery query(packet, lanes, hits);
    walk(query);
    return foundHits(query, hits, material);
}

PairLanes MeshBvh::intersectPacket(const PacketPair& pair, PairLanes lanes, PacketPairHits& hits,
                                   int material) const {
    if (lanes[0] == 0 || lanes[1] == 0) {
        PairLanes found{};
        for (int p = 0; p < 2; ++p)
            if (lanes[p] != 0) found[p] = intersectOne(pair.packets[p], lanes[p], hits[p], material);
        return found;
    }
    PacketQuery a(pair.packets[0], lanes[0], hits[0]), b(pair.packets[1], lanes[1], hits[1]);
    // The leaf tests are compiled per permutation: two packets whose first
    // rays differ in it (rare for neighbours) go one after the other.
    if (a.permutation() != b.permutation()) {
        walk(a);
        walk(b);
        return {foundHits(a, hits[0], material), foundHits(b, hits[1], material)};
    }
    const auto prefetch = [this](std::uint32_t first, std::uint32_t count) { prefetchSlots(first, count); };
    const auto raysOf = [](const PacketQuery& q) { return [&q](int k) -> const Ray& { return q.packet.rays[k]; }; };
    const auto boundsOf = [](const PacketQuery& q) { return [&q](int k) { return q.tMax[k]; }; };
    withPermutation(a.shears[a.firstLane], [&]<int Kx, int Ky, int Kz>() {
        bvh_.traversePair<kPacketSize>(
            raysOf(a), a.lanes, boundsOf(a), raysOf(b), b.lanes, boundsOf(b),
            [&](std::uint32_t first, std::uint32_t count, LaneMask inA, LaneMask inB) {
                if (inA != 0) testLeaf<Kx, Ky, Kz>(a, first, count, inA);
                if (inB != 0) testLeaf<Kx, Ky, Kz>(b, first, count, inB);
            },
            prefetch);
    });
    return {foundHits(a, hits[0], material), foundHits(b, hits[1], material)};
}

bool MeshInstance::intersect(const Ray& ray, Hit& hit) const { return tree_.intersect(ray, hit, material_); }

PairLanes MeshInstance::intersectPacket(const PacketPair& pair, PairLanes lanes, PacketPairHits& hits) const {
    return tree_.intersectPacket(pair, lanes, hits, material_);
}

}  // namespace raycast
