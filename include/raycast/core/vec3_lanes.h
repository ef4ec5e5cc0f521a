#pragma once
// Vec3 over a register of lanes: kRealLanes points, directions or colours
// side by side, a component a register. Its operations are Vec3's, lane by
// lane and in the same order, so code written once for both (the Phong
// shading) gives every lane the bits one Vec3 would get.
#include <bit>
#include <limits>

#include "raycast/core/lanes.h"
#include "raycast/core/vec3.h"

namespace raycast {

// Triangles side by side, a register's worth: lane j holds triangle j's vertex.
struct VertexLanes {
    RealLanes axis[3];
    const RealLanes& operator[](int a) const { return axis[a]; }
};

struct Vec3Lanes {
    RealLanes x{}, y{}, z{};

    Vec3Lanes() = default;
    Vec3Lanes(const RealLanes& x_, const RealLanes& y_, const RealLanes& z_) : x(x_), y(y_), z(z_) {}
    // `v` in every lane.
    explicit Vec3Lanes(const Vec3& v) : x(RealLanes{} + v.x), y(RealLanes{} + v.y), z(RealLanes{} + v.z) {}

    Vec3 lane(int l) const { return {x[l], y[l], z[l]}; }
    void setLane(int l, const Vec3& v) { x[l] = v.x, y[l] = v.y, z[l] = v.z; }
    Vec3Lanes operator-() const { return {-x, -y, -z}; }
    Vec3Lanes& operator+=(const Vec3Lanes& o) { x += o.x; y += o.y; z += o.z; return *this; }
};

// The lanes whose lane l is the Vec3 laneValue(l), put together in
// registers (lanesOf).
template <typename LaneValue>
Vec3Lanes vec3LanesOf(const LaneValue& laneValue) {
    return {lanesOf([&](int l) { return laneValue(l).x; }), lanesOf([&](int l) { return laneValue(l).y; }),
            lanesOf([&](int l) { return laneValue(l).z; })};
}

inline Vec3Lanes operator+(const Vec3Lanes& a, const Vec3Lanes& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline Vec3Lanes operator-(const Vec3Lanes& a, const Vec3Lanes& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline Vec3Lanes operator*(const Vec3Lanes& a, const Vec3Lanes& b) { return {a.x * b.x, a.y * b.y, a.z * b.z}; }
inline Vec3Lanes operator*(const Vec3Lanes& a, const RealLanes& s) { return {a.x * s, a.y * s, a.z * s}; }
inline Vec3Lanes operator*(const RealLanes& s, const Vec3Lanes& a) { return a * s; }
inline Vec3Lanes operator/(const Vec3Lanes& a, const RealLanes& s) { return {a.x / s, a.y / s, a.z / s}; }
inline RealLanes dot(const Vec3Lanes& a, const Vec3Lanes& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }

// `yes` in the lanes of `flag`, `no` elsewhere (for one Vec3: by a bool).
inline Vec3 select(bool flag, const Vec3& yes, const Vec3& no) { return flag ? yes : no; }
inline Vec3Lanes select(MaskLanes flag, const Vec3Lanes& yes, const Vec3Lanes& no) {
    return {flag ? yes.x : no.x, flag ? yes.y : no.y, flag ? yes.z : no.z};
}

// normalize() lane by lane: the plain formula where |a|^2 is a normal number
// (every lane of an ordinary frame), normalize() itself in the lanes where it
// scales first.
inline Vec3Lanes normalize(const Vec3Lanes& a) {
    const RealLanes squared = dot(a, a);
    Vec3Lanes unit = a / squareRootOf(squared);
    const MaskLanes plain = squared >= std::numeric_limits<Real>::min() && squared <= std::numeric_limits<Real>::max();
    for (unsigned rest = laneBitsOf(~plain); rest != 0; rest &= rest - 1) {
        const int l = std::countr_zero(rest);
        unit.setLane(l, normalize(a.lane(l)));
    }
    return unit;
}

}  // namespace raycast
