#pragma once
// The robust ray/primitive numerics, in one place. Each routine reports the
// nearest parameter t with 0 < t < tMax, or false. Rays need not be unit length.

#include <array>
#include <bit>
#include <cmath>
#include <algorithm>
#include <type_traits>
#include <utility>

#include "raycast/core/lanes.h"
#include "raycast/core/ray.h"
#include "raycast/core/robust.h"
#include "raycast/core/vec3_lanes.h"

namespace raycast {

namespace sphere_detail {

// The quadratic solved as in "Precision Improvements for Ray/Sphere
// Intersection" (Haines et al., Ray Tracing Gems, 2019, ch. 7): the
// discriminant from the distance of the centre to the ray (no cancellation
// of two large squares), and the roots from the cancellation-free pair q/a,
// c/q. A tangent ray (discriminant exactly zero) counts as a hit. For one
// ray (R = Real, components as arrays) or lanes of rays (R = RealLanes), the
// same operations in the same order, so the same bits. `f` is the origin
// minus the centre.
template <typename R>
auto solve(const std::array<R, 3>& f, const std::array<R, 3>& direction, Real radius, R& t) {
    const R fx = f[0], fy = f[1], fz = f[2];
    const R dx = direction[0], dy = direction[1], dz = direction[2];
    const R a = dx * dx + dy * dy + dz * dz;
    const R b = fx * dx + fy * dy + fz * dz;  // half the textbook b
    const R along = b / a;
    const R cx = fx - dx * along, cy = fy - dy * along, cz = fz - dz * along;  // the closest point
    const R discriminant = a * (radius * radius - (cx * cx + cy * cy + cz * cz));
    const R q = -(b + withSignOf(squareRootOf(discriminant), b));
    const R c = (fx * fx + fy * fy + fz * fz) - radius * radius;
    const R first = q / a;
    const R second = select(q != 0, c / q, first);
    const auto swapped = first > second;
    const R t0 = select(swapped, second, first), t1 = select(swapped, first, second);
    t = select(t0 > 0, t0, t1);
    return (discriminant >= 0) & (t > 0);  // (a NaN discriminant gives a NaN t)
}

// The test's products reach the fourth power of its lengths (a times the
// squared distance): lengths within these bounds keep every one of them a
// normal number, and the test is exact as written.
inline constexpr Real kLeastLength = std::is_same_v<Real, double> ? Real(0x1p-240) : Real(0x1p-24);
inline constexpr Real kMostLength = std::is_same_v<Real, double> ? Real(0x1p240) : Real(0x1p24);

// One ray whose centre distance, radius or direction lies outside them (a
// sphere 1e-163 across, where the squares are 0 and every ray is tangent; one
// 1e154 away, where they overflow): the lengths, and apart from them the
// direction, are scaled by powers of two, which is exact, and t is scaled
// back: the t an unbounded exponent would give.
inline bool solveScaled(const std::array<Real, 3>& f, const std::array<Real, 3>& direction, Real radius,
                        Real& t) {
    const Real length = larger(largestMagnitude(f[0], f[1], f[2]), radius);
    const Real speed = largestMagnitude(direction[0], direction[1], direction[2]);
    if (!(length > 0) || !(speed > 0) || !std::isfinite(length) || !std::isfinite(speed)) return solve(f, direction, radius, t);
    int lengthExponent = 0, speedExponent = 0;
    std::frexp(length, &lengthExponent);
    std::frexp(speed, &speedExponent);
    const auto scaled = [](const std::array<Real, 3>& v, int e) {
        return std::array<Real, 3>{std::ldexp(v[0], -e), std::ldexp(v[1], -e), std::ldexp(v[2], -e)};
    };
    Real tScaled = 0;
    const bool hit = solve(scaled(f, lengthExponent), scaled(direction, speedExponent),
                           std::ldexp(radius, -lengthExponent), tScaled);
    t = std::ldexp(tScaled, lengthExponent - speedExponent);
    return hit && t > 0;
}

}  // namespace sphere_detail

// Sphere: sphere_detail::solve, at a power-of-two scale where the lengths
// would leave the range in which it is exact (rare: in every lane of an
// ordinary frame the plain test alone runs).
template <typename R>
auto intersectSphere(const std::array<R, 3>& origin, const std::array<R, 3>& direction, const Vec3& center,
                     Real radius, R tMax, R& t) {
    namespace d = sphere_detail;
    const std::array<R, 3> f{origin[0] - center.x, origin[1] - center.y, origin[2] - center.z};
    const R length = larger(largestMagnitude(f[0], f[1], f[2]), R{} + radius);
    const R speed = largestMagnitude(direction[0], direction[1], direction[2]);
    const auto inRange = (length >= d::kLeastLength) & (length <= d::kMostLength) & (speed >= d::kLeastLength) &
                         (speed <= d::kMostLength);
    auto hit = d::solve(f, direction, radius, t);
    if constexpr (std::is_same_v<R, Real>) {
        if (!inRange) hit = d::solveScaled(f, direction, radius, t);
    } else {
        for (unsigned rest = laneBitsOf(~inRange); rest != 0; rest &= rest - 1) {
            const int l = std::countr_zero(rest);
            Real laneT = 0;
            hit[l] = d::solveScaled({f[0][l], f[1][l], f[2][l]}, {direction[0][l], direction[1][l], direction[2][l]},
                                    radius, laneT)
                         ? -1
                         : 0;
            t[l] = laneT;
        }
    }
    return hit & (t < tMax);
}

// Plane dot(normal, x) = offset, for one ray (R = Real, components as
// arrays) or lanes of rays (R = RealLanes): t = (offset - n.o) / n.d, met
// where the ray is not parallel (n.d != 0) and 0 < t < tMax.
template <typename R>
auto intersectPlane(const std::array<R, 3>& origin, const std::array<R, 3>& direction, const Vec3& normal,
                    Real offset, R tMax, R& t) {
    const R denominator = normal.x * direction[0] + normal.y * direction[1] + normal.z * direction[2];
    t = (offset - (normal.x * origin[0] + normal.y * origin[1] + normal.z * origin[2])) / denominator;
    return (denominator != 0) & (t > 0) & (t < tMax);
}

// Watertight ray/triangle test of Woop, Benthin and Wald, "Watertight
// Ray/Triangle Intersection", JCGT 2(1), 2013: the vertices are sheared into a
// frame where the ray is the +z axis, so the edge functions of two triangles
// sharing an edge are computed from the same numbers and a ray through the edge
// hits at least one of them. Edge functions of exactly zero count as inside.
// Degenerate (zero projected area) triangles are never hit.
//
// The shear depends on the ray only, so it is set up once per ray (the
// paper's split): WatertightRay, then intersectTriangle per triangle. The
// axis permutation is a template parameter, so the per-triangle code reads
// fixed components; `permutation()` selects it, and every way of calling gives
// the same bits.
struct WatertightRay {
    int kx = 0, ky = 1, kz = 2;  // the axes that become x, y and z (z: the largest |d|)
    Real sx = 0, sy = 0, sz = 0;

