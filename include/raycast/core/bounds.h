#pragma once
#include <algorithm>
#include <limits>

#include "raycast/core/mat4.h"

namespace raycast {

// An axis-aligned box; the empty box has lo > hi.
struct Bounds3 {
    Vec3 lo{std::numeric_limits<Real>::infinity(), std::numeric_limits<Real>::infinity(),
            std::numeric_limits<Real>::infinity()};
    Vec3 hi{-std::numeric_limits<Real>::infinity(), -std::numeric_limits<Real>::infinity(),
            -std::numeric_limits<Real>::infinity()};

    void extend(const Vec3& p) {
        lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
        hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
    }
    void extend(const Bounds3& b) {
        extend(b.lo);
        extend(b.hi);
    }
    bool empty() const { return lo.x > hi.x; }
    Vec3 center() const { return (lo + hi) * Real(0.5); }
    // The box around the eight transformed corners.
    Bounds3 transformed(const Mat4& m) const {
        Bounds3 out;
        for (int corner = 0; corner < 8; ++corner)
            out.extend(m.transformPoint({corner & 1 ? hi.x : lo.x, corner & 2 ? hi.y : lo.y, corner & 4 ? hi.z : lo.z}));
        return out;
    }
};

}  // namespace raycast
