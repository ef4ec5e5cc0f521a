#pragma once
// A shape's test over a register of rays at a time (Plane, Sphere): the
// packets' rays side by side as components, each group of kRealLanes with a
// ray in use tested at once, and the lanes met given their hits.
#include <bit>

#include "raycast/core/lanes.h"
#include "raycast/scene/object3d.h"

namespace raycast {

// `test(origin, direction, tMax, t)` gives the lanes of one group that meet
// the shape at 0 < t < tMax (a comparison's mask) and their t;
// `hitAt(ray, t)` the Hit of a lane met.
template <typename Test, typename HitAt>
PairLanes intersectLanewise(const PacketPair& pair, PairLanes lanes, PacketPairHits& hits, const Test& test,
                            const HitAt& hitAt) {
    PairLanes found{};
    for (int p = 0; p < 2; ++p) {
        if (lanes[p] == 0) continue;
        // The whole packet at once: gathering a group at a time compiled to
        // slower code for 16-ray packets.
        const PacketComponents rays(pair.packets[p]);
        for (int g = 0; g < PacketComponents::kGroups; ++g) {
            const LaneMask inGroup = (lanes[p] >> (g * kRealLanes)) & kRegisterLanes;
            if (inGroup == 0) continue;
            const Ray* groupRays = pair.packets[p].rays + g * kRealLanes;
            Hit* groupHits = hits[p] + g * kRealLanes;
            RealLanes tMax, t;
            for (int l = 0; l < kRealLanes; ++l) tMax[l] = groupHits[l].t;
            const LaneMask met = laneBitsOf(test(rays.origin[g], rays.direction[g], tMax, t)) & inGroup;
            for (LaneMask rest = met; rest != 0; rest &= rest - 1) {
                const int l = std::countr_zero(rest);
                groupHits[l] = hitAt(groupRays[l], t[l]);
            }
            found[p] |= met << (g * kRealLanes);
        }
    }
    return found;
}

}  // namespace raycast
