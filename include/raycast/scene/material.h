#pragma once
#include "raycast/core/vec3.h"

namespace raycast {

// The scalar factors of the Phong formula for one light, as shade() uses them.
struct PhongTerms {
    Real nDotL = 0;
    Real diffuse = 0;  // max(0, N.L)
    Real rDotV = 0;
    Real specular = 0;  // max(0, R.V)^shininess
};

// The course's Phong material; defaults are those of a field the scene omits.
struct PhongMaterial {
    Vec3 diffuseColor{1, 1, 1};
    Vec3 specularColor{0, 0, 0};
    Real shininess = 0;

    // lightColor * (kd max(0, N.L) + ks max(0, R.V)^shininess), R = 2 (N.L) N - L:
    // the course's formula, with no ambient term and no gating of the specular
    // lobe by N.L. All vectors unit length; toViewer is -ray direction.
    Vec3 shade(const Vec3& normal, const Vec3& toLight, const Vec3& toViewer, const Vec3& lightColor) const;
    // The factors shade() weighs the colours with (`raycast explain` prints them).
    PhongTerms terms(const Vec3& normal, const Vec3& toLight, const Vec3& toViewer) const;

private:
    // The terms but the specular factor.
    static PhongTerms lobes(const Vec3& normal, const Vec3& toLight, const Vec3& toViewer);
    // The specular term is 0 for this max(0, R.V), whatever its colour.
    bool specularIsZero(Real cosine) const;
};

}  // namespace raycast
