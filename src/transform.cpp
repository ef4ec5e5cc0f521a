#include "raycast/transform.h"

namespace raycast {

bool Transform::intersect(const Ray& ray, Hit& hit) const {
    if (!child_->intersect(toObject(ray), hit)) return false;
    hit.normal = normalToWorld(hit.normal);
    return true;
}

}  // namespace raycast
