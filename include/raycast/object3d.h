#pragma once
#include "raycast/hit.h"
#include "raycast/ray.h"

namespace raycast {

// Anything a ray can hit. Immutable after construction, so intersect() may be
// called from any thread.
class Object3D {
public:
    virtual ~Object3D() = default;
    // Replaces `hit` and returns true when the ray meets this object at
    // 0 < t < hit.t; leaves it untouched otherwise.
    virtual bool intersect(const Ray& ray, Hit& hit) const = 0;
};

}  // namespace raycast
