#pragma once
// Floating-point error bounds, after pbrt-v4 (Pharr, Jakob, Humphreys,
// "Physically Based Rendering", 4th ed., section 6.8): gamma(n) bounds the
// relative error of n chained roundings, and boxes are rounded outward when
// stored in lower precision, so that acceleration structures only ever cull
// what exact arithmetic would cull.

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>

#include "raycast/core/vec3.h"

namespace raycast {

inline constexpr Real gamma(int n) {
    constexpr Real unitRoundoff = std::numeric_limits<Real>::epsilon() / 2;
    return (n * unitRoundoff) / (1 - n * unitRoundoff);
}

// gamma(n) for arithmetic in float, whatever Real is.
inline constexpr float gammaFloat(int n) {
    constexpr float unitRoundoff = std::numeric_limits<float>::epsilon() / 2;
    return (n * unitRoundoff) / (1 - n * unitRoundoff);
}

// The neighbours of a float, by its bits (pbrt-v4's NextFloatUp/Down), as
// std::nextafter is a library call too slow for every ray.
inline float nextFloatUp(float f) {
    if (std::isinf(f) && f > 0) return f;
    if (f == -0.0f) f = 0.0f;
    std::uint32_t bits = std::bit_cast<std::uint32_t>(f);
    bits = f >= 0 ? bits + 1 : bits - 1;
    return std::bit_cast<float>(bits);
}
inline float nextFloatDown(float f) {
    if (std::isinf(f) && f < 0) return f;
    if (f == 0.0f) f = -0.0f;
    std::uint32_t bits = std::bit_cast<std::uint32_t>(f);
    bits = f > 0 ? bits - 1 : bits + 1;
    return std::bit_cast<float>(bits);
}

// The largest float not above x, one ulp lower still: a box corner stored this
// way lies strictly outside the exact one (and its rounding error in Real).
// Computed without branches (whether rounding went up is a coin toss per
// coordinate, and mispredicted branches were most of the BVH's set-up): the
// float's bits mapped to an integer that counts floats in order (+0 and -0
// both 0), stepped one or two floats, mapped back. The same floats, to the
// sign of zero, as nextFloatDown/Up applied once or twice; infinities stay.
inline std::int32_t floatOrder(float f) {
    const auto bits = std::bit_cast<std::int32_t>(f);
    return bits >= 0 ? bits : std::numeric_limits<std::int32_t>::min() - bits;
}
inline float floatAtOrder(std::int32_t order) {
    return std::bit_cast<float>(order >= 0 ? order : std::numeric_limits<std::int32_t>::min() - order);
}
inline float floatBelow(Real x) {
    const auto f = static_cast<float>(x);
    const std::int32_t steps = 1 + (f > x);
    const std::int32_t lowest = floatOrder(-std::numeric_limits<float>::infinity());
    const std::int32_t order = floatOrder(f);
    return floatAtOrder(order - steps < lowest ? lowest : order - steps);
}
inline float floatAbove(Real x) {
    const auto f = static_cast<float>(x);
    const std::int32_t steps = 1 + (f < x);
    const std::int32_t highest = floatOrder(std::numeric_limits<float>::infinity());
    const std::int32_t order = floatOrder(f) + steps;
    // Zero reached from below is -0, as nextFloatUp(-denorm_min) gives.
    return order == 0 ? -0.0f : floatAtOrder(order > highest ? highest : order);
}

// The next Real above t: bounds an inclusive search (t' <= t) with the
// strict one (t' < bound) that the intersection routines take.
// Only used on hit distances, which are positive and finite.
inline Real nextUp(Real t) {
    using Bits = std::conditional_t<sizeof(Real) == 8, std::uint64_t, std::uint32_t>;
    return t > 0 && std::isfinite(t) ? std::bit_cast<Real>(std::bit_cast<Bits>(t) + 1)
                                     : std::nextafter(t, std::numeric_limits<Real>::infinity());
}

// a times the power of two that brings its largest component into [1, 2);
// zero and non-finite vectors as they are. Scaling by a power of two is
// exact (short of the denormal range), so that a predicate computed on the
// result decides as on a, without overflow or underflow of its products: the
// scaling step of Blue's norm ("A Portable Fortran Program to Find the
// Euclidean Norm of a Vector", ACM TOMS 4(1), 1978), by powers of two.
inline Vec3 scaledToUnitRange(const Vec3& a) {
    const Real largest = maxMagnitudeOf(a);
    if (!(largest > 0) || !std::isfinite(largest)) return a;
    const int exponent = std::ilogb(largest);
    return {std::scalbn(a.x, -exponent), std::scalbn(a.y, -exponent), std::scalbn(a.z, -exponent)};
}

// a times 2^exponent, component by component: exact short of the denormal range.
inline Vec3 scaledByPowerOfTwo(const Vec3& a, int exponent) {
    return {std::scalbn(a.x, exponent), std::scalbn(a.y, exponent), std::scalbn(a.z, exponent)};
}

// Whether a triangle's edges a and b span no area: their cross product is zero,
// and stays zero with both edges scaled into [1, 2) (an edge of 1e-170 has
// products that underflow to zero, yet spans an area).
inline bool spansNoArea(const Vec3& a, const Vec3& b) {
    return cross(a, b) == Vec3{} && cross(scaledToUnitRange(a), scaledToUnitRange(b)) == Vec3{};
}

// Triangles are tested in their own space (Woop et al.'s test, intersect.h),
// where the products reach the third power of the distances from the ray's
// origin, divided by the ray's largest component. Coordinates of magnitude
// within 2^-kCoordinateExponentLimit .. 2^kCoordinateExponentLimit (a quarter
// of Real's exponent range: 1e+-77 in double, 4e9 and 2e-10 in float) keep
// those products normal numbers, with room left for a camera far off. A mesh
// or triangle whose coordinates lie beyond is held scaled by the power of two
// 2^-rangeExponentOf(largest), which brings them into [0.5, 1), under a scale
// by 2^rangeExponentOf(largest) (exact, so every t and normal is the one an
// unbounded exponent would give); 0 within the limits, for zero and for
// non-finite values, and never so far out that 2^e or 2^-e overflows.
inline constexpr int kCoordinateExponentLimit = std::numeric_limits<Real>::max_exponent / 4;
inline int rangeExponentOf(Real largest) {
    if (!(largest > 0) || !std::isfinite(largest)) return 0;
    int exponent = 0;
    std::frexp(largest, &exponent);
    if (exponent <= kCoordinateExponentLimit && exponent >= -kCoordinateExponentLimit) return 0;
    // At the ends of the range, into [0.5, 2) or so: 2^e and 2^-e must both
    // be numbers (2^1024 is not).
    constexpr int most = std::numeric_limits<Real>::max_exponent - 1;
    return std::clamp(exponent, -most, most);
}

// True when a and b are parallel (or one is zero) up to the rounding of their
// components: each component of a x b carries an error of at most
// gamma(2) (|a_i b_j| + |a_j b_i|), and decimal input adds one rounding per
// number, so |a x b| <= gamma(6) |a| |b| cannot tell them from parallel.
// Both are scaled first, so that vectors of any finite size are judged by
// their directions (1e308 1e308 -1e308 as 1 1 -1, 1e-320 0 0 as 1 0 0); a
// component that the scaling takes below the normal range moves by at most
// half the smallest denormal, the largest being at least 1: far inside the bound.
inline bool parallelWithinRounding(const Vec3& a, const Vec3& b) {
    const Vec3 sa = scaledToUnitRange(a), sb = scaledToUnitRange(b);
    return length(cross(sa, sb)) <= gamma(6) * length(sa) * length(sb);
}

}  // namespace raycast
