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
    // Every member in turn, where a packet's loop fills its hits: a Hit
    // built whole and copied over this one is read with wider loads than
    // its members were written with, and the copy stalls store forwarding.
    void set(Real distance, const Vec3& unitNormal, int materialIndex, bool toHorizon) {
        t = distance, normal = unitNormal, material = materialIndex, unbounded = toHorizon;
    }
};

}  // namespace raycast
