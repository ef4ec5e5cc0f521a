#pragma once
// The robust ray/primitive numerics, in one place. Each routine reports the
// nearest parameter t with 0 < t < tMax, or false. Rays need not be unit length.

#include <cmath>
#include <utility>

#include "raycast/ray.h"

namespace raycast {

// Sphere: the quadratic solved as in "Precision Improvements for Ray/Sphere
// Intersection" (Haines et al., Ray Tracing Gems, 2019, ch. 7): the discriminant
// from the distance of the centre to the ray (no cancellation of two large
// squares), and the roots from the cancellation-free pair q/a, c/q.
// A tangent ray (discriminant exactly zero) counts as a hit.
inline bool intersectSphere(const Ray& ray, const Vec3& center, Real radius, Real tMax, Real& t) {
    const Vec3 f = ray.origin - center;
    const Real a = dot(ray.direction, ray.direction);
    const Real b = dot(f, ray.direction);  // half the textbook b
    const Vec3 closest = f - ray.direction * (b / a);
    const Real discriminant = a * (radius * radius - dot(closest, closest));
    if (discriminant < 0) return false;
    const Real q = -(b + std::copysign(std::sqrt(discriminant), b));
    const Real c = dot(f, f) - radius * radius;
    Real t0 = q / a;
    Real t1 = q != 0 ? c / q : t0;
    if (t0 > t1) std::swap(t0, t1);
    const Real nearest = t0 > 0 ? t0 : t1;
    if (!(nearest > 0 && nearest < tMax)) return false;
    t = nearest;
    return true;
}

// Watertight ray/triangle test of Woop, Benthin and Wald, "Watertight
// Ray/Triangle Intersection", JCGT 2(1), 2013: the vertices are sheared into a
// frame where the ray is the +z axis, so the edge functions of two triangles
// sharing an edge are computed from the same numbers and a ray through the edge
// hits at least one of them. Edge functions of exactly zero count as inside.
// Degenerate (zero projected area) triangles are never hit.
inline bool intersectTriangle(const Ray& ray, const Vec3& v0, const Vec3& v1, const Vec3& v2, Real tMax, Real& t) {
    const Vec3& d = ray.direction;
    const Real ax = std::abs(d.x), ay = std::abs(d.y), az = std::abs(d.z);
    int kz = ax > ay ? (ax > az ? 0 : 2) : (ay > az ? 1 : 2);
    int kx = kz == 2 ? 0 : kz + 1;
    int ky = kx == 2 ? 0 : kx + 1;
    if (d[kz] < 0) std::swap(kx, ky);  // keep the winding, hence the sign of det
    const Real sz = 1 / d[kz];
    const Real sx = d[kx] * sz, sy = d[ky] * sz;

    const Vec3 a = v0 - ray.origin, b = v1 - ray.origin, c = v2 - ray.origin;
    const Real axs = a[kx] - sx * a[kz], ays = a[ky] - sy * a[kz];
    const Real bxs = b[kx] - sx * b[kz], bys = b[ky] - sy * b[kz];
    const Real cxs = c[kx] - sx * c[kz], cys = c[ky] - sy * c[kz];

    const Real u = cxs * bys - cys * bxs;
    const Real v = axs * cys - ays * cxs;
    const Real w = bxs * ays - bys * axs;
    if ((u < 0 || v < 0 || w < 0) && (u > 0 || v > 0 || w > 0)) return false;
    const Real det = u + v + w;
    if (det == 0) return false;

    const Real tScaled = (u * a[kz] + v * b[kz] + w * c[kz]) * sz;
    const Real hitT = tScaled / det;
    if (!(hitT > 0 && hitT < tMax)) return false;
    t = hitT;
    return true;
}

}  // namespace raycast
