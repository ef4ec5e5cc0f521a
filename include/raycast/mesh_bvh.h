#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "raycast/bvh.h"
#include "raycast/mesh.h"

namespace raycast {

// A Mesh's triangles under a BVH. It reports exactly the hit Mesh::intersect
// (brute force) reports: the same arithmetic per triangle, and among equal t
// the lowest face index, as the brute-force loop's strict comparison gives.
class MeshBvh final : public Object3D {
public:
    MeshBvh(const Mesh& mesh, int threads);
    bool intersect(const Ray& ray, Hit& hit) const override;

    Bounds3 bounds() const;
    std::size_t nodeCount() const { return bvh_.nodes().size(); }
    std::size_t triangleCount() const { return triangles_.size(); }

private:
    // One triangle per BVH slot, its vertex indices and its face index: leaves
    // read a contiguous run.
    struct SlotTriangle {
        std::uint32_t v0, v1, v2, face;
    };

    const std::vector<Vec3>& vertices_;
    int material_;
    Bvh bvh_;
    std::vector<SlotTriangle> triangles_;
};

}  // namespace raycast
