#include "raycast/scene/object3d.h"

#include <bit>

namespace raycast {

PairLanes Object3D::intersectPacket(const PacketPair& pair, PairLanes lanes, PacketPairHits& hits) const {
    PairLanes found{};
    for (int p = 0; p < 2; ++p)
        for (LaneMask rest = lanes[p]; rest != 0; rest &= rest - 1) {
            const int k = std::countr_zero(rest);
            if (intersect(pair.packets[p].rays[k], hits[p][k])) found[p] |= 1u << k;
        }
    return found;
}

}  // namespace raycast
