#include "raycast/scene/transform.h"

namespace raycast {

bool Transform::intersect(const Ray& ray, Hit& hit) const {
    if (!child_->intersect(toObject(ray), hit)) return false;
    hit.normal = normalToWorld(hit.normal);
    return true;
}

void Transform::handOver(PrimitiveSink& sink) const {
    sink.enterTransform(*this);
    child_->handOver(sink);
    sink.leaveTransform();
}

}  // namespace raycast
