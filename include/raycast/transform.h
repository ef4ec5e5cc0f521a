#pragma once
#include <memory>

#include "raycast/mat4.h"
#include "raycast/object3d.h"

namespace raycast {

// A child object placed in the world by a matrix M. The ray is carried into the
// child's space as (M^-1 o, M^-1 d) without renormalizing the direction, so the
// child's t is the world t; normals go back by (M^-1)^T.
class Transform final : public Object3D {
public:
    // `worldToObject` is M^-1; the parser refuses singular M before we get here.
    Transform(const Mat4& worldToObject, std::unique_ptr<Object3D> child)
        : worldToObject_(worldToObject), normalToWorld_(worldToObject.transposed()), child_(std::move(child)) {}
    bool intersect(const Ray& ray, Hit& hit) const override;

private:
    Mat4 worldToObject_;
    Mat4 normalToWorld_;
    std::unique_ptr<Object3D> child_;
};

}  // namespace raycast
