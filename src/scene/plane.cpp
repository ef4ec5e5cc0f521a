#include "raycast/scene/plane.h"

namespace raycast {

bool Plane::intersect(const Ray& ray, Hit& hit) const {
    const Real denominator = dot(normal_, ray.direction);
    if (denominator == 0) return false;  // parallel: no hit, even for a ray lying in the plane
    const Real t = (offset_ - dot(normal_, ray.origin)) / denominator;
    if (!(t > 0 && t < hit.t)) return false;
    hit = {t, unitNormal_, material_, true};
    return true;
}

}  // namespace raycast
