#include "raycast/mesh_bvh.h"

#include <bit>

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

LaneMask MeshBvh::intersectPacket(const RayPacket& packet, LaneMask lanes, Hit* hits) const {
    Nearest nearest[kPacketSize];
    Real tMax[kPacketSize] = {};
    WatertightRay shears[kPacketSize];
    for (LaneMask rest = lanes; rest != 0; rest &= rest - 1) {
        const int k = std::countr_zero(rest);
        nearest[k].t = tMax[k] = hits[k].t;
        shears[k] = WatertightRay(packet.rays[k].direction);
    }
    bvh_.traversePacket(packet, lanes, tMax, [&](std::uint32_t first, std::uint32_t count, LaneMask active) {
        for (; active != 0; active &= active - 1) {
            const int k = std::countr_zero(active);
            testSlots(packet.rays[k], shears[k], first, count, nearest[k]);
            tMax[k] = nearest[k].t;
        }
    }, [&](std::uint32_t first, std::uint32_t) { __builtin_prefetch(&triangles_[first]); });
    LaneMask found = 0;
    for (LaneMask rest = lanes; rest != 0; rest &= rest - 1) {
        const int k = std::countr_zero(rest);
        if (!nearest[k].triangle) continue;
        hits[k] = hitOf(nearest[k]);
        found |= 1u << k;
    }
    return found;
}

}  // namespace raycast
