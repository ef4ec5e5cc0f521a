#include "raycast/mesh_bvh.h"

#include <bit>
#include <optional>

#include "raycast/bvh_packet.h"
#include "raycast/intersect.h"
#include "raycast/memory.h"

namespace raycast {

MeshBvh::MeshBvh(const Mesh& mesh, int threads)
    : vertices_(mesh.data().vertices),
      material_(mesh.material()),
      bvh_(mesh.data().faces.size(),
           [&](std::size_t i) {
               const auto& f = mesh.data().faces[i];
               Bounds3 b;
               for (const int v : f) b.extend(mesh.data().vertices[v]);
               return b;
           },
           threads) {
    const auto& faces = mesh.data().faces;
    triangles_.reserve(faces.size());
    for (const std::uint32_t face : bvh_.order()) {
        const auto& f = faces[face];
        triangles_.push_back({static_cast<std::uint32_t>(f[0]), static_cast<std::uint32_t>(f[1]),
                              static_cast<std::uint32_t>(f[2]), face});
    }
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

void MeshBvh::testSlots(const Ray& ray, const WatertightRay& shear, std::uint32_t first, std::uint32_t count,
                        Nearest& nearest) const {
    withPermutation(shear, [&]<int Kx, int Ky, int Kz>() __attribute__((always_inline)) {
        for (std::uint32_t slot = first; slot < first + count; ++slot) {
            const SlotTriangle& tri = triangles_[slot];
            // Once a face is found, an equal t may still win with a lower face index.
            const Real bound = nearest.triangle ? nextUp(nearest.t) : nearest.t;
            Real t = 0;
            if (!intersectTriangle<Kx, Ky, Kz>(ray, shear, vertices_[tri.v0], vertices_[tri.v1], vertices_[tri.v2],
                                               bound, t))
                continue;
            if (!nearest.triangle || t < nearest.t || tri.face < nearest.triangle->face) nearest = {t, &tri};
        }
    });
}

Hit MeshBvh::hitOf(const Nearest& nearest) const {
    const SlotTriangle& tri = *nearest.triangle;
    const Vec3& v0 = vertices_[tri.v0];
    return {nearest.t, normalize(cross(vertices_[tri.v1] - v0, vertices_[tri.v2] - v0)), material_};
}

bool MeshBvh::intersect(const Ray& ray, Hit& hit) const {
    Nearest nearest{hit.t};
    const WatertightRay shear(ray.direction);
    bvh_.traverse(ray, nearest.t, [&](std::uint32_t first, std::uint32_t count) __attribute__((always_inline)) {
        testSlots(ray, shear, first, count, nearest);
    });
    if (!nearest.triangle) return false;
    hit = hitOf(nearest);
    return true;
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
// Below this many rays of a group in a leaf, its triangles are tested ray by ray.
constexpr int kLanesWorthIt = kRealLanes < 2 ? kRealLanes : 2;
}  // namespace

MeshBvh::LaneNearest::LaneNearest(const Real* tMax) {
    for (int l = 0; l < kRealLanes; ++l) t[l] = bound[l] = tMax[l];
}

// testSlots for the lanes `inGroup` of a group at once: the same per-ray
// arithmetic and the same tie-break, lane by lane.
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
            if (nearest.found[l] && !(t[l] < nearest.t[l]) && !(tri.face < nearest.face[l])) continue;
            nearest.take(l, t[l], slot, tri.face);
            tMax[g * kRealLanes + l] = t[l];
        }
    }
}

LaneMask MeshBvh::intersectPacket(const RayPacket& packet, LaneMask lanes, Hit* hits) const {
    Real tMax[kPacketSize] = {};
    for (LaneMask rest = lanes; rest != 0; rest &= rest - 1) {
        const int k = std::countr_zero(rest);
        tMax[k] = hits[k].t;
    }
    LaneNearest groups[PacketShear::kGroups] = {};
    for (int g = 0; g < PacketShear::kGroups; ++g) groups[g] = LaneNearest(tMax + g * kRealLanes);
    // A leaf's triangles span up to three cache lines.
    const auto prefetch = [&](std::uint32_t first, std::uint32_t count) {
        __builtin_prefetch(&triangles_[first]);
        __builtin_prefetch(&triangles_[first + count - 1]);
    };
    // The rays' shears are set up at the first leaf: packets that miss the
    // mesh (most of a frame, on a small one) never need them.
    const int firstLane = std::countr_zero(lanes);
    WatertightRay shears[kPacketSize];
    shears[firstLane] = WatertightRay(packet.rays[firstLane].direction);
    std::optional<PacketShear> shear;
    bool onePermutation = true;
    const auto setUp = [&] {
        for (LaneMask rest = lanes & (lanes - 1); rest != 0; rest &= rest - 1) {
            const int k = std::countr_zero(rest);
            shears[k] = WatertightRay(packet.rays[k].direction);
            onePermutation = onePermutation && shears[k].permutation() == shears[firstLane].permutation();
        }
        shear.emplace(packet, lanes, shears);
    };
    withPermutation(shears[firstLane], [&]<int Kx, int Ky, int Kz>() {
        bvh_.traversePacket(packet, lanes, tMax, [&](std::uint32_t first, std::uint32_t count, LaneMask active) {
            if (!shear) setUp();
            for (int g = 0; g < PacketShear::kGroups; ++g) {
                LaneNearest& group = groups[g];
                const LaneMask inGroup = (active >> (g * kRealLanes)) & ((LaneMask{1} << kRealLanes) - 1);
                // Rays sharing one axis permutation (the usual case for
                // neighbouring pixels) test a triangle together; a lane or two
                // (small triangles, rays parting) are cheaper one at a time.
                if (onePermutation && std::popcount(inGroup) >= kLanesWorthIt) {
                    testSlotsLanes<Kx, Ky, Kz>(*shear, g, inGroup, first, count, group, tMax);
                    continue;
                }
                for (LaneMask rest = inGroup; rest != 0; rest &= rest - 1) {
                    const int l = std::countr_zero(rest), k = g * kRealLanes + l;
                    Nearest one{group.t[l], group.found[l] ? &triangles_[group.slot[l]] : nullptr};
                    const SlotTriangle* const before = one.triangle;
                    testSlots(packet.rays[k], shears[k], first, count, one);
                    if (one.triangle == before) continue;
                    group.take(l, one.t, static_cast<std::uint32_t>(one.triangle - triangles_.data()),
                               one.triangle->face);
                    tMax[k] = one.t;
                }
            }
        }, prefetch);
    });
    LaneMask found = 0;
    for (LaneMask rest = lanes; rest != 0; rest &= rest - 1) {
        const int k = std::countr_zero(rest);
        const LaneNearest& group = groups[k / kRealLanes];
        const int l = k % kRealLanes;
        if (!group.found[l]) continue;
        hits[k] = hitOf({group.t[l], &triangles_[group.slot[l]]});
        found |= 1u << k;
    }
    return found;
}

}  // namespace raycast
