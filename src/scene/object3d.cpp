#include "raycast/scene/object3d.h"

#include <bit>

namespace raycast {

LaneMask Object3D::intersectPacket(const RayPacket& packet, LaneMask lanes, Hit* hits) const {
    LaneMask found = 0;
    for (; lanes != 0; lanes &= lanes - 1) {
        const int k = std::countr_zero(lanes);
        if (intersect(packet.rays[k], hits[k])) found |= 1u << k;
    }
    return found;
}

PacketPairFound Object3D::intersectPacketPair(const PacketPair& pair, PacketPairHits& hits) const {
    return {intersectPacket(pair.packets[0], pair.lanes[0], hits[0]), intersectPacket(pair.packets[1], pair.lanes[1], hits[1])};
}

}  // namespace raycast
