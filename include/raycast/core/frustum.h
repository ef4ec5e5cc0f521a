#pragma once
#include <array>
#include <cmath>
#include <limits>
#include <optional>

#include "raycast/core/bounds.h"
#include "raycast/core/robust.h"
#include "raycast/core/vec3_lanes.h"

namespace raycast {

// A rectangle of a pinhole's image plane, in focal units: the points (a, b)
// with left <= a <= right and bottom <= b <= top.
struct ImageWindow {
    Real left, right, bottom, top;

    bool overlaps(const ImageWindow& o) const {
        return left <= o.right && o.left <= right && bottom <= o.top && o.bottom <= top;
    }
};

// The windows of triangles side by side (PinholeFrame::windowsOf): lane j's
// is triangle j's where bit j of `held` is set.
struct TriangleWindows {
    RealLanes left, right, bottom, top;
    unsigned held;
};

// A pinhole's frame (PerspectiveCamera's basis, as computed): the ray of the
// image-plane point (a, b) leaves `apex` along a h + b u + w. A point p in
// front of the apex (c = w.(p - apex) > 0) lies on the ray of the point
// (h.(p - apex) / c, u.(p - apex) / c), whether or not the basis is exactly
// orthonormal: that is how the frame's rays are made.
struct PinholeFrame {
    Vec3 apex, h, u, w;

    bool operator==(const PinholeFrame&) const = default;

    // A window around the points of the image plane whose rays may reach a
    // point of `box`, rounding and all (frustum.cpp); none where some of
    // it may lie on or behind the plane through the apex facing w.
    std::optional<ImageWindow> windowOf(const Bounds3& box) const;
    // The same for every corner's box of rounding of a box (or triangle)
    // carried through maps (bounds.h), and so for the solid they span.
    std::optional<ImageWindow> windowOf(const CarriedBox& box) const;
    // The same for a triangle (the solid its corners span), and for
    // triangles side by side (the same operations lane by lane).
    std::optional<ImageWindow> windowOf(const Vec3& a, const Vec3& b, const Vec3& c) const;
    TriangleWindows windowsOf(const VertexLanes& a, const VertexLanes& b, const VertexLanes& c) const;
};

// The five half-spaces of a region (RayFrustum::sides): inside,
// dot(n, p - apex) >= 0 for all five normals (the four sides of a pyramid
// and "forward").
struct FrustumSides {
    Vec3 apex;
    std::array<Vec3, 5> normals;

    // False only when `box` lies outside for certain: the largest dot product
    // over its corners is negative by more than its rounding error (after
    // pbrt's gamma bounds: a difference, three products and two sums per
    // corner, bounded relative to the absolute coordinates so that a box
    // and apex far from the origin keep their margin too).
    bool mayHold(const Bounds3& box) const {
        if (box.empty()) return false;
        for (const Vec3& n : normals) {
            Real largest = 0, scale = 0;
            for (int a = 0; a < 3; ++a) {
                const Real lo = n[a] * (box.lo[a] - apex[a]), hi = n[a] * (box.hi[a] - apex[a]);
                largest += lo > hi ? lo : hi;
                scale += std::abs(n[a]) * (std::abs(box.lo[a]) + std::abs(box.hi[a]) + 2 * std::abs(apex[a]));
            }
            if (largest < -gamma(8) * scale) return false;
        }
        return true;
    }

    // The same for a box carried through maps (bounds.h), its corners side
    // by side: false only when every corner's box of rounding lies outside
    // one half-space for certain (gamma(12): the rounding boxes add a
    // product and a sum per axis; the apex's side is taken apart, its
    // magnitude counted in the scale).
    bool mayHold(const CarriedBox& box) const {
        for (const Vec3& n : normals) {
            const Real offset = n.x * apex.x + n.y * apex.y + n.z * apex.z;
            const Vec3 m = absOf(n);
            const Real scale = m.x * (box.reach.x + 2 * std::abs(apex.x)) + m.y * (box.reach.y + 2 * std::abs(apex.y)) +
                               m.z * (box.reach.z + 2 * std::abs(apex.z));
            const CarriedBox::Corners at =
                box.x * n.x + box.y * n.y + box.z * n.z + box.sx * m.x + box.sy * m.y + box.sz * m.z;
            if (laneBitsOf(at < offset - gamma(12) * scale) == 0xFFu) return false;
        }
        return true;
    }
};

// A triangle seen from a pinhole's apex, for tests of it by many regions
// from that apex (RayFrustum::mayMeetTriangle): what depends on the
// triangle alone, made once. `box` holds its corners, each within its box
// of rounding (a CarriedBox of three), and must outlive this.
struct ApexTriangle {
    ApexTriangle(const Vec3& apex, const CarriedBox& box);

    const CarriedBox& box;
    // The corners from the apex, and how far each may be off per axis.
    std::array<Vec3, 3> corner, cornerError;
    // Per edge (corners e and e + 1), the sign of the third corner's side of
    // the plane through the apex and the edge; 0 where that sign is not
    // certain (the apex may lie in the triangle's plane).
    std::array<Real, 3> side;
};

// The rays from one apex whose directions lie inside five half-spaces
// through it (the four sides of a pyramid and "forward"): every primary ray
// of a band of pixels, those of the frame's image-plane points in `window`.
// A box entirely outside one half-space holds no point of any such ray, so
// nothing in it can be hit by them; in exact arithmetic that is a box whose
// window (PinholeFrame::windowOf) misses the region's.
struct RayFrustum {
    PinholeFrame frame;
    ImageWindow window;

    const Vec3& apex() const { return frame.apex; }

    // The half-spaces, for tests of many boxes by one region.
    FrustumSides sides() const {
        const auto& [o, h, u, w] = frame;
        const auto& [l, r, b, t] = window;
        return {o, {h - w * l, w * r - h, u - w * b, w * t - u, w}};
    }

    // The region may reach what `window` (of the same frame) holds: where
    // the window is known, four comparisons stand for the side tests
    // (FrustumSides::mayHold) of `box`.
    template <typename Box>
    bool mayHold(const Box& box, const ImageWindow* window) const {
        return window ? window->overlaps(this->window) : sides().mayHold(box);
    }

    // False only when no ray of the region meets `triangle` for certain: a
    // side of the region has all of it outside (FrustumSides::mayHold), or a
    // plane through the apex and an edge of the triangle has the region's
    // four edges on the side away from the triangle. The second parts what
    // the first cannot: a triangle astride the plane through the apex, whose
    // corner behind the apex lies inside the far sides (frustum.cpp).
    bool mayMeetTriangle(const ApexTriangle& triangle) const;
};

}  // namespace raycast
