#pragma once
#include <cstddef>

#include "raycast/core/bounds.h"

namespace raycast {

class Object3D;
class Transform;
struct MeshData;

// What an object hands over (Object3D::handOver) to whatever walks the scene
// without knowing its types: the scene BVH, the primitive count, `raycast
// explain`. Each primitive arrives through one of the first three calls with
// what a consumer needs to use it; Groups and Transforms bracket their
// children, in the file's order.
class PrimitiveSink {
public:
    virtual ~PrimitiveSink() = default;
    // A primitive inside a finite box of its own space; `triangles` counts for
    // the statistics.
    virtual void bounded(const Object3D& primitive, const Bounds3& box, std::size_t triangles) = 0;
    // A primitive no finite box holds (a Plane): every ray must test it.
    virtual void unbounded(const Object3D& primitive) = 0;
    // A triangle mesh: its geometry, shared by every block that names the same
    // file (a consumer may build one structure per geometry), and its material.
    virtual void mesh(const Object3D& mesh, const MeshData& data, int material) = 0;
    // The objects handed over in between lie under `transform`.
    virtual void enterTransform(const Transform& transform) = 0;
    virtual void leaveTransform() = 0;
    // The objects handed over in between are the children of `group`.
    virtual void enterGroup(const Object3D& group) = 0;
    virtual void leaveGroup() = 0;
};

}  // namespace raycast
