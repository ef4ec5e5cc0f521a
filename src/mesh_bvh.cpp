#include "raycast/mesh_bvh.h"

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
    reserveLarge(triangles_, faces.size());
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

bool MeshBvh::intersect(const Ray& ray, Hit& hit) const {
    Real nearest = hit.t;
    const SlotTriangle* best = nullptr;
    const WatertightRay shear(ray.direction);
    bvh_.traverse(ray, nearest, [&](std::uint32_t first, std::uint32_t count) __attribute__((always_inline)) {
        withPermutation(shear, [&]<int Kx, int Ky, int Kz>() __attribute__((always_inline)) {
            for (std::uint32_t slot = first; slot < first + count; ++slot) {
                const SlotTriangle& tri = triangles_[slot];
                // Once a face is found, an equal t may still win with a lower face index.
                const Real bound = best ? nextUp(nearest) : nearest;
                Real t = 0;
                if (!intersectTriangle<Kx, Ky, Kz>(ray, shear, vertices_[tri.v0], vertices_[tri.v1],
                                                   vertices_[tri.v2], bound, t))
                    continue;
                if (!best || t < nearest || tri.face < best->face) {
                    nearest = t;
                    best = &tri;
                }
            }
        });
    });
    if (!best) return false;
    const Vec3& v0 = vertices_[best->v0];
    hit = {nearest, normalize(cross(vertices_[best->v1] - v0, vertices_[best->v2] - v0)), material_};
    return true;
}

}  // namespace raycast
