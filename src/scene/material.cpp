#include "raycast/scene/material.h"

#include <algorithm>
#include <cmath>

namespace raycast {

PhongTerms PhongMaterial::terms(const Vec3& normal, const Vec3& toLight, const Vec3& toViewer) const {
    PhongTerms t;
    t.nDotL = dot(normal, toLight);
    const Vec3 reflected = 2 * t.nDotL * normal - toLight;
    t.diffuse = std::max(Real(0), t.nDotL);
    t.rDotV = dot(reflected, toViewer);
    // pow(0, 0) is 1, the course's (and C's) convention for shininess 0.
    t.specular = std::pow(std::max(Real(0), t.rDotV), shininess);
    return t;
}

Vec3 PhongMaterial::shade(const Vec3& normal, const Vec3& toLight, const Vec3& toViewer,
                          const Vec3& lightColor) const {
    const PhongTerms t = terms(normal, toLight, toViewer);
    return lightColor * (diffuseColor * t.diffuse + specularColor * t.specular);
}

}  // namespace raycast
