#pragma once
#include "raycast/core/power.h"
#include "raycast/core/vec3.h"
#include "raycast/core/vec3_lanes.h"

namespace raycast {

// The scalar factors of the Phong formula for one light, as shade() uses
// them: for one ray (T = Real, PhongTerms) or a register of rays (RealLanes).
template <typename T>
struct BasicPhongTerms {
    T nDotL{};
    T diffuse{};  // max(0, N.L)
    T rDotV{};
    T specular{};  // max(0, R.V)^shininess
};
using PhongTerms = BasicPhongTerms<Real>;

// The terms but the specular factor, R = 2 (N.L) N - L; V is Vec3 or Vec3Lanes.
template <typename V, typename T = decltype(V{}.x)>
BasicPhongTerms<T> phongLobes(const V& normal, const V& toLight, const V& toViewer) {
    BasicPhongTerms<T> t;
    t.nDotL = dot(normal, toLight);
    const V reflected = Real(2) * t.nDotL * normal - toLight;
    t.diffuse = larger(T{}, t.nDotL);
    t.rDotV = dot(reflected, toViewer);
    return t;
}

// Where the specular term is 0 for certain, for this max(0, R.V) and material:
// pow(0, s) is +0 for s > 0; for s >= 0 and a cosine in [0, 1] it lies in
// [0, 1], so a black specular colour makes the term 0 as well. (Its sign may
// differ from the product's, but a colour sums its lights from +0, where +0
// and -0 give the same.)
template <typename V, typename T>
auto specularIsZero(const T& cosine, const T& shininess, const V& specularColor) {
    return (cosine == 0 && shininess > 0) ||
           (specularColor.x == 0 && specularColor.y == 0 && specularColor.z == 0 && shininess >= 0 && cosine <= 1);
}

// lightColor * (kd max(0, N.L) + ks max(0, R.V)^shininess): the course's
// formula for one light, with no ambient term and no gating of the specular
// lobe by N.L; all vectors unit length, toViewer is -ray direction. Written
// once for one ray (V = Vec3) and for a register of rays, each lane with its
// own material; the pow is taken only in the lanes of `lit` where the term
// can be nonzero (it is most of a light's cost).
template <typename V, typename T>
V phongTerm(const V& kd, const V& ks, const T& shininess, const V& normal, const V& toLight, const V& toViewer,
            const V& lightColor, unsigned lit) {
    const BasicPhongTerms<T> t = phongLobes(normal, toLight, toViewer);
    const T cosine = larger(T{}, t.rDotV);
    const auto zero = specularIsZero(cosine, shininess, ks);
    const T specular = powerIn(lit & ~laneBitsOf(zero), cosine, shininess);
    const V diffuse = kd * t.diffuse;
    return lightColor * select(zero, diffuse, diffuse + ks * specular);
}

// The course's Phong material; defaults are those of a field the scene omits.
struct PhongMaterial {
    Vec3 diffuseColor{1, 1, 1};
    Vec3 specularColor{0, 0, 0};
    Real shininess = 0;

    // phongTerm() with this material's colours, for one ray.
    Vec3 shade(const Vec3& normal, const Vec3& toLight, const Vec3& toViewer, const Vec3& lightColor) const;
    // The factors shade() weighs the colours with (`raycast explain` prints them).
    PhongTerms terms(const Vec3& normal, const Vec3& toLight, const Vec3& toViewer) const;
};

}  // namespace raycast
