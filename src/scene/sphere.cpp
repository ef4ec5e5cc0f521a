#include "raycast/scene/sphere.h"

#include "raycast/core/intersect.h"
#include "scene/lanewise.h"

namespace raycast {

bool Sphere::intersect(const Ray& ray, Hit& hit) const {
    Real t = 0;
    const Vec3 &o = ray.origin, &d = ray.direction;
    if (!intersectSphere<Real>({o.x, o.y, o.z}, {d.x, d.y, d.z}, center_, radius_, hit.t, t)) return false;
    hit = hitAt(ray, t);
    return true;
}

PairLanes Sphere::intersectPacket(const PacketPair& pair, PairLanes lanes, PacketPairHits& hits) const {
    return intersectLanewise(
        pair, lanes, hits,
        [this](const std::array<RealLanes, 3>& origin, const std::array<RealLanes, 3>& direction, RealLanes tMax,
               RealLanes& t) { return intersectSphere(origin, direction, center_, radius_, tMax, t); },
        [this](const Ray& ray, Real t) { return hitAt(ray, t); });
}

Hit Sphere::hitAt(const Ray& ray, Real t) const { return {t, normalize(ray.at(t) - center_), material_}; }

}  // namespace raycast
