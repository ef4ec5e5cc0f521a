#include "raycast/transform.h"

namespace raycast {

bool Transform::intersect(const Ray& ray, Hit& hit) const {
    const Ray local{worldToObject_.transformPoint(ray.origin), worldToObject_.transformDirection(ray.direction)};
    if (!child_->intersect(local, hit)) return false;
    hit.normal = normalize(normalToWorld_.transformDirection(hit.normal));
    return true;
}

}  // namespace raycast
