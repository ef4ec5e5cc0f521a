#pragma once
// A shape's test over a register of rays at a time (Plane, Sphere): the
// packets' rays side by side as components, each group of kRealLanes with a
// ray in use tested at once, and the lanes met given their hits.
#include <bit>

#include "raycast/core/lanes.h"
#include "raycast/core/vec3_lanes.h"
#include "raycast/scene/object3d.h"

namespace raycast {

// What a shape's hits share: the material, and whether it is unbounded.
struct ShapeHit {
    int material;
    bool unbounded;
};

// `test(origin, direction, tMax, t)` gives the lanes of one group that meet
// the shape at 0 < t < tMax (a comparison's mask) and their t;
// `normalAt(origin, direction, t)` the unit normals there, a Vec3Lanes
// read in the lanes met (every other lane's t is 0).
template <typename Test, typename NormalAt>
PairLanes intersectLanewise(const PacketPair& pair, PairLanes lanes, PacketPairHits& hits, const Test& test,
                            const NormalAt& normalAt, const ShapeHit& shape) {
    PairLanes found{};
    for (int p = 0; p < 2; ++p) {
        if (lanes[p] == 0) continue;
        // The whole packet at once: gathering a group at a time compiled to
        // slower code for 16-ray packets.
        const PacketComponents rays(pair.packets[p]);
        for (int g = 0; g < PacketComponents::kGroups; ++g) {
            const LaneMask inGroup = (lanes[p] >> (g * kRealLanes)) & kRegisterLanes;
            if (inGroup == 0) continue;
            Hit* groupHits = hits[p] + g * kRealLanes;
            RealLanes tMax, t;
            for (int l = 0; l < kRealLanes; ++l) tMax[l] = groupHits[l].t;
            const MaskLanes meets = test(rays.origin[g], rays.direction[g], tMax, t);
            const LaneMask met = laneBitsOf(meets) & inGroup;
            if (met == 0) continue;
            const RealLanes tMet = meets ? t : RealLanes{};
            const Vec3Lanes normal = normalAt(rays.origin[g], rays.direction[g], tMet);
            for (LaneMask rest = met; rest != 0; rest &= rest - 1) {
                const int l = std::countr_zero(rest);
                groupHits[l].set(t[l], normal.lane(l), shape.material, shape.unbounded);
            }
            found[p] |= met << (g * kRealLanes);
        }
    }
    return found;
}

}  // namespace raycast
