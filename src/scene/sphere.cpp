#include "raycast/scene/sphere.h"

#include "raycast/core/intersect.h"
#include "raycast/core/vec3_lanes.h"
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
        [this](const std::array<RealLanes, 3>& origin, const std::array<RealLanes, 3>& direction, const RealLanes& t) {
            return normalAt(Vec3Lanes(origin[0], origin[1], origin[2]), Vec3Lanes(direction[0], direction[1], direction[2]),
                            t);
        },
        {material_, false});
}

// One formula for a ray and for lanes of rays (Ray::at's order), so that a
// packet's lanes get the one-ray normals' bits.
template <typename V, typename R>
V Sphere::normalAt(const V& origin, const V& direction, const R& t) const {
    return normalize(origin + direction * t - V(center_));
}

Hit Sphere::hitAt(const Ray& ray, Real t) const { return {t, normalAt(ray.origin, ray.direction, t), material_}; }

}  // namespace raycast
