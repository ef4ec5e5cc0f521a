#pragma once
#include <algorithm>
#include <cmath>
#include <limits>

#include "raycast/core/real.h"

namespace raycast {

// Points, directions, normals and colours all share this value type.
struct Vec3 {
    Real x = 0, y = 0, z = 0;

    constexpr Vec3() = default;
    constexpr Vec3(Real x_, Real y_, Real z_) : x(x_), y(y_), z(z_) {}

    constexpr Real operator[](int axis) const { return axis == 0 ? x : (axis == 1 ? y : z); }
    constexpr Vec3 operator-() const { return {-x, -y, -z}; }
    constexpr Vec3& operator+=(const Vec3& o) { x += o.x; y += o.y; z += o.z; return *this; }
};

constexpr Vec3 operator+(const Vec3& a, const Vec3& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
constexpr Vec3 operator-(const Vec3& a, const Vec3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
// Componentwise product: colour times colour.
constexpr Vec3 operator*(const Vec3& a, const Vec3& b) { return {a.x * b.x, a.y * b.y, a.z * b.z}; }
constexpr Vec3 operator*(const Vec3& a, Real s) { return {a.x * s, a.y * s, a.z * s}; }
constexpr Vec3 operator*(Real s, const Vec3& a) { return a * s; }
constexpr Vec3 operator/(const Vec3& a, Real s) { return {a.x / s, a.y / s, a.z / s}; }
constexpr bool operator==(const Vec3& a, const Vec3& b) { return a.x == b.x && a.y == b.y && a.z == b.z; }

constexpr Real dot(const Vec3& a, const Vec3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
constexpr Vec3 cross(const Vec3& a, const Vec3& b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline Vec3 absOf(const Vec3& a) { return {std::abs(a.x), std::abs(a.y), std::abs(a.z)}; }
inline Real maxMagnitudeOf(const Vec3& a) { return std::max({std::abs(a.x), std::abs(a.y), std::abs(a.z)}); }
inline Real length(const Vec3& a) { return std::sqrt(dot(a, a)); }
// a / |a|. When |a|^2 would overflow or underflow (components beyond about
// 1e154 or below 1e-154 in double), a is first scaled by its largest
// component, so the direction survives at any scale; otherwise the plain
// formula, so that ordinary results keep their last bit.
inline Vec3 normalize(const Vec3& a) {
    const Real squared = dot(a, a);
    if (squared >= std::numeric_limits<Real>::min() && squared <= std::numeric_limits<Real>::max())
        return a / std::sqrt(squared);
    const Real largest = maxMagnitudeOf(a);
    if (!(largest > 0) || !std::isfinite(largest)) return a / std::sqrt(squared);  // zero or not finite: as is
    const Vec3 scaled = a / largest;
    return scaled / std::sqrt(dot(scaled, scaled));
}
inline bool isFinite(const Vec3& a) { return std::isfinite(a.x) && std::isfinite(a.y) && std::isfinite(a.z); }

}  // namespace raycast
