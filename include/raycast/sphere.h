#pragma once
#include "raycast/bounds.h"
#include "raycast/object3d.h"

namespace raycast {

class Sphere final : public Object3D {
public:
    Sphere(const Vec3& center, Real radius, int material) : center_(center), radius_(radius), material_(material) {}
    bool intersect(const Ray& ray, Hit& hit) const override;
    Bounds3 bounds() const {
        const Vec3 r{radius_, radius_, radius_};
        return {center_ - r, center_ + r};
    }

private:
    Vec3 center_;
    Real radius_;
    int material_;
};

}  // namespace raycast
