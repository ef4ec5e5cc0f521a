#include "raycast/mesh.h"

#include "raycast/intersect.h"

namespace raycast {

bool Mesh::intersect(const Ray& ray, Hit& hit) const {
    const MeshData& data = *data_;
    const auto& v = data.vertices;
    int nearest = -1;
    Real tMax = hit.t;
    const WatertightRay shear(ray.direction);
    withPermutation(shear, [&]<int Kx, int Ky, int Kz>() {
        for (std::size_t i = 0; i < data.faces.size(); ++i) {
            const auto& f = data.faces[i];
            Real t = 0;
            if (intersectTriangle<Kx, Ky, Kz>(ray, shear, v[f[0]], v[f[1]], v[f[2]], tMax, t)) {
                tMax = t;
                nearest = static_cast<int>(i);
            }
        }
    });
    if (nearest < 0) return false;
    // The normal of the nearest face only: one normalization per ray, not per candidate.
    const auto& f = data.faces[nearest];
    hit = {tMax, normalize(cross(v[f[1]] - v[f[0]], v[f[2]] - v[f[0]])), material_};
    return true;
}

}  // namespace raycast
