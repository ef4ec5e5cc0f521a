#pragma once
// Shared by the fuzz targets: rays cast as packets (ray_packet.h) must get
// exactly the hits the same object gives each ray alone.
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

#include "raycast/scene/object3d.h"

namespace fuzzcheck {

inline bool sameBits(raycast::Real a, raycast::Real b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// Traps on the first lane of `lanes` whose hit differs from the single-ray hit.
inline void checkLanes(const raycast::Object3D& object, const raycast::RayPacket& packet, raycast::LaneMask lanes,
                       raycast::LaneMask found, const raycast::Hit* hits, const char* what) {
    using namespace raycast;
    if (found & ~lanes) __builtin_trap();
    for (LaneMask rest = lanes; rest != 0; rest &= rest - 1) {
        const int k = std::countr_zero(rest);
        Hit alone;
        const bool hit = object.intersect(packet.rays[k], alone);
        const bool packetHit = (found >> k) & 1u;
        if (hit == packetHit && (!hit || (sameBits(alone.t, hits[k].t) && sameBits(alone.normal.x, hits[k].normal.x) &&
                                          sameBits(alone.normal.y, hits[k].normal.y) &&
                                          sameBits(alone.normal.z, hits[k].normal.z) &&
                                          alone.material == hits[k].material)))
            continue;
        const Ray& r = packet.rays[k];
        std::fprintf(stderr,
                     "fuzz: lane %d of %s differs from its single ray (%.17g %.17g %.17g) + t (%.17g %.17g "
                     "%.17g): alone found %d t %.17g, packet found %d t %.17g\n",
                     k, what, r.origin.x, r.origin.y, r.origin.z, r.direction.x, r.direction.y, r.direction.z, hit,
                     alone.t, packetHit, hits[k].t);
        __builtin_trap();
    }
}

inline void checkPair(const raycast::Object3D& object, const raycast::PacketPair& pair, raycast::PairLanes lanes,
                      const char* what) {
    raycast::PacketPairHits hits;
    const raycast::PairLanes found = object.intersectPacket(pair, lanes, hits);
    for (int p = 0; p < 2; ++p) checkLanes(object, pair.packets[p], lanes[p], found[p], hits[p], what);
}

// Casts `rays` in packets of raycast::kPacketSize (the last one partial), and
// in pairs of packets: each with the one before it, and with itself less its
// last lane (the same first ray, so that a mesh walks the two in turn).
// Traps on the first lane whose hit differs from the single-ray hit.
inline void checkPackets(const raycast::Object3D& object, const std::vector<raycast::Ray>& rays) {
    using namespace raycast;
    RayPacket previous;
    LaneMask previousLanes = 0;
    for (std::size_t first = 0; first < rays.size(); first += kPacketSize) {
        RayPacket packet;
        LaneMask lanes = 0;
        for (int k = 0; k < kPacketSize && first + k < rays.size(); ++k) {
            packet.rays[k] = rays[first + k];
            lanes |= 1u << k;
        }
        checkPair(object, {{packet}}, {lanes, 0}, "a packet");
        if (previousLanes != 0) checkPair(object, {{previous, packet}}, {previousLanes, lanes}, "a pair");
        const LaneMask lessLast = lanes & ~(1u << (31 - std::countl_zero(lanes)));
        if (lessLast != 0) checkPair(object, {{packet, packet}}, {lanes, lessLast}, "a pair with itself");
        previous = packet;
        previousLanes = lanes;
    }
}

}  // namespace fuzzcheck
