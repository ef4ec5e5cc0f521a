#include "raycast/scene/mesh.h"

#include "raycast/core/intersect.h"

namespace raycast {

int nearestFace(const MeshData& data, const Ray& ray, Real tMax, Real& t) {
    const auto& v = data.vertices;
    int nearest = -1;
    const WatertightRay shear(ray.direction);
    withPermutation(shear, [&]<int Kx, int Ky, int Kz>() {
        for (std::size_t i = 0; i < data.faces.size(); ++i) {
            const auto& f = data.faces[i];
            Real tFace = 0;
            if (intersectTriangle<Kx, Ky, Kz>(ray, shear, v[f[0]], v[f[1]], v[f[2]], tMax, tFace)) {
                tMax = tFace;
                nearest = static_cast<int>(i);
            }
        }
    });
    t = tMax;
    return nearest;
}

bool Mesh::intersect(const Ray& ray, Hit& hit) const {
    Real tMax = hit.t;
    const int nearest = nearestFace(*data_, ray, hit.t, tMax);
    if (nearest < 0) return false;
    const auto& v = data_->vertices;
    const auto& f = data_->faces[nearest];
    // The normal of the nearest face only: one normalization per ray, not per candidate.
    hit = {tMax, normalize(cross(v[f[1]] - v[f[0]], v[f[2]] - v[f[0]])), material_};
    return true;
}

}  // namespace raycast
