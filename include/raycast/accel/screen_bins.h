#pragma once
// Screen bins: what a mesh needs for the camera's rays of one render, in
// place of a tree (issue 18's "build only what the frame needs"). Each
// triangle's window (PinholeFrame::windowOf: the image-plane points whose
// rays may reach it, rounding and all) gives the pixels whose samples may
// reach it, and the triangle is listed in each block of the render that
// holds some of them, with those pixels; one astride the camera plane, which
// has no window, in each block whose rays may reach it, all its pixels. A block's rays then
// test only its list, each triangle against its own pixels, eight pixels of
// a row at a time, by the same watertight test as the trees' leaves
// (intersectTriangleSheared): the same t bit for bit, and the nearest kept
// by the same rule (least t, then file order, then face). The cost is a
// window per triangle and a test per pixel each triangle may cover; no tree.
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "raycast/core/hit.h"
#include "raycast/core/intersect.h"
#include "raycast/core/memory.h"
#include "raycast/scene/block_query.h"
#include "raycast/scene/camera.h"
#include "raycast/scene/mesh_data.h"
#include "raycast/scene/transform.h"

namespace raycast {

namespace bvh_build {
struct Chunks;  // src/accel/bvh_build.h: a range cut into chunks for threads
}

// Bins cost a test for every pixel each face's span covers, where a tree
// stops at the nearest hit: past this many tests a rendered pixel (a pile
// of that many layers of faces, or faces far larger than their pixels'
// share), --accel auto gives a mesh its tree instead.
constexpr double kMostBinTestsPerPixel = 64;

// The camera rays a render casts: through the points of its pixels' samples.
struct ScreenView {
    const PerspectiveCamera* camera;
    PixelRect rect;  // the rendered pixels
    // How far a sample's point may lie from its pixel (i, j) along each
    // axis: 0 for the course's ray through (i, j), 1/2 for --spp's.
    Real reach;
    // Past this many tests a rendered pixel a mesh is not binned
    // (ScreenBins::worthIt); infinity: every mesh is (--accel screen).
    double mostTestsPerPixel;
};

// A block's rays as one mesh's triangle tests read them, pixel by pixel
// (row by row, kBlockSize to a row, from the block's corner): in the mesh's
// space, their shared origin and each one's shear (WatertightRay), set up
// row by row as the mesh's faces need them (a small mesh needs a few rows).
struct BlockShears {
    static constexpr int kPixels = kBlockSize * kBlockSize, kPadded = kPixels + kRealLanes;
    Real origin[3];
    // Among the rows set up, the rays of the rect all have the permutation
    // `first` (the first ray's); each pixel's is in `permutation`.
    bool onePermutation = true;
    int first = 0;
    std::uint8_t permutation[kPixels];
    alignas(64) Real sx[kPadded], sy[kPadded], sz[kPadded];

    // The rays of `rays`, carried into object space by `chain` (outermost
    // first, as SceneBvh carries a pair's rays: the origin once); both must
    // outlive it. No row is set up yet.
    BlockShears(const BlockRays& rays, const std::vector<const Transform*>& chain);
    // Sets up rows y0 to y1 (from the block's corner) and the row after,
    // which a register read from a row's last pixels reaches into.
    void prepare(int y0, int y1);
    static int pixelOf(int px, int py, int k) {
        return (py * kPacketHeight + k / kPacketWidth) * kBlockSize + px * kPacketWidth + k % kPacketWidth;
    }

private:
    const BlockRays& rays_;
    const std::vector<const Transform*>& chain_;
    std::uint32_t ready_ = 0;  // bit y: row y is set up
    bool haveFirst_ = false;
};

// One block's search over all the screen bins: the rays, their shears in the
// world (made for the first mesh under no Transform that needs them), and
// per pixel the best hit so far and the bound of the next test.
struct BlockSearch {
    static constexpr int kPixels = BlockShears::kPixels;
    const BlockRays& rays;
    std::unique_ptr<BlockShears> world;
    alignas(64) Real bound[BlockShears::kPadded];  // the t a hit must be below: just above the best t, or infinity
    // The best hit's t, file order and face: order -1 for none, and then
    // t and face are not read (nor set).
    Real t[kPixels];
    int order[kPixels];
    std::uint32_t face[kPixels];

    explicit BlockSearch(const BlockRays& blockRays);
};

class ScreenBins {
public:
    // The faces of `data` with `material`, under the Transforms of `chain`
    // (outermost first), as the object of `fileOrder`.
    ScreenBins(const MeshData& data, std::vector<const Transform*> chain, int material, int fileOrder,
               const ScreenView& view, int threads);

