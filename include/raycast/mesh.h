#pragma once
#include <array>
#include <memory>
#include <vector>

#include "raycast/memory.h"
#include "raycast/object3d.h"

namespace raycast {

// The triangles of one OBJ file (the course's TriangleMesh).
struct MeshData {
    LargeVector<Vec3> vertices;
    LargeVector<std::array<int, 3>> faces;  // indices into vertices, counter-clockwise
};

// One TriangleMesh block: a file's triangles with the block's material.
// Blocks that name the same file share one MeshData (SceneParser loads it
// once). Shared ownership, because a Mesh is also built alone (tests, fuzz
// targets) and must not depend on outliving some Scene member; the count is
// touched only while parsing, never per ray.
class Mesh final : public Object3D {
public:
    Mesh(std::shared_ptr<const MeshData> data, int material) : data_(std::move(data)), material_(material) {}
    Mesh(MeshData data, int material) : Mesh(std::make_shared<const MeshData>(std::move(data)), material) {}
    bool intersect(const Ray& ray, Hit& hit) const override;
    // The face intersect() takes: the nearest at 0 < t < tMax (its t in `t`),
    // -1 for none. `raycast explain` names it.
    int nearestFace(const Ray& ray, Real tMax, Real& t) const;

    const MeshData& data() const { return *data_; }
    const std::shared_ptr<const MeshData>& sharedData() const { return data_; }
    int material() const { return material_; }

private:
    std::shared_ptr<const MeshData> data_;
    int material_;
};

}  // namespace raycast
