#pragma once
#include <array>
#include <cmath>
#include <limits>

#include "raycast/core/bounds.h"
#include "raycast/core/robust.h"

namespace raycast {

// The rays from one apex whose directions lie inside five half-spaces
// through it (the four sides of a pyramid and "forward"): every primary ray
// of a band of pixels. A box entirely outside one half-space holds no point
// of any such ray, so nothing in it can be hit by them.
struct RayFrustum {
    Vec3 apex;
    std::array<Vec3, 5> normals;  // inside: dot(n, p - apex) >= 0 for all five
    // The directions of the pyramid's four edges: every direction inside is
    // a combination of them with weights >= 0 (how a plane sees the rays).
    std::array<Vec3, 4> edges;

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
            const Vec3 m{std::abs(n.x), std::abs(n.y), std::abs(n.z)};
            const Real scale = m.x * (box.reach.x + 2 * std::abs(apex.x)) + m.y * (box.reach.y + 2 * std::abs(apex.y)) +
                               m.z * (box.reach.z + 2 * std::abs(apex.z));
            const CarriedBox::Corners at =
                box.x * n.x + box.y * n.y + box.z * n.z + box.sx * m.x + box.sy * m.y + box.sz * m.z;
            if (laneBitsOf(at < offset - gamma(12) * scale) == 0xFFu) return false;
        }
        return true;
    }
};

}  // namespace raycast
