#pragma once
#include "raycast/core/vec3.h"

namespace raycast {

// origin + t * direction. The direction is not necessarily unit length: a ray
// carried into an object's space keeps its world parameter t.
struct Ray {
    Vec3 origin;
    Vec3 direction;

    constexpr Vec3 at(Real t) const { return origin + direction * t; }
};

}  // namespace raycast
