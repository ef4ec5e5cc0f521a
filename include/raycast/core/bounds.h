#pragma once
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "raycast/core/lanes.h"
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

// A box carried through affine maps without boxing it again at each step: its
// eight corners where the maps take them, a lane each, with per-component
// bounds on the rounding of getting there (the same bound as
// Bounds3::transformed's, carried through each later map's absolute values).
// Under a rotation it stays the box it was, where Bounds3::transformed grows
// to the box around it.
//
// A triangle is carried the same way, by its three corners (`corners` 3; the
// other lanes repeat the last, so that tests of all eight lanes hold).
struct CarriedBox {
    using Corners = Lanes<Real, 8>;
    Corners x{}, y{}, z{};     // the corners
    Corners sx{}, sy{}, sz{};  // their rounding bounds
    Vec3 reach;                // per axis, the largest 2 |corner| + bound
    int corners = 8;           // the distinct ones, from lane 0

    explicit CarriedBox(const Bounds3& box) {
        for (int c = 0; c < 8; ++c) {
            x[c] = c & 1 ? box.hi.x : box.lo.x;
            y[c] = c & 2 ? box.hi.y : box.lo.y;
            z[c] = c & 4 ? box.hi.z : box.lo.z;
        }
        reach = reachOf(*this);
    }
    CarriedBox(const Vec3& a, const Vec3& b, const Vec3& c) : corners(3) {
        const Vec3* points[3] = {&a, &b, &c};
        for (int k = 0; k < 8; ++k) {
            const Vec3& p = *points[std::min(k, 2)];
            x[k] = p.x, y[k] = p.y, z[k] = p.z;
        }
        reach = reachOf(*this);
    }
    CarriedBox carried(const Mat4& m) const {
        CarriedBox out = *this;
        for (int c = 0; c < 8; ++c) {
            if (c >= corners) {
                const int last = corners - 1;
                out.x[c] = out.x[last], out.y[c] = out.y[last], out.z[c] = out.z[last];
                out.sx[c] = out.sx[last], out.sy[c] = out.sy[last], out.sz[c] = out.sz[last];
                continue;
            }
            const Vec3 p{x[c], y[c], z[c]};
            const auto bound = [&](int i) {
                return std::abs(m.m[i][0]) * sx[c] + std::abs(m.m[i][1]) * sy[c] + std::abs(m.m[i][2]) * sz[c] +
                       2 * gamma(3) *
                           (std::abs(m.m[i][0] * p.x) + std::abs(m.m[i][1] * p.y) + std::abs(m.m[i][2] * p.z) +
                            std::abs(m.m[i][3]));
            };
            const Vec3 q = m.transformPoint(p);
            out.x[c] = q.x, out.y[c] = q.y, out.z[c] = q.z;
            out.sx[c] = bound(0), out.sy[c] = bound(1), out.sz[c] = bound(2);
        }
        out.reach = reachOf(out);
        return out;
    }

private:
    static Vec3 reachOf(const CarriedBox& b) {
        Vec3 r;
        for (int c = 0; c < 8; ++c)
            r = {std::max(r.x, 2 * std::abs(b.x[c]) + b.sx[c]), std::max(r.y, 2 * std::abs(b.y[c]) + b.sy[c]),
                 std::max(r.z, 2 * std::abs(b.z[c]) + b.sz[c])};
        return r;
    }
};

}  // namespace raycast
