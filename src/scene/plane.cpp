#include "raycast/scene/plane.h"

#include <bit>

#include "raycast/core/intersect.h"

namespace raycast {

bool Plane::intersect(const Ray& ray, Hit& hit) const {
    Real t = 0;
    const Vec3 &o = ray.origin, &d = ray.direction;
    if (!intersectPlane<Real>({o.x, o.y, o.z}, {d.x, d.y, d.z}, normal_, offset_, hit.t, t)) return false;
    hit = {t, unitNormal_, material_, true};
    return true;
}

PairLanes Plane::intersectPacket(const PacketPair& pair, PairLanes lanes, PacketPairHits& hits) const {
    PairLanes found{};
    for (int p = 0; p < 2; ++p) {
        const PacketComponents rays(pair.packets[p]);
        for (int g = 0; g < PacketComponents::kGroups; ++g) {
            Hit* groupHits = hits[p] + g * kRealLanes;
            RealLanes tMax, t;
            for (int l = 0; l < kRealLanes; ++l) tMax[l] = groupHits[l].t;
            const LaneMask met = laneBitsOf(intersectPlane(rays.origin[g], rays.direction[g], normal_, offset_, tMax, t)) &
                                 (lanes[p] >> (g * kRealLanes));
            for (LaneMask rest = met; rest != 0; rest &= rest - 1) {
                const int l = std::countr_zero(rest);
                groupHits[l] = {t[l], unitNormal_, material_, true};
            }
            found[p] |= met << (g * kRealLanes);
        }
    }
    return found;
}

}  // namespace raycast
