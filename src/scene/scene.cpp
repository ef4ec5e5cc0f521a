#include "raycast/scene/scene.h"

#include "raycast/scene/mesh_data.h"

namespace raycast {

namespace {

// Counts what the objects hand over; the structure around them adds nothing.
class PrimitiveCounter final : public PrimitiveSink {
public:
    PrimitiveCounts counts;

    void bounded(const Object3D&, const Bounds3&, std::size_t triangles) override { add(triangles); }
    void unbounded(const Object3D&) override { add(0); }
    void mesh(const Object3D&, const MeshData& data, int) override { add(data.faces.size()); }
    void enterTransform(const Transform&) override {}
    void leaveTransform() override {}
    void enterGroup(const Object3D&) override {}
    void leaveGroup() override {}

private:
    void add(std::size_t triangles) {
        ++counts.objects;
        counts.triangles += triangles;
    }
};

}  // namespace

PrimitiveCounts countPrimitives(const Object3D& root) {
    PrimitiveCounter counter;
    root.handOver(counter);
    return counter.counts;
}

}  // namespace raycast
