#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "raycast/accel/bvh.h"
#include "raycast/scene/mesh_data.h"
#include "raycast/scene/object3d.h"

namespace raycast {

struct WatertightRay;

// The box of one face of a mesh.
Bounds3 faceBounds(const MeshData& data, std::size_t face);

// A MeshData's triangles under a BVH, built once per distinct geometry and
// shared by every Mesh that uses it (each through a MeshInstance, with its
// own material, which the caller passes in and the hit carries). It reports
// exactly the hit Mesh::intersect (brute force) reports: the same arithmetic
// per triangle, and among equal t the lowest face index, as the brute-force
// loop's strict comparison gives.
class MeshBvh {
public:
    // Over all of the geometry's faces, or only those listed in `faces`
    // (ascending; the hits keep the faces' own indices for the tie-break).
    MeshBvh(const MeshData& data, int threads, const std::vector<std::uint32_t>* faces = nullptr,
            BvhBuild build = BvhBuild::kSah);
    // Object3D's two queries (object3d.h), hits given `material`.
    bool intersect(const Ray& ray, Hit& hit, int material) const;
    PairLanes intersectPacket(const PacketPair& pair, PairLanes lanes, PacketPairHits& hits, int material) const;

    Bounds3 bounds() const;
    std::size_t nodeCount() const { return bvh_.nodes().size(); }
    std::size_t triangleCount() const { return triangles_.size(); }
    const MeshData& data() const { return data_; }

private:
    // One triangle per BVH slot, its vertex indices and its face index: leaves
    // read a contiguous run.
    struct SlotTriangle {
        std::uint32_t v0, v1, v2, face;
    };

    Hit hitOf(Real t, std::uint32_t slot, int material) const;
    // The slots' triangles, in chunks on `threads` threads.
    static LargeArray<SlotTriangle> slotTriangles(const MeshData& data, const Bvh& bvh,
                                                  const std::vector<std::uint32_t>* faces, int threads);

    // The origins and shears of a packet's rays, kRealLanes to a group.
    struct PacketShear {
        static constexpr int kGroups = kPacketSize / kRealLanes;
        RealLanes origin[kGroups][3];
        RealLanes sx[kGroups], sy[kGroups], sz[kGroups];
        PacketShear(const RayPacket& packet, LaneMask lanes, const WatertightRay* shears);
    };
    // The nearest hits so far of a group of rays.
    struct LaneNearest {
        RealLanes t{}, bound{};  // bound: t, or just above it once a face is found (for the tie-break)
        MaskLanes found{};
        std::uint32_t face[kRealLanes] = {}, slot[kRealLanes] = {};
        LaneNearest() = default;
        explicit LaneNearest(const Real* tMax);
        // A hit at t on `face` is nearer than lane l's so far, or as near on a
        // lower face (the brute-force loop's order): the one tie-break rule of
        // every leaf test.
        bool beatenBy(int l, Real hitT, std::uint32_t hitFace) const {
            return !found[l] || hitT < t[l] || (hitT == t[l] && hitFace < face[l]);
        }
        // Lane l's ray now hits the triangle of `slot` at t.
        void take(int l, Real hitT, std::uint32_t hitSlot, std::uint32_t hitFace) {
            t[l] = hitT;
            bound[l] = nextUp(hitT);  // once a face is found, an equal t may still win with a lower face index
            face[l] = hitFace;
            slot[l] = hitSlot;
            found[l] = -1;
        }
    };
    // Tests slots [first, first + count) against each ray of `rays` (lanes of
    // the packet), a register of triangles at a time.
    template <int Kx, int Ky, int Kz>
    void testTrianglesLanes(const RayPacket& packet, const WatertightRay* shears, LaneMask rays, std::uint32_t first,
                            std::uint32_t count, LaneNearest* groups, Real* tMax) const;
    template <int Kx, int Ky, int Kz>
    void testSlotsLanes(const PacketShear& shear, int group, LaneMask inGroup, std::uint32_t first,
                        std::uint32_t count, LaneNearest& nearest, Real* tMax) const;

    struct PacketQuery;
    // A leaf's slots against the query's rays `active`; Kx, Ky, Kz are the
    // permutation of its first ray.
    template <int Kx, int Ky, int Kz>
    void testLeaf(PacketQuery& query, std::uint32_t first, std::uint32_t count, LaneMask active) const;
    // The leaf's slots against the lanes `inGroup` of group g, whatever
    // their permutations.
    void testByPermutation(PacketQuery& query, int g, LaneMask inGroup, std::uint32_t first,
                           std::uint32_t count) const;
    // One packet's rays of `lanes` through the tree, alone.
    LaneMask intersectOne(const RayPacket& packet, LaneMask lanes, Hit* hits, int material) const;
    // The query's packet alone through the tree.
    void walk(PacketQuery& query) const;
    // Writes the query's hits into hits[k]; returns their lanes.
    LaneMask foundHits(const PacketQuery& query, Hit* hits, int material) const;
    void prefetchSlots(std::uint32_t first, std::uint32_t count) const;

    const MeshData& data_;
    const LargeVector<Vec3>& vertices_;
    Bvh bvh_;
    const LargeArray<SlotTriangle> triangles_;
};

// One Mesh as SceneBvh sees it: the shared tree of its geometry, hit with the
// Mesh's material.
class MeshInstance final : public Object3D {
public:
    MeshInstance(const MeshBvh& tree, int material) : tree_(tree), material_(material) {}
    bool intersect(const Ray& ray, Hit& hit) const override;
    PairLanes intersectPacket(const PacketPair& pair, PairLanes lanes, PacketPairHits& hits) const override;
    void handOver(PrimitiveSink& sink) const override { sink.mesh(*this, tree_.data(), material_); }
    const char* kind() const override { return "TriangleMesh"; }

private:
    const MeshBvh& tree_;
    int material_;
};

}  // namespace raycast
