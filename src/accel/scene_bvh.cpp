#include "raycast/accel/scene_bvh.h"

#include <algorithm>
#include <bit>
#include <unordered_map>
#include <unordered_set>

#include "accel/bvh_packet.h"

namespace raycast {

// Turns the objects' hand-over into instances: bounded ones for the top
// tree, unbounded ones aside, meshes as MeshInstances of one tree per
// distinct geometry; each with the Transforms above it and its file order.
// With a region, primitives that no ray of it can reach are left out: only
// where no Transform is above them, so that the test sees the very
// coordinates the rays meet (a Transform's rounding is not bounded here).
class SceneBvh::Flattener final : public PrimitiveSink {
public:
    Flattener(SceneBvh& bvh, int threads, const RayFrustum* region, std::optional<BvhBuild> build,
              const ScreenView* screen)
        : bvh_(bvh), threads_(threads), build_(build), screen_(screen) {
        if (region) sides_ = region->sides();
    }

    std::vector<Instance> boundedInstances;

    void bounded(const Object3D& primitive, const Bounds3& box, std::size_t triangles) override {
        const int order = nextOrder_++;
        if (!reachable(box)) return;
        bvh_.triangles_ += triangles;
        boundedInstances.push_back({&primitive, chain_, order, box});
    }
    void unbounded(const Object3D& primitive) override {
        bvh_.planes_.push_back({&primitive, chain_, nextOrder_++});
    }
    // Trees are built once every instance of their geometry is known.
    void mesh(const Object3D& object, const MeshData& data, int material) override {
        meshes_.push_back({&object, &data, material, chain_, nextOrder_++});
        underTransform_[&data] |= !chain_.empty();
    }
    void enterTransform(const Transform& transform) override { chain_.push_back(&transform); }
    void leaveTransform() override { chain_.pop_back(); }
    void enterGroup(const Object3D&) override {}
    void leaveGroup() override {}

    // One tree per distinct geometry, over the faces some instance's rays can
    // reach, and the instances of the trees that have any; with a screen
    // view, bins instead for a geometry never under a Transform.
    void addMeshes() {
        std::unordered_map<const MeshData*, const MeshBvh*> trees;
        for (const MeshUse& use : meshes_) {
            if (screen_ && addBins(use)) continue;
            const auto [it, added] = trees.try_emplace(use.data, nullptr);
            if (added) it->second = buildTree(*use.data);
            if (it->second->triangleCount() == 0) continue;
            bvh_.meshInstances_.push_back(std::make_unique<MeshInstance>(*it->second, use.material));
            bvh_.triangles_ += it->second->triangleCount();
            boundedInstances.push_back({bvh_.meshInstances_.back().get(), use.chain, use.order, it->second->bounds()});
        }
    }

private:
    struct MeshUse {
        const Object3D* object;
        const MeshData* data;
        int material;
        std::vector<const Transform*> chain;
        int order;
    };

    // The bins of a use of a geometry, unless they would cost more than its
    // tree (ScreenBins::worthIt: then false). Of its uses under no Transform
    // only the first: a later one meets each ray at the same t on the same
    // face, and loses each such tie by its file order, so it is never seen.
    bool addBins(const MeshUse& use) {
        if (use.chain.empty() && binnedInWorld_.contains(use.data)) return true;
        auto bins = std::make_unique<ScreenBins>(*use.data, use.chain, use.material, use.order, *screen_, threads_);
        if (!bins->worthIt()) return false;
        if (use.chain.empty()) binnedInWorld_.insert(use.data);
        bvh_.screens_.push_back(std::move(bins));
        bvh_.binned_.push_back({use.object, use.chain, use.order});
        bvh_.triangles_ += use.data->faces.size();
        return true;
    }

    bool reachable(const Bounds3& box) const { return !sides_ || !chain_.empty() || sides_->mayHold(box); }

