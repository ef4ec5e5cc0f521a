#pragma once
#include <array>
#include <memory>
#include <vector>

#include "raycast/scene/mesh_data.h"
#include "raycast/scene/object3d.h"

namespace raycast {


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
    void handOver(PrimitiveSink& sink) const override { sink.mesh(*this, *data_, material_); }
    const char* kind() const override { return "TriangleMesh"; }

    const MeshData& data() const { return *data_; }
    const std::shared_ptr<const MeshData>& sharedData() const { return data_; }
    int material() const { return material_; }

private:
    std::shared_ptr<const MeshData> data_;
    int material_;
};

}  // namespace raycast
