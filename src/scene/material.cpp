#include "raycast/scene/material.h"

namespace raycast {

PhongTerms PhongMaterial::terms(const Vec3& normal, const Vec3& toLight, const Vec3& toViewer) const {
    PhongTerms t = phongLobes(normal, toLight, toViewer);
    // pow(0, 0) is 1, the course's (and C's) convention for shininess 0.
    t.specular = powerIn(1u, larger(Real(0), t.rDotV), shininess);
    return t;
}

Vec3 PhongMaterial::shade(const Vec3& normal, const Vec3& toLight, const Vec3& toViewer,
                          const Vec3& lightColor) const {
    return phongTerm(diffuseColor, specularColor, shininess, normal, toLight, toViewer, lightColor, 1u);
}

}  // namespace raycast
