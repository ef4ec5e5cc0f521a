#include "raycast/scene/triangle.h"

#include "raycast/core/intersect.h"

namespace raycast {

bool Triangle::intersect(const Ray& ray, Hit& hit) const {
    Real t = 0;
    if (!intersectTriangle(ray, v0_, v1_, v2_, hit.t, t)) return false;
    hit = {t, normal_, material_};
    return true;
}

}  // namespace raycast
