#pragma once
#include "raycast/scene/object3d.h"

namespace raycast {

// The points x with dot(normal, x) = offset, normal as the scene writes it;
// shaded with the unit normal, never flipped toward the viewer.
class Plane final : public Object3D {
public:
    Plane(const Vec3& normal, Real offset, int material)
        : normal_(normal), unitNormal_(normalize(normal)), offset_(offset), material_(material) {}
    bool intersect(const Ray& ray, Hit& hit) const override;
    // The same test, a register of rays at a time.
    PairLanes intersectPacket(const PacketPair& pair, PairLanes lanes, PacketPairHits& hits) const override;
    // A ray from the apex meets the plane at t > 0 only when it runs toward
    // the plane's side away from the apex: no ray does when no edge does.
    bool mayMeet(const RayFrustum& region) const override;
    void handOver(PrimitiveSink& sink) const override { sink.unbounded(*this); }
    const char* kind() const override { return "Plane"; }

private:
    Vec3 normal_;
    Vec3 unitNormal_;
    Real offset_;
    int material_;
};

}  // namespace raycast
