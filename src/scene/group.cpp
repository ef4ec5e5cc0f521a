#include "raycast/scene/group.h"

namespace raycast {

bool Group::intersect(const Ray& ray, Hit& hit) const {
    bool any = false;
    for (const auto& object : objects_) any |= object->intersect(ray, hit);
    return any;
}

void Group::handOver(PrimitiveSink& sink) const {
    sink.enterGroup(*this);
    for (const auto& object : objects_) object->handOver(sink);
    sink.leaveGroup();
}

}  // namespace raycast
