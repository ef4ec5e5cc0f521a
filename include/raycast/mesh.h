#pragma once
#include <array>
#include <vector>

#include "raycast/memory.h"
#include "raycast/object3d.h"

namespace raycast {

// The triangles of one OBJ file (the course's TriangleMesh), one material.
struct MeshData {
    LargeVector<Vec3> vertices;
    LargeVector<std::array<int, 3>> faces;  // indices into vertices, counter-clockwise
};

class Mesh final : public Object3D {
public:
    Mesh(MeshData data, int material) : data_(std::move(data)), material_(material) {}
    bool intersect(const Ray& ray, Hit& hit) const override;

    const MeshData& data() const { return data_; }
    int material() const { return material_; }

private:
    MeshData data_;
    int material_;
};

}  // namespace raycast
