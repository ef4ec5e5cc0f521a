#include "raycast/group.h"

namespace raycast {

bool Group::intersect(const Ray& ray, Hit& hit) const {
    bool any = false;
    for (const auto& object : objects_) any |= object->intersect(ray, hit);
    return any;
}

}  // namespace raycast
