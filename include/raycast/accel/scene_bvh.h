#pragma once
#include <cstddef>
#include <memory>
#include <optional>
#include <vector>

#include "raycast/accel/bvh.h"
#include "raycast/accel/mesh_bvh.h"
#include "raycast/accel/screen_bins.h"
#include "raycast/core/frustum.h"
#include "raycast/scene/group.h"
#include "raycast/scene/transform.h"

namespace raycast {

// The build of a mesh tree over `triangles` triangles when none is asked
// for: the Morton build from kMortonFromTriangles on, where for a frame its
// build saves more than its looser boxes cost the rays (measured at 1920x1080,
// one sample per pixel: docs/PERFORMANCE.md), else the SAH.
constexpr std::size_t kMortonFromTriangles = 500000;
constexpr BvhBuild meshBuildFor(std::size_t triangles) {
    return triangles >= kMortonFromTriangles ? BvhBuild::kMorton : BvhBuild::kSah;
}

// The accelerated view of a scene's Group, two levels deep: nested Groups are
// flattened into a list of instances (a primitive and the Transforms above
// it), a top-level BVH over the instances' world boxes, and one BVH per
// distinct mesh geometry, shared by the Meshes that use it (each instance
// with its own Transforms and material).
// Planes, being unbounded, are tested outside the tree. Hits equal those of
// Group::intersect, the brute-force reference, byte for byte: the same
// arithmetic per primitive and per Transform, and among equal t the instance
// that comes first in the file.
//
// With a ScreenView (a render's camera rays only), a mesh none of whose uses
// is under a Transform gets screen bins instead of a tree (screen_bins.h),
// and the view answers a block's rays at once (BlockQuery): the bins first,
// then the rest of the scene pair by pair from their hits. Other rays still
// get exact answers, the binned meshes tested face by face.
class SceneBvh final : public Object3D, public BlockQuery {
public:
    // With `region`, the view serves only rays inside it (primary rays of a
    // band of pixels: PerspectiveCamera::frustum): what none of them can
    // reach is left out of the trees. The mesh trees are built by `meshBuild`,
    // or without it each by meshBuildFor its triangle count (the top tree,
    // over few instances, always by the SAH). With `view`, the frame the
    // pairs' regions come from (the camera's), what the top tree holds is
    // projected onto its image plane once (PinholeFrame::windowOf), and a
    // region of that frame meets a box where the windows overlap.
    SceneBvh(const Group& root, int threads, const RayFrustum* region = nullptr,
             std::optional<BvhBuild> meshBuild = std::nullopt, std::optional<PinholeFrame> view = std::nullopt,
             const ScreenView* screen = nullptr);
    bool intersect(const Ray& ray, Hit& hit) const override;
    PairLanes intersectPacket(const PacketPair& pair, PairLanes lanes, PacketPairHits& hits) const override;
    // Whether intersectBlock has bins to search (some mesh was binned).
    bool answersBlocks() const { return !screens_.empty(); }
    // For the rays of the ScreenView's render only.
    void intersectBlock(const BlockRays& rays, BlockHits& hits) const override;
    // False where no bin lists a face and nothing else is in the scene.
    bool mayHit(const PixelRect& rect) const override;
    // The top tree and the planes are tested by the region, a lone object
    // too: by its window that costs four comparisons a pair, where a mesh's
    // walk would first test its root's boxes against every ray.
    bool usesRegion() const override {
        return !instances_.empty() || !planes_.empty();
    }
    // The view hands over what it views.
    void handOver(PrimitiveSink& sink) const override { root_.handOver(sink); }
    const char* kind() const override { return root_.kind(); }

    std::size_t objectCount() const { return instances_.size() + planes_.size() + binned_.size(); }
    // The entries of the screen bins: a face once for each block it is listed in.
    std::size_t binEntryCount() const;
    std::size_t triangleCount() const { return triangles_; }
    std::size_t nodeCount() const;

private:
    struct Instance {
        const Object3D* object;                 // a bounded primitive, a MeshInstance or an unbounded one
        std::vector<const Transform*> chain;    // outermost first
        int fileOrder;                          // position in a depth-first walk of the Group
        Bounds3 box{};                          // in the object's space; unused for unbounded ones
        Bounds3 worldBox{};                     // around it in the world (worldBounds)
        std::optional<CarriedBox> carried{};    // under Transforms: its box carried to the world
        std::optional<ImageWindow> window{};    // in the view: of `carried` if any, else of `worldBox`
    };
    // Collects the instances from the objects' hand-over (scene_bvh.cpp).
    class Flattener;

    static Bounds3 worldBounds(const Instance& instance);
    static CarriedBox carriedToWorld(const Instance& instance);
    // The region may reach the instance: by its box carried to the world
    // where Transforms rotate it, else by its world box (unless `boxTested`);
    // by their windows `byWindow` (the region is of the view).
    static bool mayReach(const RayFrustum& region, const Instance& instance, bool boxTested, bool byWindow);
    // The window a region of the view tests in place of a box's sides, if the
    // box has one (boxes astride the camera plane have none).
    static const ImageWindow* windowIn(const std::optional<ImageWindow>& window) {
        return window ? &*window : nullptr;
    }
    // The windows in the view of the instances and of the top tree's boxes.
    void project(const PinholeFrame& view);
    // Per lane, the file order of the instance that holds the best hit (-1: none).
    using PacketOrders = Lanes<std::int32_t, kPacketSize>;
    using PairOrders = PacketOrders[2];
    // Tries one instance against the best hits so far of the rays of `lanes`
    // (with their file orders), through the object's packet test, in the
    // object's space.
    void testPacket(const Instance& instance, const PacketPair& pair, PairLanes lanes, PacketPairHits& best,
                    PairOrders& bestOrder) const;
    // The best hits among the planes and the top tree's instances, from
    // those found so far (with their file orders).
    void searchPair(const PacketPair& pair, PairLanes lanes, PacketPairHits& hits, PairOrders& bestOrder) const;
    // The screen bins of the object of `fileOrder`.
    const ScreenBins& binsOf(int fileOrder) const;
    // The top tree's walk: by the pair's region when it has one (one test a
    // box for all its rays), else ray by ray.
    void walkTop(const PacketPair& pair, bool byWindow, PairLanes lanes, PacketPairHits& hits,
                 PairOrders& bestOrder) const;
    // The rays under the instance's Transforms, in its object's space (all
    // lanes: those not in use hold rays too, and cost nothing more).
    static PacketPair inObjectSpace(const Instance& instance, const PacketPair& pair);

    std::vector<std::unique_ptr<MeshBvh>> meshes_;  // one per distinct geometry
    std::vector<std::unique_ptr<MeshInstance>> meshInstances_;
    std::vector<Instance> instances_;  // bounded ones, in top-level BVH slot order
    std::vector<Instance> planes_;
    std::vector<std::unique_ptr<ScreenBins>> screens_;  // by file order
    std::vector<Instance> binned_;  // the binned meshes, for rays of other callers
    Bvh top_;
    std::optional<PinholeFrame> view_;
    std::vector<std::optional<ImageWindow>> topWindows_;  // by visitMeeting's child numbers
    std::size_t triangles_ = 0;
    const Group& root_;
};

}  // namespace raycast
