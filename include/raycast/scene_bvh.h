#pragma once
#include <memory>
#include <unordered_map>
#include <vector>

#include "raycast/bvh.h"
#include "raycast/group.h"
#include "raycast/mesh_bvh.h"
#include "raycast/transform.h"

namespace raycast {

// The accelerated view of a scene's Group, two levels deep: nested Groups are
// flattened into a list of instances (a primitive and the Transforms above
// it), a top-level BVH over the instances' world boxes, and one BVH per
// distinct mesh geometry, shared by the Meshes that use it (each instance
// with its own Transforms and material).
// Planes, being unbounded, are tested outside the tree. Hits equal those of
// Group::intersect, the brute-force reference, byte for byte: the same
// arithmetic per primitive and per Transform, and among equal t the instance
// that comes first in the file.
class SceneBvh final : public Object3D {
public:
    SceneBvh(const Group& root, int threads);
    bool intersect(const Ray& ray, Hit& hit) const override;
    PairLanes intersectPacket(const PacketPair& pair, PairLanes lanes, PacketPairHits& hits) const override;

    std::size_t objectCount() const { return instances_.size() + planes_.size(); }
    std::size_t triangleCount() const { return triangles_; }
    std::size_t nodeCount() const;

private:
    struct Instance {
        const Object3D* object;                 // a Sphere, Triangle, MeshInstance or Plane
        std::vector<const Transform*> chain;    // outermost first
        int fileOrder;                          // position in a depth-first walk of the Group
    };

    // Each distinct geometry's tree, by the geometry's address.
    using TreeIndex = std::unordered_map<const MeshData*, const MeshBvh*>;
    void flatten(const Object3D& object, std::vector<const Transform*>& chain, TreeIndex& trees, int threads);
    const MeshBvh& treeOf(const Mesh& mesh, TreeIndex& trees, int threads);
    Bounds3 worldBounds(const Instance& instance) const;
    // Tries one instance against the best hit so far (with its file order).
    void test(const Instance& instance, const Ray& ray, Hit& best, int& bestOrder) const;
    // The same for the rays of `lanes`, through the object's packet test,
    // in the object's space.
    using PairOrders = int[2][kPacketSize];
    void testPacket(const Instance& instance, const PacketPair& pair, PairLanes lanes, PacketPairHits& best,
                    PairOrders& bestOrder) const;
    // The rays of `lanes` under the instance's Transforms, in its object's space.
    static PacketPair inObjectSpace(const Instance& instance, const PacketPair& pair, PairLanes lanes);

    std::vector<std::unique_ptr<MeshBvh>> meshes_;  // one per distinct geometry
    std::vector<std::unique_ptr<MeshInstance>> meshInstances_;
    std::vector<Instance> instances_;  // bounded ones, in top-level BVH slot order
    std::vector<Instance> planes_;
    Bvh top_;
    std::size_t triangles_ = 0;
    int nextOrder_ = 0;
};

}  // namespace raycast
