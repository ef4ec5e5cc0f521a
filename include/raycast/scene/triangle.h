#pragma once
#include "raycast/scene/object3d.h"

namespace raycast {

// One triangle; its normal is normalize(cross(v1 - v0, v2 - v0)), one-sided.
class Triangle final : public Object3D {
public:
    Triangle(const Vec3& v0, const Vec3& v1, const Vec3& v2, int material)
        : v0_(v0), v1_(v1), v2_(v2), normal_(normalize(cross(v1 - v0, v2 - v0))), material_(material) {}
    bool intersect(const Ray& ray, Hit& hit) const override;
    void handOver(PrimitiveSink& sink) const override {
        Bounds3 b;
        b.extend(v0_);
        b.extend(v1_);
        b.extend(v2_);
        sink.bounded(*this, b, 1);
    }
    const char* kind() const override { return "Triangle"; }

private:
    Vec3 v0_, v1_, v2_;
    Vec3 normal_;
    int material_;
};

}  // namespace raycast
