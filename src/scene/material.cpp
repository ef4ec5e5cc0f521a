#include "raycast/scene/material.h"

#include <algorithm>
#include <cmath>

namespace raycast {

PhongTerms PhongMaterial::lobes(const Vec3& normal, const Vec3& toLight, const Vec3& toViewer) {
    PhongTerms t;
    t.nDotL = dot(normal, toLight);
    const Vec3 reflected = 2 * t.nDotL * normal - toLight;
    t.diffuse = std::max(Real(0), t.nDotL);
    t.rDotV = dot(reflected, toViewer);
    return t;
}

PhongTerms PhongMaterial::terms(const Vec3& normal, const Vec3& toLight, const Vec3& toViewer) const {
    PhongTerms t = lobes(normal, toLight, toViewer);
    // pow(0, 0) is 1, the course's (and C's) convention for shininess 0.
    t.specular = std::pow(std::max(Real(0), t.rDotV), shininess);
    return t;
}

bool PhongMaterial::specularIsZero(Real cosine) const {
    // pow(0, s) is +0 for s > 0; for s >= 0 and a cosine in [0, 1] it lies in
    // [0, 1], so a black specular colour makes the term 0 as well. (Its sign
    // may differ from the product's, but a colour sums its lights from +0,
    // where +0 and -0 give the same.)
    if (cosine == 0 && shininess > 0) return true;
    return specularColor == Vec3{} && shininess >= 0 && cosine <= 1;
}

Vec3 PhongMaterial::shade(const Vec3& normal, const Vec3& toLight, const Vec3& toViewer,
                          const Vec3& lightColor) const {
    const PhongTerms t = lobes(normal, toLight, toViewer);
    const Real cosine = std::max(Real(0), t.rDotV);
    // The pow is most of a light's cost: it is left out where it gives 0.
    if (specularIsZero(cosine)) return lightColor * (diffuseColor * t.diffuse);
    return lightColor * (diffuseColor * t.diffuse + specularColor * std::pow(cosine, shininess));
}

}  // namespace raycast
