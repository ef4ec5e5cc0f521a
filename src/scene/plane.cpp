#include "raycast/scene/plane.h"

#include <cmath>

#include "raycast/core/intersect.h"
#include "scene/lanewise.h"

namespace raycast {

bool Plane::intersect(const Ray& ray, Hit& hit) const {
    Real t = 0;
    const Vec3 &o = ray.origin, &d = ray.direction;
    if (!intersectPlane<Real>({o.x, o.y, o.z}, {d.x, d.y, d.z}, normal_, offset_, hit.t, t)) return false;
    hit = {t, unitNormal_, material_, true};
    return true;
}

bool Plane::mayMeet(const RayFrustum& region) const {
    // intersectPlane's t = (offset - n.o) / n.d is positive when the two
    // signs agree. Each sign is taken only beyond its rounding (pbrt-v4's
    // gamma bounds, with room for any order of the sums): a numerator near 0
    // may be either; a direction's n.d, a combination with weights >= 0 of
    // the window's corner directions a h + b u + w, keeps the sign all
    // corners share by more than their rounding. Their n.d are
    // a (n.h) + b (n.u) + n.w: three dot products for all four.
    const Vec3& o = region.apex();
    const Real toPlane = offset_ - dot(normal_, o);
    const Real toPlaneBound =
        gamma(8) * (std::abs(offset_) + std::abs(normal_.x * o.x) + std::abs(normal_.y * o.y) + std::abs(normal_.z * o.z));
    if (!(std::abs(toPlane) > toPlaneBound)) return true;
    const Real side = toPlane > 0 ? 1 : -1;
    const auto& [apex, h, u, w] = region.frame;
    const auto magnitude = [this](const Vec3& v) {
        return std::abs(normal_.x * v.x) + std::abs(normal_.y * v.y) + std::abs(normal_.z * v.z);
    };
    const Real nh = dot(normal_, h) * side, nu = dot(normal_, u) * side, nw = dot(normal_, w) * side;
    const Real mh = magnitude(h), mu = magnitude(u), mw = magnitude(w);
    const auto& [l, r, b, t] = region.window;
    for (const Real a : {l, r})
        for (const Real c : {b, t}) {
            const Real along = a * nh + c * nu + nw;
            const Real bound = gamma(16) * (std::abs(a) * mh + std::abs(c) * mu + mw);
            if (!(along < -bound)) return true;
        }
    return false;
}

PairLanes Plane::intersectPacket(const PacketPair& pair, PairLanes lanes, PacketPairHits& hits) const {
    return intersectLanewise(
        pair, lanes, hits,
        [this](const std::array<RealLanes, 3>& origin, const std::array<RealLanes, 3>& direction, RealLanes tMax,
               RealLanes& t) { return intersectPlane(origin, direction, normal_, offset_, tMax, t); },
        [this](const auto&, const auto&, const RealLanes&) { return Vec3Lanes(unitNormal_); }, {material_, true});
}

}  // namespace raycast
