#include "raycast/core/frustum.h"

namespace raycast {

namespace {

// The interval of (h.(p - apex) / c) over a point p within `spread` of
// `corner` per axis, with c = w.(p - apex), or none unless c > 0 for all of
// them. Each coordinate v.(p - apex) is computed with a difference, three
// products and two sums: off by at most gamma(4) sum |v_i| |p_i - apex_i|
// (pbrt-v4, section 6.8), and the spread adds sum |v_i| spread_i; the bound
// is taken as gamma(8) of the magnitudes, twice the rounding, so that its own
// rounding is covered too, and the smallest normal more for products that
// underflow. A division and a sum more are covered by widening
// the ends by gamma(4) of themselves, and by the smallest normal where they
// are so small that a quotient could underflow.
struct Quotients {
    Real lo, hi;
};

Real coordinateBound(const Vec3& v, const Vec3& corner, const Vec3& spread, const Vec3& apex) {
    Real spreadSum = 0, magnitude = 0;
    for (int i = 0; i < 3; ++i) {
        spreadSum += std::abs(v[i]) * spread[i];
        magnitude += std::abs(v[i]) * (std::abs(corner[i]) + std::abs(apex[i]) + 2 * spread[i]);
    }
    return spreadSum + gamma(8) * magnitude + std::numeric_limits<Real>::min();
}

Real widenDown(Real x) { return x - gamma(4) * std::abs(x) - std::numeric_limits<Real>::min(); }
Real widenUp(Real x) { return x + gamma(4) * std::abs(x) + std::numeric_limits<Real>::min(); }

// The window of the points within `spread` of `corner`, none unless the
// whole of it lies in front (NaN, from infinite coordinates, fails that).
std::optional<ImageWindow> cornerWindow(const PinholeFrame& frame, const Vec3& corner, const Vec3& spread) {
    const Vec3 d = corner - frame.apex;
    const Real c = dot(frame.w, d), cBound = coordinateBound(frame.w, corner, spread, frame.apex);
    const Real cLo = c - cBound, cHi = c + cBound;
    if (!(cLo > 0)) return std::nullopt;
    const auto quotients = [&](const Vec3& v) {
        const Real a = dot(v, d), bound = coordinateBound(v, corner, spread, frame.apex);
        const Real aLo = a - bound, aHi = a + bound;
        return Quotients{widenDown(aLo / (aLo >= 0 ? cHi : cLo)), widenUp(aHi / (aHi >= 0 ? cLo : cHi))};
    };
    const Quotients a = quotients(frame.h), b = quotients(frame.u);
    if (!(a.lo <= a.hi && b.lo <= b.hi)) return std::nullopt;
    return ImageWindow{a.lo, a.hi, b.lo, b.hi};
}

// The window around those of eight corners (a convex solid in front of the
// apex has its window at its corners: a/c is monotone along any segment).
template <typename CornerAt>
std::optional<ImageWindow> windowOfCorners(const PinholeFrame& frame, const CornerAt& cornerAt) {
    std::optional<ImageWindow> window;
    for (int k = 0; k < 8; ++k) {
        const auto [corner, spread] = cornerAt(k);
        const std::optional<ImageWindow> one = cornerWindow(frame, corner, spread);
        if (!one) return std::nullopt;
        if (!window) {
            window = one;
            continue;
        }
        window = ImageWindow{std::min(window->left, one->left), std::max(window->right, one->right),
                             std::min(window->bottom, one->bottom), std::max(window->top, one->top)};
    }
    return window;
}

struct CornerAndSpread {
    Vec3 corner, spread;
};

}  // namespace

std::optional<ImageWindow> PinholeFrame::windowOf(const Bounds3& box) const {
    if (box.empty()) return std::nullopt;
    return windowOfCorners(*this, [&](int k) {
        return CornerAndSpread{{k & 1 ? box.hi.x : box.lo.x, k & 2 ? box.hi.y : box.lo.y, k & 4 ? box.hi.z : box.lo.z},
                               {}};
    });
}

std::optional<ImageWindow> PinholeFrame::windowOf(const CarriedBox& box) const {
    return windowOfCorners(*this, [&](int k) {
        return CornerAndSpread{{box.x[k], box.y[k], box.z[k]}, {box.sx[k], box.sy[k], box.sz[k]}};
    });
}

}  // namespace raycast