    // All faces when some use of the geometry is under a Transform (or there
    // is no region), else those whose boxes the region may hold.
    const MeshBvh* buildTree(const MeshData& data) {
        const bool all = !sides_ || underTransform_[&data];
        std::vector<std::uint32_t> faces;
        if (!all)
            for (std::size_t f = 0; f < data.faces.size(); ++f)
                if (sides_->mayHold(faceBounds(data, f))) faces.push_back(static_cast<std::uint32_t>(f));
        const BvhBuild build = build_.value_or(meshBuildFor(all ? data.faces.size() : faces.size()));
        bvh_.meshes_.push_back(std::make_unique<MeshBvh>(data, threads_, all ? nullptr : &faces, build));
        return bvh_.meshes_.back().get();
    }

    SceneBvh& bvh_;
    int threads_;
    std::optional<FrustumSides> sides_;  // of the region, if any
    std::optional<BvhBuild> build_;  // none: by meshBuildFor
    std::vector<const Transform*> chain_;
    int nextOrder_ = 0;
    std::vector<MeshUse> meshes_;
    std::unordered_map<const MeshData*, bool> underTransform_;  // some use of the geometry is under a Transform
    const ScreenView* screen_;
    std::unordered_set<const MeshData*> binnedInWorld_;  // geometries binned under no Transform
};

SceneBvh::SceneBvh(const Group& root, int threads, const RayFrustum* region, std::optional<BvhBuild> meshBuild,
                   std::optional<PinholeFrame> view, const ScreenView* screen)
    : root_(root) {
    Flattener flattener(*this, threads, region, meshBuild, screen);
    root.handOver(flattener);
    flattener.addMeshes();
    const std::vector<Instance>& bounded = flattener.boundedInstances;
    std::vector<Bounds3> boxes(bounded.size());
    for (std::size_t i = 0; i < bounded.size(); ++i) boxes[i] = worldBounds(bounded[i]);
    top_ = Bvh(bounded.size(), [&](std::size_t i) { return boxes[i]; }, threads);
    for (const std::uint32_t i : top_.order()) {
        instances_.push_back(bounded[i]);
        instances_.back().worldBox = boxes[i];
        if (!bounded[i].chain.empty()) instances_.back().carried = carriedToWorld(bounded[i]);
    }
    if (view) project(*view);
}

void SceneBvh::project(const PinholeFrame& view) {
    view_ = view;
    for (Instance& instance : instances_)
        instance.window = instance.carried ? view.windowOf(*instance.carried) : view.windowOf(instance.worldBox);
    const LargeVector<BvhNode>& nodes = top_.nodes();
    topWindows_.resize(nodes.size() * BvhNode::kWidth);
    for (std::size_t n = 0; n < nodes.size(); ++n)
        for (int c = 0; c < BvhNode::kWidth; ++c)
            topWindows_[n * BvhNode::kWidth + c] = view.windowOf(nodes[n].childBox(c));
}

Bounds3 SceneBvh::worldBounds(const Instance& instance) {
    Bounds3 b = instance.box;
    // Innermost Transform first, as the object reaches the world.
    for (auto t = instance.chain.rbegin(); t != instance.chain.rend(); ++t) b = b.transformed((*t)->objectToWorld());
    return b;
}

CarriedBox SceneBvh::carriedToWorld(const Instance& instance) {
    CarriedBox b(instance.box);
    for (auto t = instance.chain.rbegin(); t != instance.chain.rend(); ++t) b = b.carried((*t)->objectToWorld());
    return b;
}

bool SceneBvh::mayReach(const RayFrustum& region, const Instance& instance, bool boxTested, bool byWindow) {
    const ImageWindow* window = byWindow ? windowIn(instance.window) : nullptr;
    if (instance.carried) return region.mayHold(*instance.carried, window);
    return boxTested || region.mayHold(instance.worldBox, window);
}

std::size_t SceneBvh::binEntryCount() const {
    std::size_t n = 0;
    for (const auto& bins : screens_) n += bins->entryCount();
    return n;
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

void SceneBvh::testPacket(const Instance& instance, const PacketPair& pair, PairLanes lanes, PacketPairHits& best,
                          PairOrders& bestOrder) const {
    // The best hits are the object's bounds, in place: an object replaces a
    // hit whole where it finds one. Where a later instance holds the best
    // hit, the bound is raised (searchBound) and, unless replaced, restored.
    const PairLanes raised{laneBitsOf(bestOrder[0] > instance.fileOrder), laneBitsOf(bestOrder[1] > instance.fileOrder)};
    Real before[2][kPacketSize];
    for (int p = 0; p < 2; ++p)
        for (LaneMask rest = raised[p] & lanes[p]; rest != 0; rest &= rest - 1) {
            const int k = std::countr_zero(rest);
            before[p][k] = best[p][k].t;
            best[p][k].t = searchBound(best[p][k], bestOrder[p][k], instance.fileOrder);
        }
    const PairLanes found = instance.chain.empty() ? instance.object->intersectPacket(pair, lanes, best)
                                                   : instance.object->intersectPacket(inObjectSpace(instance, pair), lanes, best);
    for (int p = 0; p < 2; ++p) {
        for (LaneMask rest = raised[p] & lanes[p] & ~found[p]; rest != 0; rest &= rest - 1)
            best[p][std::countr_zero(rest)].t = before[p][std::countr_zero(rest)];
        for (LaneMask rest = found[p]; rest != 0; rest &= rest - 1) {
            const int k = std::countr_zero(rest);
            for (auto t = instance.chain.rbegin(); t != instance.chain.rend(); ++t)
                best[p][k].normal = (*t)->normalToWorld(best[p][k].normal);
            bestOrder[p][k] = instance.fileOrder;
        }
    }
}

PacketPair SceneBvh::inObjectSpace(const Instance& instance, const PacketPair& pair) {
    PacketPair local;
    if (pair.region) {
        // Every ray leaves the region's apex: its origin is carried once.
        Vec3 origin = pair.region->apex();
        for (const Transform* t : instance.chain) origin = t->pointToObject(origin);
        for (int p = 0; p < 2; ++p)
            for (int k = 0; k < kPacketSize; ++k) local.packets[p].rays[k] = {origin, pair.packets[p].rays[k].direction};
        for (const Transform* t : instance.chain)
            for (RayPacket& packet : local.packets)
                for (Ray& ray : packet.rays) ray.direction = t->directionToObject(ray.direction);
        return local;
    }
    for (int p = 0; p < 2; ++p) {
        PacketComponents rays(pair.packets[p]);
        for (const Transform* t : instance.chain) t->toObject(rays);
        rays.storeTo(local.packets[p]);
    }
    return local;
}

bool SceneBvh::intersect(const Ray& ray, Hit& hit) const {
    // One ray is the pair query with one lane.
    PacketPair pair{};
    pair.packets[0].rays[0] = ray;
    PacketPairHits hits{};
    hits[0][0] = hit;
    if (!intersectPacket(pair, {1u, 0u}, hits)[0]) return false;
    hit = hits[0][0];
    return true;
}

PairLanes SceneBvh::intersectPacket(const PacketPair& pair, PairLanes lanes, PacketPairHits& hits) const {
    PairOrders bestOrder = {PacketOrders{} - 1, PacketOrders{} - 1};
    for (const Instance& mesh : binned_) testPacket(mesh, pair, lanes, hits, bestOrder);
    searchPair(pair, lanes, hits, bestOrder);
    return {laneBitsOf(bestOrder[0] >= 0) & lanes[0], laneBitsOf(bestOrder[1] >= 0) & lanes[1]};
}

void SceneBvh::searchPair(const PacketPair& pair, PairLanes lanes, PacketPairHits& hits, PairOrders& bestOrder) const {
    // The region is the world's: it speaks for planes under no Transform.
    for (const Instance& plane : planes_)
        if (!pair.region || !plane.chain.empty() || plane.object->mayMeet(*pair.region))
            testPacket(plane, pair, lanes, hits, bestOrder);
    walkTop(pair, pair.region && view_ && pair.region->frame == *view_, lanes, hits, bestOrder);
}

const ScreenBins& SceneBvh::binsOf(int fileOrder) const {
    return **std::lower_bound(screens_.begin(), screens_.end(), fileOrder,
                              [](const auto& bins, int order) { return bins->fileOrder() < order; });
}

bool SceneBvh::mayHit(const PixelRect& rect) const {
    if (!instances_.empty() || !planes_.empty()) return true;
    for (const auto& bins : screens_)
        if (bins->lists(rect)) return true;
    return false;
}

void SceneBvh::intersectBlock(const BlockRays& rays, BlockHits& hits) const {
    // Blocks that no bin lists a face for (most of a frame around a small
    // mesh) need no search.
    std::unique_ptr<BlockSearch> search;
    for (const auto& bins : screens_)
        if (bins->lists(rays.rect)) {
            if (!search) search = std::make_unique<BlockSearch>(rays);
            bins->search(*search);
        }
    // The bins' hits, then the rest of the scene pair by pair from them.
    const bool more = !instances_.empty() || !planes_.empty();
    // A face is hit on several pixels of a block, not always one after
    // another: its normal and material are kept for the next, in a slot
    // chosen by the low bits of its number.
    struct Kept {
        int order = -1;
        std::uint32_t face = 0;
        Vec3 normal;
        int material = -1;
    };
    constexpr std::uint32_t kKept = 32;
    Kept kept[kKept];
    const auto setHit = [&](Hit& to, int order, int pixel) {
        const std::uint32_t face = search->face[pixel];
        Kept& slot = kept[face % kKept];
        if (slot.order != order || slot.face != face) {
            const Hit hit = binsOf(order).hitOf(search->t[pixel], face);
            slot.order = order, slot.face = face, slot.normal = hit.normal, slot.material = hit.material;
        }
        to.set(search->t[pixel], slot.normal, slot.material, false);
    };
    for (int py = 0; py < kBlockPacketsY; ++py)
        for (int q = 0; q < kBlockPacketsX / 2; ++q) {
            const PairLanes lanes = rays.lanesOfPair(q, py);
            PacketPairHits& pairHits = hits.pairs[py][q];
            PairOrders bestOrder = {PacketOrders{} - 1, PacketOrders{} - 1};
            for (int p = 0; p < 2; ++p)
                for (LaneMask rest = lanes[p]; rest != 0; rest &= rest - 1) {
                    const int k = std::countr_zero(rest), pixel = BlockShears::pixelOf(2 * q + p, py, k);
                    const int order = search ? search->order[pixel] : -1;
                    if (order >= 0)
                        setHit(pairHits[p][k], order, pixel);
                    else
                        pairHits[p][k] = Hit{};
                    bestOrder[p][k] = order;
                }
            if (more) searchPair(rays.pairs[py][q], lanes, pairHits, bestOrder);
        }
}

void SceneBvh::walkTop(const PacketPair& pair, bool byWindow, PairLanes lanes, PacketPairHits& hits,
                       PairOrders& bestOrder) const {
    if (pair.region) {
        // Each instance the region may reach gets every lane: its own tests
        // (a mesh's walk, a sphere's quadratic) cull the rays.
        const RayFrustum& region = *pair.region;
        const auto mayHold = [&](std::size_t child, const Bounds3& box) {
            return region.mayHold(box, byWindow ? windowIn(topWindows_[child]) : nullptr);
        };
        top_.visitMeeting(mayHold, [&](std::uint32_t first, std::uint32_t count) {
                              // A leaf of one in a tree of several was tested by its box.
                              const bool boxTested = count == 1 && !top_.isOneLeaf();
                              for (std::uint32_t slot = first; slot < first + count; ++slot)
                                  if (mayReach(region, instances_[slot], boxTested, byWindow))
                                      testPacket(instances_[slot], pair, lanes, hits, bestOrder);
                          });
        return;
    }
    // The two packets walk the top tree in turn; each instance is handed the
    // lanes of both that meet it (both at once in a tree of one leaf, so that
    // a mesh then walks its own tree with the two in turn).
    const auto raysOf = [&](int p) { return [&pair, p](int k) -> const Ray& { return pair.packets[p].rays[k]; }; };
    const auto boundsOf = [&](int p) { return [&hits, p](int k) { return hits[p][k].t; }; };
    top_.traversePair<kPacketSize>(
        raysOf(0), lanes[0], boundsOf(0), raysOf(1), lanes[1], boundsOf(1),
        [&](std::uint32_t first, std::uint32_t count, LaneMask inA, LaneMask inB) {
            for (std::uint32_t slot = first; slot < first + count; ++slot)
                testPacket(instances_[slot], pair, {inA, inB}, hits, bestOrder);
        },
        [](std::uint32_t, std::uint32_t) {});
}

}  // namespace raycast
