#pragma once
#include <algorithm>
#include <cmath>
#include <limits>

#include "raycast/core/mat4.h"
#include "raycast/core/robust.h"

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
    // The box around the eight transformed corners, each grown by the
    // rounding of its transform, gamma(3) (|m_i0 x| + |m_i1 y| + |m_i2 z| +
    // |m_i3|) per component (pbrt-v4, section 6.8.6), twice over: the rays
    // reach the object through the inverse matrix, rounded as much again.
    // A box that culls rays must not miss one the object's own test hits.
    Bounds3 transformed(const Mat4& m) const {
        Bounds3 out;
        for (int corner = 0; corner < 8; ++corner) {
            const Vec3 p{corner & 1 ? hi.x : lo.x, corner & 2 ? hi.y : lo.y, corner & 4 ? hi.z : lo.z};
            const Vec3 q = m.transformPoint(p);
            const auto error = [&](int i) {
                return 2 * gamma(3) *
                       (std::abs(m.m[i][0] * p.x) + std::abs(m.m[i][1] * p.y) + std::abs(m.m[i][2] * p.z) +
                        std::abs(m.m[i][3]));
            };
            const Vec3 slack{error(0), error(1), error(2)};
            out.extend(q - slack);
            out.extend(q + slack);
        }
        return out;
    }
};

}  // namespace raycast
