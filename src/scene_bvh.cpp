#include "raycast/scene_bvh.h"

#include <algorithm>
#include <bit>

#include "raycast/bvh_packet.h"
#include "raycast/plane.h"
#include "raycast/sphere.h"
#include "raycast/triangle.h"

namespace raycast {

SceneBvh::SceneBvh(const Group& root, int threads) {
    std::vector<const Transform*> chain;
    TreeIndex trees;
    flatten(root, chain, trees, threads);
    std::vector<Instance> bounded = std::move(instances_);
    top_ = Bvh(bounded.size(), [&](std::size_t i) { return worldBounds(bounded[i]); }, threads);
    instances_.clear();
    for (const std::uint32_t i : top_.order()) instances_.push_back(std::move(bounded[i]));
}

void SceneBvh::flatten(const Object3D& object, std::vector<const Transform*>& chain, TreeIndex& trees,
                       int threads) {
    if (const auto* group = dynamic_cast<const Group*>(&object)) {
        for (const auto& child : group->objects()) flatten(*child, chain, trees, threads);
    } else if (const auto* transform = dynamic_cast<const Transform*>(&object)) {
        chain.push_back(transform);
        flatten(transform->child(), chain, trees, threads);
        chain.pop_back();
    } else if (const auto* mesh = dynamic_cast<const Mesh*>(&object)) {
        const MeshBvh& tree = treeOf(*mesh, trees, threads);
        meshInstances_.push_back(std::make_unique<MeshInstance>(tree, mesh->material()));
        triangles_ += tree.triangleCount();
        instances_.push_back({meshInstances_.back().get(), chain, nextOrder_++});
    } else if (dynamic_cast<const Plane*>(&object)) {
        planes_.push_back({&object, chain, nextOrder_++});
    } else {
        if (dynamic_cast<const Triangle*>(&object)) ++triangles_;
        instances_.push_back({&object, chain, nextOrder_++});
    }
}

const MeshBvh& SceneBvh::treeOf(const Mesh& mesh, TreeIndex& trees, int threads) {
    const auto [it, added] = trees.try_emplace(&mesh.data(), nullptr);
    if (added) {
        meshes_.push_back(std::make_unique<MeshBvh>(mesh.data(), threads));
        it->second = meshes_.back().get();
    }
    return *it->second;
}

Bounds3 SceneBvh::worldBounds(const Instance& instance) const {
    Bounds3 b;
    if (const auto* sphere = dynamic_cast<const Sphere*>(instance.object)) {
        b = sphere->bounds();
    } else if (const auto* triangle = dynamic_cast<const Triangle*>(instance.object)) {
        b = triangle->bounds();
    } else {
        b = static_cast<const MeshInstance*>(instance.object)->tree().bounds();
    }
    // Innermost Transform first, as the object reaches the world.
    for (auto t = instance.chain.rbegin(); t != instance.chain.rend(); ++t) b = b.transformed((*t)->objectToWorld());
    return b;
}

std::size_t SceneBvh::nodeCount() const {
    std::size_t n = top_.nodes().size();
    for (const auto& mesh : meshes_) n += mesh->nodeCount();
    return n;
}

namespace {

// An instance earlier in the file wins a tie, as in the brute-force walk.
Real searchBound(const Hit& best, int bestOrder, int fileOrder) {
    return bestOrder >= 0 && fileOrder < bestOrder ? nextUp(best.t) : best.t;
}

}  // namespace

void SceneBvh::test(const Instance& instance, const Ray& ray, Hit& best, int& bestOrder) const {
    Ray local = ray;
    for (const Transform* t : instance.chain) local = t->toObject(local);
    Hit candidate;
    candidate.t = searchBound(best, bestOrder, instance.fileOrder);
    if (!instance.object->intersect(local, candidate)) return;
    for (auto t = instance.chain.rbegin(); t != instance.chain.rend(); ++t)
        candidate.normal = (*t)->normalToWorld(candidate.normal);
    best = candidate;
    bestOrder = instance.fileOrder;
}

void SceneBvh::testPacket(const Instance& instance, const RayPacket& packet, LaneMask lanes, Hit* best,
                          int* bestOrder) const {
    Hit candidates[kPacketSize];
    for (LaneMask rest = lanes; rest != 0; rest &= rest - 1) {
        const int k = std::countr_zero(rest);
        candidates[k].t = searchBound(best[k], bestOrder[k], instance.fileOrder);
    }
    LaneMask found;
    // Rays go into the object's space only under a Transform; else as they are.
    if (instance.chain.empty()) {
        found = instance.object->intersectPacket(packet, lanes, candidates);
    } else {
        RayPacket local;
        for (LaneMask rest = lanes; rest != 0; rest &= rest - 1) {
            const int k = std::countr_zero(rest);
            local.rays[k] = packet.rays[k];
            for (const Transform* t : instance.chain) local.rays[k] = t->toObject(local.rays[k]);
        }
        found = instance.object->intersectPacket(local, lanes, candidates);
    }
    for (; found != 0; found &= found - 1) {
        const int k = std::countr_zero(found);
        for (auto t = instance.chain.rbegin(); t != instance.chain.rend(); ++t)
            candidates[k].normal = (*t)->normalToWorld(candidates[k].normal);
        best[k] = candidates[k];
        bestOrder[k] = instance.fileOrder;
    }
}

const Object3D* SceneBvh::loneObject() const {
    const bool alone = planes_.empty() && instances_.size() == 1 && instances_[0].chain.empty();
    return alone ? instances_[0].object : nullptr;
}

bool SceneBvh::intersect(const Ray& ray, Hit& hit) const {
    int bestOrder = -1;
    for (const Instance& plane : planes_) test(plane, ray, hit, bestOrder);
    // A lone instance culls rays with its own tree (a mesh) or test (the rest).
    if (instances_.size() == 1) {
        test(instances_[0], ray, hit, bestOrder);
        return bestOrder >= 0;
    }
    top_.traverse(ray, hit.t, [&](std::uint32_t first, std::uint32_t count) {
        for (std::uint32_t slot = first; slot < first + count; ++slot) test(instances_[slot], ray, hit, bestOrder);
    });
    return bestOrder >= 0;
}

PacketPairFound SceneBvh::intersectPacketPair(const PacketPair& pair, PacketPairHits& hits) const {
    // A lone object walks its tree with both packets in turn; anything else
    // takes the packets one after the other.
    if (const Object3D* object = loneObject()) return object->intersectPacketPair(pair, hits);
    return Object3D::intersectPacketPair(pair, hits);
}

LaneMask SceneBvh::intersectPacket(const RayPacket& packet, LaneMask lanes, Hit* hits) const {
    if (const Object3D* object = loneObject()) return object->intersectPacket(packet, lanes, hits);
    int bestOrder[kPacketSize];
    std::fill(bestOrder, bestOrder + kPacketSize, -1);
    for (const Instance& plane : planes_) testPacket(plane, packet, lanes, hits, bestOrder);
    if (instances_.size() == 1) {
        testPacket(instances_[0], packet, lanes, hits, bestOrder);
    } else {
        // The walk's bounds: each lane's best t so far.
        Real tMax[kPacketSize] = {};
        const auto copyBounds = [&](LaneMask rest) {
            for (; rest != 0; rest &= rest - 1) tMax[std::countr_zero(rest)] = hits[std::countr_zero(rest)].t;
        };
        copyBounds(lanes);
        top_.traversePacket(packet, lanes, tMax, [&](std::uint32_t first, std::uint32_t count, LaneMask active) {
            for (std::uint32_t slot = first; slot < first + count; ++slot)
                testPacket(instances_[slot], packet, active, hits, bestOrder);
            copyBounds(active);
        }, [](std::uint32_t, std::uint32_t) {});
    }
    LaneMask found = 0;
    for (int k = 0; k < kPacketSize; ++k)
        if (bestOrder[k] >= 0) found |= 1u << k;
    return found & lanes;
}

}  // namespace raycast