    WatertightRay() = default;
    explicit WatertightRay(const Vec3& d) {
        const Real ax = std::abs(d.x), ay = std::abs(d.y), az = std::abs(d.z);
        kz = ax > ay ? (ax > az ? 0 : 2) : (ay > az ? 1 : 2);
        kx = kz == 2 ? 0 : kz + 1;
        ky = kx == 2 ? 0 : kx + 1;
        if (d[kz] < 0) std::swap(kx, ky);  // keep the winding, hence the sign of det
        sz = 1 / d[kz];
        sx = d[kx] * sz;
        sy = d[ky] * sz;
    }
    // 0..5: kz times 2, plus 1 when x and y were swapped.
    int permutation() const { return 2 * kz + (kx != (kz == 2 ? 0 : kz + 1)); }
};

// The test itself, for one ray and one triangle (R = Real, a bool result), for
// the rays of a packet that share one permutation against one triangle (R =
// RealLanes, V = Vec3, a lane mask), or for one ray against triangles side by
// side (R = RealLanes holding the ray's values in every lane, V =
// VertexLanes): the same expressions, so every lane gets the bits the ray and
// the triangle would get alone. `origin` and the shear (sx, sy, sz) are the
// rays'; `t` is set where the result is.
template <int Kx, int Ky, int Kz, typename R, typename V>
inline auto intersectTriangleSheared(const R (&origin)[3], R sx, R sy, R sz, const V& v0, const V& v1, const V& v2,
                                     R tMax, R& t) {
    const R az = v0[Kz] - origin[Kz], bz = v1[Kz] - origin[Kz], cz = v2[Kz] - origin[Kz];
    const R axs = (v0[Kx] - origin[Kx]) - sx * az, ays = (v0[Ky] - origin[Ky]) - sy * az;
    const R bxs = (v1[Kx] - origin[Kx]) - sx * bz, bys = (v1[Ky] - origin[Ky]) - sy * bz;
    const R cxs = (v2[Kx] - origin[Kx]) - sx * cz, cys = (v2[Ky] - origin[Ky]) - sy * cz;

    const R u = cxs * bys - cys * bxs;
    const R v = axs * cys - ays * cxs;
    const R w = bxs * ays - bys * axs;
    // (| and &: one mask per lane; a single ray returns as early as ever.)
    auto hit = !(((u < 0) | (v < 0) | (w < 0)) & ((u > 0) | (v > 0) | (w > 0)));
    if (noLane(hit)) return hit;
    const R det = u + v + w;
    hit = hit & (det != 0);
    if (noLane(hit)) return hit;

    const R tScaled = (u * az + v * bz + w * cz) * sz;
    const R hitT = tScaled / det;
    hit = hit & (hitT > 0) & (hitT < tMax);
    if (noLane(hit)) return hit;
    // Only a t that is certainly positive counts: pbrt-v4's conservative bound
    // on the rounding error of t (Pharr, Jakob and Humphreys, "Physically Based
    // Rendering", 4th ed., section 6.8.7). It also rejects rays lying in the
    // triangle's plane: their u, v, w and det are rounding noise, and so is t
    // (which could otherwise land anywhere on the ray, outside the triangle).
    // (pbrt bounds the error of the sheared x = x - sx z and y with the scaled
    // z, which is close to |sx z| only for unit directions; rays here keep
    // their length in object space. The bound before pbrt's relaxation,
    // |sx| times the vertex z, stands there: under a strongly non-uniform
    // Scale a ray's sx or sy is tiny, and the vertex z alone would make the
    // bound as large as the sheared y itself and refuse true hits.)
    const R maxVertexZ = largestMagnitude(az, bz, cz);
    const R maxZ = maxVertexZ * magnitudeOf(sz);
    const R maxX = largestMagnitude(axs, bxs, cxs);
    const R maxY = largestMagnitude(ays, bys, cys);
    const R deltaZ = gamma(3) * maxZ;
    const R deltaX = gamma(5) * (maxX + magnitudeOf(sx) * maxVertexZ);
    const R deltaY = gamma(5) * (maxY + magnitudeOf(sy) * maxVertexZ);
    const R deltaE = 2 * (gamma(2) * maxX * maxY + deltaY * maxX + deltaX * maxY);
    const R maxE = largestMagnitude(u, v, w);
    const R deltaT = 3 * (gamma(3) * maxE * maxZ + deltaE * maxZ + deltaZ * maxE) / magnitudeOf(det);
    hit = hit & (hitT > deltaT);
    t = select(hit, hitT, t);
    return hit;
}

template <int Kx, int Ky, int Kz>
inline bool intersectTriangle(const Ray& ray, const WatertightRay& shear, const Vec3& v0, const Vec3& v1,
                              const Vec3& v2, Real tMax, Real& t) {
    const Real origin[3] = {ray.origin.x, ray.origin.y, ray.origin.z};
    return intersectTriangleSheared<Kx, Ky, Kz>(origin, shear.sx, shear.sy, shear.sz, v0, v1, v2, tMax, t);
}

// Calls body.template operator()<Kx, Ky, Kz>() for the ray's permutation: one
// switch per call, so that loops inside `body` run with fixed axes.
template <typename Body>
inline decltype(auto) withPermutation(int permutation, Body&& body) {
    switch (permutation) {
        case 0: return body.template operator()<1, 2, 0>();
        case 1: return body.template operator()<2, 1, 0>();
        case 2: return body.template operator()<2, 0, 1>();
        case 3: return body.template operator()<0, 2, 1>();
        case 4: return body.template operator()<0, 1, 2>();
        default: return body.template operator()<1, 0, 2>();
    }
}
template <typename Body>
inline decltype(auto) withPermutation(const WatertightRay& shear, Body&& body) {
    return withPermutation(shear.permutation(), std::forward<Body>(body));
}

// The single-triangle form, shear and all.
inline bool intersectTriangle(const Ray& ray, const Vec3& v0, const Vec3& v1, const Vec3& v2, Real tMax, Real& t) {
    const WatertightRay shear(ray.direction);
    return withPermutation(shear, [&]<int Kx, int Ky, int Kz>() {
        return intersectTriangle<Kx, Ky, Kz>(ray, shear, v0, v1, v2, tMax, t);
    });
}

}  // namespace raycast
