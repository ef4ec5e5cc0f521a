#pragma once

#include "raycast/core/hit.h"
#include "raycast/core/ray.h"
#include "raycast/core/ray_packet.h"
#include "raycast/scene/primitive_sink.h"

namespace raycast {

// For a PacketPair: hits[p][k] belongs to lane k of packet p.
using PacketPairHits = Hit[2][kPacketSize];

// Anything a ray can hit. Immutable after construction, so intersect() may be
// called from any thread.
class Object3D {
public:
    virtual ~Object3D() = default;
    // Replaces `hit` and returns true when the ray meets this object at
    // 0 < t < hit.t; leaves it untouched otherwise.
    virtual bool intersect(const Ray& ray, Hit& hit) const = 0;
    // The same for the rays of a packet pair, hits[p][k] for packet p's ray
    // k of lanes[p]: returns the lanes whose hit was replaced. Exactly what
    // intersect() gives each ray alone; acceleration structures override it
    // to walk their trees once per packet.
    virtual PairLanes intersectPacket(const PacketPair& pair, PairLanes lanes, PacketPairHits& hits) const;
    // Whether intersectPacket reads a pair's region (PacketPair::region):
    // callers that would have to compute one may leave it out otherwise.
    virtual bool usesRegion() const { return false; }
    // False only when no ray of `region` (core/frustum.h) can meet the
    // object, for a shape whose box cannot tell (a plane).
    virtual bool mayMeet(const RayFrustum&) const { return true; }
    // Hands this object's primitives over to `sink` (primitive_sink.h): all
    // that walks of the scene need to know of an object's type.
    virtual void handOver(PrimitiveSink& sink) const = 0;
    // The scene file's keyword for it ("Sphere", "TriangleMesh", ...).
    virtual const char* kind() const = 0;
};

}  // namespace raycast