    // Whether some face is listed for a pixel of `rect`.
    bool lists(const PixelRect& rect) const;
    // Tests the block's listed triangles against their pixels, keeping per
    // pixel the least (t, file order, face).
    void search(BlockSearch& block) const;
    // The hit of a pixel whose best is `face` at t (MeshBvh::hitOf's
    // normal, carried to the world as SceneBvh carries it).
    Hit hitOf(Real t, std::uint32_t face) const;
    // False when the faces' spans cover more than the view's
    // mostTestsPerPixel pixels a rendered pixel: then nothing is binned.
    bool worthIt() const { return worthIt_; }
    int fileOrder() const { return order_; }
    std::size_t entryCount() const { return entries_.size(); }

private:
    // A face and the pixels of one block its samples may reach (inclusive,
    // from the block's corner).
    struct Entry {
        std::uint32_t face;
        std::uint8_t x0, x1, y0, y1;
    };
    // The pixels of the render a face's samples may reach, inclusive.
    struct Span {
        int x0, x1, y0, y1;
        bool empty() const { return x0 > x1 || y0 > y1; }
    };
    // Spans as the two passes keep them, one a face: 64 bits, each end from
    // the render's corner in as many bits as the render's side needs (the
    // first pass's fresh memory, half that of four ints). An image of at most
    // 2^28 pixels (the scene parser's limit) needs 60 bits at most.
    class SpanPacking {
    public:
        explicit SpanPacking(const PixelRect& rect);
        bool fits() const { return fits_; }
        std::uint64_t pack(const Span& s) const;
        Span unpack(std::uint64_t packed) const;

    private:
        int x0_, y0_, xBits_, yBits_;
        bool fits_;
    };
    // The image-plane coordinates (focal units) of the ends of each pixel's
    // samples' reach, along x and along y, from the rect's corner.
    struct FocalTable {
        explicit FocalTable(const ScreenView& view);
        struct Axes {
            std::vector<Real> x, y;
        } below, above;  // of i - reach, of i + reach
        Real reach, focal, halfWidth, halfHeight;
        // Roughly the inverse of focalX (vertical false) or focalY: a first guess.
        Real toPixel(Real a, bool vertical) const { return a * focal + (vertical ? halfHeight : halfWidth); }
    };
    Span spanOf(const ImageWindow& window, const FocalTable& focal, Real pad) const;
    struct SpanSetUp {
        const PerspectiveCamera& camera;
        PinholeFrame frame;
        FocalTable focal;
        Real pad;  // the largest any pixel's region is moved out by
    };
    // A face listed for all the pixels of one block: one astride the camera
    // plane, which has no window.
    struct BlockOfFace {
        std::uint32_t face, block;
    };
    // Calls each(face, its span) for the faces of [begin, end) (empty for
    // those without a window), and whole(face, its corners in the world) for
    // those without one.
    template <typename Each, typename Whole>
    void forSpans(std::size_t begin, std::size_t end, const SpanSetUp& setUp, const Each& each,
                  const Whole& whole) const;
    // Calls each(block) for the blocks whose regions may meet `face`
    // (the corners of a face in the world), halving rectangles of blocks
    // from the whole render: the blocks a face without a window may reach.
    template <typename Each>
    void forBlocksReaching(const CarriedBox& face, const SpanSetUp& setUp, const Each& each) const;
    // What the first pass over the faces found, per chunk of faces: each
    // block's entries, the whole blocks of faces without a window, the
    // pixels covered.
    struct ChunkCounts {
        std::vector<std::vector<std::uint32_t>> entries;
        std::vector<std::vector<BlockOfFace>> wholeBlocks;
        std::vector<double> covered;
    };
    // The two passes: spans and counts (and whether bins are worth it), then entries.
    void bin(const ScreenView& view, int threads);
    // (`mostTests`: the tests past which nothing is binned.)
    ChunkCounts countSpans(const SpanSetUp& setUp, const bvh_build::Chunks& chunks, double mostTests,
                           const SpanPacking& packing, LargeArray<std::uint64_t>& spans) const;
    void fillEntries(const bvh_build::Chunks& chunks, const SpanPacking& packing,
                     const LargeArray<std::uint64_t>& spans, const ChunkCounts& counts);
    // Calls each(block index, bx, by) for the blocks a span overlaps.
    template <typename Each>
    void forBlocksOfSpan(const Span& s, const Each& each) const;
    // The face's corners in the world, rounding and all (as SceneBvh
    // carries an instance's box).
    CarriedBox inWorld(std::size_t face) const;
    // The pixels of block b inside the render, from its corner.
    PixelRect pixelsOfBlock(std::size_t b) const;
    template <int Kx, int Ky, int Kz>
    void testEntry(const BlockShears& rays, BlockSearch& block, std::uint32_t face, const PixelRect& pixels) const;
    void testEntryMixed(const BlockShears& rays, BlockSearch& block, std::uint32_t face,
                        const PixelRect& pixels) const;
    using Corners = std::array<const Vec3*, 3>;  // a face's, in data_
    // The face against pixel p's ray alone.
    template <int Kx, int Ky, int Kz>
    void testPixel(const BlockShears& rays, BlockSearch& block, std::uint32_t face, const Corners& corners,
                   int p) const;
    void offer(BlockSearch& block, int p, Real t, std::uint32_t face) const;
    // Calls each(block index, its corner minus rect's) for the bins' blocks overlapping `rect`.
    template <typename Each>
    void forBlocksOf(const PixelRect& rect, const Each& each) const;

    const MeshData& data_;
    std::vector<const Transform*> chain_;
    int material_, order_;
    PixelRect rect_;
    int blocksX_ = 0, blocksY_ = 0;
    std::vector<std::uint32_t> start_;  // block b's entries: [start_[b], start_[b + 1])
    LargeArray<Entry> entries_;
    bool worthIt_ = true;
};

}  // namespace raycast
