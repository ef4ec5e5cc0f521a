#pragma once
#include <limits>

#include "raycast/core/vec3.h"

namespace raycast {

// The nearest intersection found so far along a ray. An intersect() call only
// replaces it with a strictly nearer hit, so `t` doubles as the search bound.
struct Hit {
    Real t = std::numeric_limits<Real>::infinity();
    Vec3 normal;        // unit length, world space once returned from the scene
    int material = -1;  // index into Scene::materials
    // On a Plane, which reaches to the horizon: kept out of --depth's default
    // range, which such hits would stretch (renderer.h, defaultDepthRange).
    bool unbounded = false;

    bool found() const { return material >= 0; }
};

}  // namespace raycast
