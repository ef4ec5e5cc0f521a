#pragma once
#include "raycast/vec3.h"

namespace raycast {

// The course's Phong material; defaults are those of a field the scene omits.
struct PhongMaterial {
    Vec3 diffuseColor{1, 1, 1};
    Vec3 specularColor{0, 0, 0};
    Real shininess = 0;

    // lightColor * (kd max(0, N.L) + ks max(0, R.V)^shininess), R = 2 (N.L) N - L:
    // the course's formula, with no ambient term and no gating of the specular
    // lobe by N.L. All vectors unit length; toViewer is -ray direction.
    Vec3 shade(const Vec3& normal, const Vec3& toLight, const Vec3& toViewer, const Vec3& lightColor) const;
};

}  // namespace raycast
