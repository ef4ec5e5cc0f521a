#include "raycast/scene/sphere.h"

#include "raycast/core/intersect.h"

namespace raycast {

bool Sphere::intersect(const Ray& ray, Hit& hit) const {
    Real t = 0;
    if (!intersectSphere(ray, center_, radius_, hit.t, t)) return false;
    hit = {t, normalize(ray.at(t) - center_), material_};
    return true;
}

}  // namespace raycast
