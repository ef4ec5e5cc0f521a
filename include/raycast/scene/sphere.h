#pragma once
#include "raycast/scene/object3d.h"

namespace raycast {

class Sphere final : public Object3D {
public:
    Sphere(const Vec3& center, Real radius, int material) : center_(center), radius_(radius), material_(material) {}
    bool intersect(const Ray& ray, Hit& hit) const override;
    // Lane-wise: the very bits intersect() gives each ray.
    PairLanes intersectPacket(const PacketPair& pair, PairLanes lanes, PacketPairHits& hits) const override;
    void handOver(PrimitiveSink& sink) const override {
        const Vec3 r{radius_, radius_, radius_};
        sink.bounded(*this, {center_ - r, center_ + r}, 0);
    }
    const char* kind() const override { return "Sphere"; }

private:
    Hit hitAt(const Ray& ray, Real t) const;
    template <typename V, typename R>
    V normalAt(const V& origin, const V& direction, const R& t) const;

    Vec3 center_;
    Real radius_;
    int material_;
};

}  // namespace raycast
