#include "raycast/material.h"

#include <algorithm>
#include <cmath>

namespace raycast {

Vec3 PhongMaterial::shade(const Vec3& normal, const Vec3& toLight, const Vec3& toViewer,
                          const Vec3& lightColor) const {
    const Real nDotL = dot(normal, toLight);
    const Vec3 reflected = 2 * nDotL * normal - toLight;
    const Real diffuse = std::max(Real(0), nDotL);
    // pow(0, 0) is 1, the course's (and C's) convention for shininess 0.
    const Real specular = std::pow(std::max(Real(0), dot(reflected, toViewer)), shininess);
    return lightColor * (diffuseColor * diffuse + specularColor * specular);
}

}  // namespace raycast
