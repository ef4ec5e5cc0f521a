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
template <typename R>
struct Interval {
    R lo, hi;
};

// Written once for one corner (R = Real) and for corners side by side (R =
// RealLanes): the same operations, so the same bits lane by lane. What the
// bounds of one corner share: its offset from the apex and, per axis, its
// magnitude terms |corner_i| + |apex_i| + 2 spread_i; without a spread
// (`Spread` false: a triangle's corners) its terms are left out, which
// changes no bit (a sum of zeros added to a positive bound).
template <typename R, bool Spread>
struct CornerTerms {
    R d[3], reach[3], spread[3];

    CornerTerms(const Vec3& apex, const R (&corner)[3], const R (&spreadOf)[3]) {
        for (int i = 0; i < 3; ++i) {
            d[i] = corner[i] - apex[i];
            spread[i] = spreadOf[i];
            reach[i] = Spread ? magnitudeOf(corner[i]) + std::abs(apex[i]) + Real(2) * spread[i]
                              : magnitudeOf(corner[i]) + std::abs(apex[i]);
        }
    }
    // The bound on the rounding of v.(p - apex), with its own rounding.
    R bound(const Vec3& v) const {
        R spreadSum{}, magnitude{};
        for (int i = 0; i < 3; ++i) {
            if constexpr (Spread) spreadSum += std::abs(v[i]) * spread[i];
            magnitude += std::abs(v[i]) * reach[i];
        }
        if constexpr (Spread) return spreadSum + gamma(8) * magnitude + std::numeric_limits<Real>::min();
        return gamma(8) * magnitude + std::numeric_limits<Real>::min();
    }
    R along(const Vec3& v) const { return v.x * d[0] + v.y * d[1] + v.z * d[2]; }
};

template <typename R>
R widenDown(R x) {
    return x - gamma(4) * magnitudeOf(x) - std::numeric_limits<Real>::min();
}
template <typename R>
R widenUp(R x) {
    return x + gamma(4) * magnitudeOf(x) + std::numeric_limits<Real>::min();
}

// The interval of c = w.(p - apex) over the points within the spread of a corner.
template <typename R, bool Spread>
Interval<R> depthInterval(const PinholeFrame& frame, const CornerTerms<R, Spread>& corner) {
    const R c = corner.along(frame.w), cBound = corner.bound(frame.w);
    return {c - cBound, c + cBound};
}

// A window and whether it holds (the corner lies in front for certain).
template <typename R>
struct CornerWindow {
    R left, right, bottom, top;
    decltype(R{} < R{}) valid;
};

// The window of the points within the spread of a corner, valid only where
// the whole of it lies in front (NaN, from infinite coordinates, fails that).
template <typename R, bool Spread>
CornerWindow<R> cornerWindow(const PinholeFrame& frame, const CornerTerms<R, Spread>& corner) {
    const Interval<R> depth = depthInterval(frame, corner);
    const R cLo = depth.lo, cHi = depth.hi;
    const auto quotients = [&](const Vec3& v) {
        const R a = corner.along(v), bound = corner.bound(v);
        const R aLo = a - bound, aHi = a + bound;
        return Interval<R>{widenDown<R>(aLo / select(aLo >= 0, cHi, cLo)),
                           widenUp<R>(aHi / select(aHi >= 0, cLo, cHi))};
    };
    const Interval<R> a = quotients(frame.h), b = quotients(frame.u);
    using Flag = decltype(R{} < R{});
    return {a.lo, a.hi, b.lo, b.hi, Flag((cLo > 0) & (a.lo <= a.hi) & (b.lo <= b.hi))};
}

// The window around those of `corners` corners (a convex solid in front of
// the apex has its window at its corners: a/c is monotone along any segment).
template <typename R, bool Spread, typename CornerAt>
CornerWindow<R> windowOfCorners(const PinholeFrame& frame, int corners, const CornerAt& cornerAt) {
    CornerWindow<R> window{};
    for (int k = 0; k < corners; ++k) {
        R corner[3], spread[3];
        cornerAt(k, corner, spread);
        const CornerWindow<R> one = cornerWindow(frame, CornerTerms<R, Spread>(frame.apex, corner, spread));
        if (k == 0) {
            window = one;
            continue;
        }
        window = {select(one.left < window.left, one.left, window.left),
                  select(window.right < one.right, one.right, window.right),
                  select(one.bottom < window.bottom, one.bottom, window.bottom),
                  select(window.top < one.top, one.top, window.top), decltype(one.valid)(window.valid & one.valid)};
    }
    return window;
}

std::optional<ImageWindow> held(const CornerWindow<Real>& w) {
    if (!w.valid) return std::nullopt;
    return ImageWindow{w.left, w.right, w.bottom, w.top};
}

// The terms of a cross product of magnitudes (a, b >= 0), added.
Vec3 crossMagnitude(const Vec3& a, const Vec3& b) {
    return {a.y * b.z + a.z * b.y, a.z * b.x + a.x * b.z, a.x * b.y + a.y * b.x};
}

