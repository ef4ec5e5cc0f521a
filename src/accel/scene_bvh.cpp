#include "raycast/accel/scene_bvh.h"

#include <algorithm>
#include <bit>
#include <unordered_map>

#include "accel/bvh_packet.h"

namespace raycast {

// Turns the objects' hand-over into instances: bounded ones for the top
// tree, unbounded ones aside, meshes as MeshInstances of one tree per
// distinct geometry; each with the Transforms above it and its file order.
class SceneBvh::Flattener final : public PrimitiveSink {
public:
    Flattener(SceneBvh& bvh, int threads) : bvh_(bvh), threads_(threads) {}

    std::vector<Instance> boundedInstances;

    void bounded(const Object3D& primitive, const Bounds3& box, std::size_t triangles) override {
        bvh_.triangles_ += triangles;
        boundedInstances.push_back({&primitive, chain_, nextOrder_++, box});
    }
    void unbounded(const Object3D& primitive) override {
        bvh_.planes_.push_back({&primitive, chain_, nextOrder_++, {}});
    }
    void mesh(const Object3D&, const MeshData& data, int material) override {
        const MeshBvh& tree = treeOf(data);
        bvh_.meshInstances_.push_back(std::make_unique<MeshInstance>(tree, material));
        bounded(*bvh_.meshInstances_.back(), tree.bounds(), tree.triangleCount());
    }
    void enterTransform(const Transform& transform) override { chain_.push_back(&transform); }
    void leaveTransform() override { chain_.pop_back(); }
    void enterGroup(const Object3D&) override {}
    void leaveGroup() override {}

private:
    const MeshBvh& treeOf(const MeshData& data) {
        const auto [it, added] = trees_.try_emplace(&data, nullptr);
        if (added) {
            bvh_.meshes_.push_back(std::make_unique<MeshBvh>(data, threads_));
            it->second = bvh_.meshes_.back().get();
        }
        return *it->second;
    }

    SceneBvh& bvh_;
    int threads_;
    std::vector<const Transform*> chain_;
    int nextOrder_ = 0;
    std::unordered_map<const MeshData*, const MeshBvh*> trees_;  // each distinct geometry's tree
};

SceneBvh::SceneBvh(const Group& root, int threads) : root_(root) {
    Flattener flattener(*this, threads);
    root.handOver(flattener);
    const std::vector<Instance>& bounded = flattener.boundedInstances;
    top_ = Bvh(bounded.size(), [&](std::size_t i) { return worldBounds(bounded[i]); }, threads);
    for (const std::uint32_t i : top_.order()) instances_.push_back(bounded[i]);
}

Bounds3 SceneBvh::worldBounds(const Instance& instance) {
    Bounds3 b = instance.box;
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
