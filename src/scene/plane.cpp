#include "raycast/scene/plane.h"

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

PairLanes Plane::intersectPacket(const PacketPair& pair, PairLanes lanes, PacketPairHits& hits) const {
    return intersectLanewise(
        pair, lanes, hits,
        [this](const std::array<RealLanes, 3>& origin, const std::array<RealLanes, 3>& direction, RealLanes tMax,
               RealLanes& t) { return intersectPlane(origin, direction, normal_, offset_, tMax, t); },
        [this](const Ray&, Real t) { return Hit{t, unitNormal_, material_, true}; });
}

}  // namespace raycast