// The triple product a.(b x c) as computed, and a bound on how far it lies
// from the exact one of any points within ea, eb and ec of a, b and c (per
// axis): each of its six products a_i b_j c_k moves by at most
// A_i B_j C_k - |a_i b_j c_k| with A = |a| + ea (and B, C alike), so the
// whole by `moved - exact`, those sums; the rounding of the product itself
// and of the bound's own sums (a few products and sums each, pbrt-v4's
// section 6.8) is covered by gamma(24) of `moved`, and the smallest normal
// covers products that underflow.
struct Triple {
    Real value, bound;
};
Triple tripleOf(const Vec3& a, const Vec3& ea, const Vec3& b, const Vec3& eb, const Vec3& c, const Vec3& ec) {
    const Real exact = dot(absOf(a), crossMagnitude(absOf(b), absOf(c)));
    const Real moved = dot(absOf(a) + ea, crossMagnitude(absOf(b) + eb, absOf(c) + ec));
    return {dot(a, cross(b, c)), (moved - exact) + gamma(24) * moved + std::numeric_limits<Real>::min()};
}

}  // namespace

ApexTriangle::ApexTriangle(const Vec3& apex, const CarriedBox& box) : box(box) {
    // The corners from the apex: off by their boxes of rounding and the difference's.
    for (int k = 0; k < 3; ++k) {
        const Vec3 p{box.x[k], box.y[k], box.z[k]};
        corner[k] = p - apex;
        cornerError[k] = Vec3{box.sx[k], box.sy[k], box.sz[k]} + gamma(1) * (absOf(p) + absOf(apex));
    }
    // The rays from the apex that meet the triangle are the positive mixes of
    // its corners: all on the third corner's side of the plane through the
    // apex and the other two, x.(p x q) of that sign.
    for (int e = 0; e < 3; ++e) {
        const int p = e, q = (e + 1) % 3, r = (e + 2) % 3;
        const Triple third = tripleOf(corner[r], cornerError[r], corner[p], cornerError[p], corner[q], cornerError[q]);
        side[e] = !(std::abs(third.value) > third.bound) ? 0 : third.value > 0 ? 1 : -1;
    }
}

bool RayFrustum::mayMeetTriangle(const ApexTriangle& triangle) const {
    if (!sides().mayHold(triangle.box)) return false;
    const auto& [apex, h, u, w] = frame;
    // The region's edges: the directions of its window's corners (its rays
    // are their positive mixes, the window's pad covering the rays'
    // rounding), each off by the rounding of two products and two sums.
    Vec3 edge[4], edgeError[4];
    for (int k = 0; k < 4; ++k) {
        const Real a = k & 1 ? window.right : window.left, b = k & 2 ? window.top : window.bottom;
        edge[k] = h * a + u * b + w;
        edgeError[k] = gamma(3) * (absOf(h * a) + absOf(u * b) + absOf(w));
    }
    const auto& corner = triangle.corner;
    const auto& cornerError = triangle.cornerError;
    for (int e = 0; e < 3; ++e) {
        if (triangle.side[e] == 0) continue;
        const int p = e, q = (e + 1) % 3;
        bool parted = true;
        for (int k = 0; k < 4 && parted; ++k) {
            const Triple at = tripleOf(edge[k], edgeError[k], corner[p], cornerError[p], corner[q], cornerError[q]);
            parted = triangle.side[e] * at.value + at.bound < 0;
        }
        if (parted) return false;
    }
    return true;
}

std::optional<ImageWindow> PinholeFrame::windowOf(const Bounds3& box) const {
    if (box.empty()) return std::nullopt;
    return held(windowOfCorners<Real, false>(*this, 8, [&](int k, Real (&corner)[3], Real (&spread)[3]) {
        for (int a = 0; a < 3; ++a) corner[a] = (k >> a) & 1 ? box.hi[a] : box.lo[a], spread[a] = 0;
    }));
}

std::optional<ImageWindow> PinholeFrame::windowOf(const CarriedBox& box) const {
    return held(windowOfCorners<Real, true>(*this, box.corners, [&](int k, Real (&corner)[3], Real (&spread)[3]) {
        corner[0] = box.x[k], corner[1] = box.y[k], corner[2] = box.z[k];
        spread[0] = box.sx[k], spread[1] = box.sy[k], spread[2] = box.sz[k];
    }));
}

std::optional<ImageWindow> PinholeFrame::windowOf(const Vec3& a, const Vec3& b, const Vec3& c) const {
    const Vec3* corners[3] = {&a, &b, &c};
    return held(windowOfCorners<Real, false>(*this, 3, [&](int k, Real (&corner)[3], Real (&spread)[3]) {
        for (int i = 0; i < 3; ++i) corner[i] = (*corners[k])[i], spread[i] = 0;
    }));
}

TriangleWindows PinholeFrame::windowsOf(const VertexLanes& a, const VertexLanes& b, const VertexLanes& c) const {
    const VertexLanes* corners[3] = {&a, &b, &c};
    const CornerWindow<RealLanes> w =
        windowOfCorners<RealLanes, false>(*this, 3, [&](int k, RealLanes (&corner)[3], RealLanes (&spread)[3]) {
            for (int i = 0; i < 3; ++i) corner[i] = (*corners[k])[i], spread[i] = RealLanes{};
        });
    return {w.left, w.right, w.bottom, w.top, laneBitsOf(w.valid)};
}

}  // namespace raycast
