#pragma once
#include <memory>

#include "raycast/core/mat4.h"
#include "raycast/scene/object3d.h"

namespace raycast {

// A child object placed in the world by a matrix M. The ray is carried into the
// child's space as (M^-1 o, M^-1 d) without renormalizing the direction, so the
// child's t is the world t; normals go back by (M^-1)^T.
class Transform final : public Object3D {
public:
    // `worldToObject` is M^-1; the parser refuses singular M before we get here.
    // `kind` names it to `raycast explain`: "RangeScale" for the scale the
    // parser adds to a mesh or triangle held at a power of two of its size
    // (robust.h's rangeExponentOf), "Transform" for the scene's own.
    Transform(const Mat4& objectToWorld, const Mat4& worldToObject, std::unique_ptr<Object3D> child,
              const char* kind = "Transform")
        : objectToWorld_(objectToWorld),
          worldToObject_(worldToObject),
          normalToWorld_(worldToObject.transposed()),
          child_(std::move(child)),
          kind_(kind) {}
    bool intersect(const Ray& ray, Hit& hit) const override;
    void handOver(PrimitiveSink& sink) const override;
    const char* kind() const override { return kind_; }

    // The two halves of intersect(), for acceleration structures that must
    // reproduce its arithmetic exactly.
    Ray toObject(const Ray& ray) const { return {pointToObject(ray.origin), directionToObject(ray.direction)}; }
    Vec3 pointToObject(const Vec3& point) const { return worldToObject_.transformPoint(point); }
    Vec3 directionToObject(const Vec3& direction) const { return worldToObject_.transformDirection(direction); }
    // toObject() for every ray of a packet at once, lane by lane.
    void toObject(PacketComponents& rays) const {
        for (int g = 0; g < PacketComponents::kGroups; ++g) {
            rays.origin[g] = worldToObject_.transformPoint(rays.origin[g]);
            rays.direction[g] = worldToObject_.transformDirection(rays.direction[g]);
        }
    }
    Vec3 normalToWorld(const Vec3& normal) const { return normalize(normalToWorld_.transformDirection(normal)); }

    const Mat4& objectToWorld() const { return objectToWorld_; }
    const Object3D& child() const { return *child_; }

private:
    Mat4 objectToWorld_;
    Mat4 worldToObject_;
    Mat4 normalToWorld_;
    std::unique_ptr<Object3D> child_;
    const char* kind_;
};

}  // namespace raycast
