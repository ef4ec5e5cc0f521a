#include "raycast/accel/screen_bins.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

#include "accel/bvh_build.h"
#include "raycast/core/threads.h"

namespace raycast {

BlockShears::BlockShears(const BlockRays& rays, const std::vector<const Transform*>& chain)
    : rays_(rays), chain_(chain) {
    Vec3 from = rays.packet(0, 0).rays[0].origin;
    for (const Transform* t : chain) from = t->pointToObject(from);
    for (int a = 0; a < 3; ++a) origin[a] = from[a];
    // The padding: finite lanes (no ray), never in a span.
    for (int p = kPixels; p < kPadded; ++p) sx[p] = sy[p] = sz[p] = 0;
}

void BlockShears::prepare(int y0, int y1) {
    const PixelRect& rect = rays_.rect;
    for (int y = y0; y <= std::min(y1 + 1, kBlockSize - 1); ++y) {
        if ((ready_ >> y) & 1u) continue;
        ready_ |= 1u << y;
        const int py = y / kPacketHeight, row = y % kPacketHeight;
        // The row's pixels inside the rect: those whose permutations count.
        const int inRect = rect.y0 + y < rect.y1 ? rect.x1 - rect.x0 : 0;
        for (int px = 0; px < kBlockPacketsX; ++px) {
            // The row's rays of one packet lie side by side.
            const Ray* packetRow = rays_.packet(px, py).rays + row * kPacketWidth;
            for (int i = 0; i < kPacketWidth; ++i) {
                const int x = px * kPacketWidth + i, p = y * kBlockSize + x;
                Vec3 direction = packetRow[i].direction;
                for (const Transform* t : chain_) direction = t->directionToObject(direction);
                const WatertightRay shear(direction);
                sx[p] = shear.sx, sy[p] = shear.sy, sz[p] = shear.sz;
                permutation[p] = static_cast<std::uint8_t>(shear.permutation());
                if (x >= inRect) continue;
                if (!haveFirst_) first = permutation[p], haveFirst_ = true;
                onePermutation = onePermutation && permutation[p] == first;
            }
        }
    }
}

BlockSearch::BlockSearch(const BlockRays& blockRays) : rays(blockRays) {
    std::fill(std::begin(bound), std::end(bound), std::numeric_limits<Real>::infinity());
    std::fill(std::begin(order), std::end(order), -1);
}

ScreenBins::ScreenBins(const MeshData& data, std::vector<const Transform*> chain, int material, int fileOrder,
                       const ScreenView& view, int threads)
    : data_(data), chain_(std::move(chain)), material_(material), order_(fileOrder), rect_(view.rect) {
    bin(view, threads);
}

namespace {

// The least i in [lo, hi] with holds(i), for a test false up to some i and
// true from there on; hi + 1 if none. `guess` only saves steps.
template <typename Holds>
int firstHolding(int lo, int hi, Real guess, const Holds& holds) {
    int i = guess >= lo ? (guess <= hi ? static_cast<int>(guess) : hi + 1) : lo;
    while (i <= hi && !holds(i)) ++i;
    while (i > lo && holds(i - 1)) --i;
    return i;
}

}  // namespace

ScreenBins::FocalTable::FocalTable(const ScreenView& view) {
    const PixelRect& rect = view.rect;
    const PerspectiveCamera& camera = *view.camera;
    const Real r = view.reach;
    for (int i = rect.x0; i < rect.x1; ++i) below.x.push_back(camera.focalX(i - r)), above.x.push_back(camera.focalX(i + r));
    for (int j = rect.y0; j < rect.y1; ++j) below.y.push_back(camera.focalY(j - r)), above.y.push_back(camera.focalY(j + r));
    reach = r;
    focal = camera.focal();
    halfWidth = Real(camera.width()) / 2;
    halfHeight = Real(camera.height()) / 2;
}

ScreenBins::Span ScreenBins::spanOf(const ImageWindow& window, const FocalTable& focal, Real pad) const {
    // Pixel i's samples lie at x in [i - reach, i + reach], their image-plane
    // points (focalX is monotone) in [focalX(i - reach), focalX(i + reach)],
    // and a region of them has its window moved out by at most `pad`
    // (PerspectiveCamera::frustum): pixel i may reach the window only where
    // focalX(i + reach) + pad >= left and focalX(i - reach) - pad <= right.
    const auto range = [&](const std::vector<Real>& above, const std::vector<Real>& below, int from, Real lo, Real hi,
                           bool vertical) {
        const int last = static_cast<int>(above.size()) - 1;
        // The guesses invert focalX: i + reach >= toPixel(lo - pad), i - reach > toPixel(hi + pad).
        const int first = firstHolding(0, last, std::ceil(focal.toPixel(lo - pad, vertical) - focal.reach) - from,
                                       [&](int i) { return above[i] + pad >= lo; });
        const int end = firstHolding(0, last, std::floor(focal.toPixel(hi + pad, vertical) + focal.reach) + 1 - from,
                                     [&](int i) { return !(below[i] - pad <= hi); });
        return std::pair{from + first, from + end - 1};
    };
    const auto [x0, x1] = range(focal.above.x, focal.below.x, rect_.x0, window.left, window.right, false);
    const auto [y0, y1] = range(focal.above.y, focal.below.y, rect_.y0, window.bottom, window.top, true);
    return {x0, x1, y0, y1};
}

ScreenBins::SpanPacking::SpanPacking(const PixelRect& rect)
    : x0_(rect.x0), y0_(rect.y0), xBits_(std::bit_width(unsigned(rect.width()))),
      yBits_(std::bit_width(unsigned(rect.height()))), fits_(2 * (xBits_ + yBits_) <= 64) {}

// From the corner: the first pixel and one past the last, each in [0, side];
// an empty span is 0 (first and end alike).
std::uint64_t ScreenBins::SpanPacking::pack(const Span& s) const {
    if (s.empty()) return 0;
    const auto field = [](int value, int shift) { return std::uint64_t(unsigned(value)) << shift; };
    return field(s.x0 - x0_, 0) | field(s.x1 + 1 - x0_, xBits_) | field(s.y0 - y0_, 2 * xBits_) |
           field(s.y1 + 1 - y0_, 2 * xBits_ + yBits_);
}

ScreenBins::Span ScreenBins::SpanPacking::unpack(std::uint64_t packed) const {
    const auto field = [&](int shift, int bits) {
        return static_cast<int>((packed >> shift) & ((std::uint64_t(1) << bits) - 1));
    };
    return {x0_ + field(0, xBits_), x0_ + field(xBits_, xBits_) - 1, y0_ + field(2 * xBits_, yBits_),
            y0_ + field(2 * xBits_ + yBits_, yBits_) - 1};
}

CarriedBox ScreenBins::inWorld(std::size_t face) const {
    const auto& f = data_.faces[face];
    CarriedBox box(data_.vertices[f[0]], data_.vertices[f[1]], data_.vertices[f[2]]);
    for (auto t = chain_.rbegin(); t != chain_.rend(); ++t) box = box.carried((*t)->objectToWorld());
    return box;
}

PixelRect ScreenBins::pixelsOfBlock(std::size_t b) const {
    const int bx = static_cast<int>(b % blocksX_), by = static_cast<int>(b / blocksX_);
    return {0, 0, std::min(kBlockSize, rect_.width() - bx * kBlockSize),
            std::min(kBlockSize, rect_.height() - by * kBlockSize)};
}

template <typename Each>
void ScreenBins::forBlocksReaching(const CarriedBox& face, const SpanSetUp& setUp, const Each& each) const {
    const Real r = setUp.focal.reach;
    const ApexTriangle seen(setUp.frame.apex, face);
    // Blocks [bx0, bx1) x [by0, by1): their samples' region holds every ray
    // of each one's (its window and pad are the larger), so a rectangle
    // ruled out rules out its halves.
    const auto visit = [&](const auto& self, int bx0, int by0, int bx1, int by1) -> void {
        const int x0 = rect_.x0 + bx0 * kBlockSize, x1 = std::min(rect_.x0 + bx1 * kBlockSize, rect_.x1) - 1;
        const int y0 = rect_.y0 + by0 * kBlockSize, y1 = std::min(rect_.y0 + by1 * kBlockSize, rect_.y1) - 1;
        if (!setUp.camera.frustum(x0 - r, y0 - r, x1 + r, y1 + r).mayMeetTriangle(seen)) return;
        if (bx1 - bx0 == 1 && by1 - by0 == 1) return each(std::size_t(by0) * blocksX_ + bx0);
        if (bx1 - bx0 >= by1 - by0) {
            const int mid = (bx0 + bx1) / 2;
            self(self, bx0, by0, mid, by1), self(self, mid, by0, bx1, by1);
        } else {
            const int mid = (by0 + by1) / 2;
            self(self, bx0, by0, bx1, mid), self(self, bx0, mid, bx1, by1);
        }
    };
    visit(visit, 0, 0, blocksX_, blocksY_);
}

template <typename Each, typename Whole>
void ScreenBins::forSpans(std::size_t begin, std::size_t end, const SpanSetUp& setUp, const Each& each,
                          const Whole& whole) const {
    const auto noWindow = [&](std::size_t f, const CarriedBox& box) {
        each(f, Span{1, 0, 1, 0});
        whole(f, box);
    };
    const auto one = [&](std::size_t f) {
        if (!chain_.empty()) {
            // Under Transforms, the face carried to the world as SceneBvh
            // carries an instance's box.
            const CarriedBox box = inWorld(f);
            const std::optional<ImageWindow> window = setUp.frame.windowOf(box);
            if (!window) return noWindow(f, box);
            return each(f, spanOf(*window, setUp.focal, setUp.pad));
        }
        const auto& face = data_.faces[f];
        const std::optional<ImageWindow> window =
            setUp.frame.windowOf(data_.vertices[face[0]], data_.vertices[face[1]], data_.vertices[face[2]]);
        if (!window) return noWindow(f, inWorld(f));
        each(f, spanOf(*window, setUp.focal, setUp.pad));
    };
    std::size_t f = begin;
    // Under no Transform, a register of faces at a time.
    if (chain_.empty())
        for (; f + kRealLanes <= end; f += kRealLanes) {
            VertexLanes v[3];
            for (int j = 0; j < kRealLanes; ++j)
                for (int k = 0; k < 3; ++k) {
                    const Vec3& vertex = data_.vertices[data_.faces[f + j][k]];
                    for (int a = 0; a < 3; ++a) v[k].axis[a][j] = vertex[a];
                }
            const TriangleWindows w = setUp.frame.windowsOf(v[0], v[1], v[2]);
            for (int j = 0; j < kRealLanes; ++j) {
                if ((w.held >> j) & 1u)
                    each(f + j, spanOf({w.left[j], w.right[j], w.bottom[j], w.top[j]}, setUp.focal, setUp.pad));
                else
                    noWindow(f + j, inWorld(f + j));
            }
        }
    for (; f < end; ++f) one(f);
}

void ScreenBins::bin(const ScreenView& view, int threads) {
    blocksX_ = (rect_.width() + kBlockSize - 1) / kBlockSize;
    blocksY_ = (rect_.height() + kBlockSize - 1) / kBlockSize;
    const PerspectiveCamera& camera = *view.camera;
    // The largest pad of any pixel's region: the pad grows with the extent.
    const Real r = view.reach;
    const SpanSetUp setUp{camera, camera.frame(), FocalTable(view),
                          PerspectiveCamera::roundingPad(camera.focalX(rect_.x0 - r), camera.focalX(rect_.x1 - 1 + r),
                                                         camera.focalY(rect_.y0 - r), camera.focalY(rect_.y1 - 1 + r))};
    // (Too wide a render for spans of 64 bits, past the scene parser's limit, goes to a tree.)
    const SpanPacking packing(rect_);
    worthIt_ = packing.fits();
    if (!worthIt_) return;
    const bvh_build::Chunks chunks(data_.faces.size(), threads, bvh_build::kParallelMin);
    LargeArray<std::uint64_t> spans(data_.faces.size());
    const double pixels = double(rect_.width()) * rect_.height();
    ChunkCounts counts = countSpans(setUp, chunks, view.mostTestsPerPixel * pixels, packing, spans);
    double tests = 0, entries = 0;
    for (int c = 0; c < chunks.chunks; ++c) {
        tests += counts.covered[c];
        for (const std::uint32_t n : counts.entries[c]) entries += n;
    }
    // (Entries are numbered in 32 bits: more, in an image of 2^28 pixels, go to a tree too.)
    worthIt_ = tests <= view.mostTestsPerPixel * pixels && entries <= double(UINT32_MAX);
    if (!worthIt_) return;
    fillEntries(chunks, packing, spans, counts);
}

template <typename Each>
void ScreenBins::forBlocksOfSpan(const Span& s, const Each& each) const {
    if (s.empty()) return;
    for (int by = (s.y0 - rect_.y0) / kBlockSize; by <= (s.y1 - rect_.y0) / kBlockSize; ++by)
        for (int bx = (s.x0 - rect_.x0) / kBlockSize; bx <= (s.x1 - rect_.x0) / kBlockSize; ++bx)
            each(std::size_t(by) * blocksX_ + bx, bx, by);
}

ScreenBins::ChunkCounts ScreenBins::countSpans(const SpanSetUp& setUp, const bvh_build::Chunks& chunks,
                                               double mostTests, const SpanPacking& packing,
                                               LargeArray<std::uint64_t>& spans) const {
    const std::size_t blocks = std::size_t(blocksX_) * blocksY_;
    ChunkCounts counts{std::vector<std::vector<std::uint32_t>>(chunks.chunks, std::vector<std::uint32_t>(blocks, 0)),
                       std::vector<std::vector<BlockOfFace>>(chunks.chunks), std::vector<double>(chunks.chunks, 0)};
    runOnThreads(chunks.chunks, [&](int c) {
        std::vector<std::uint32_t>& count = counts.entries[c];
        forSpans(
            chunks.begin(c), chunks.end(c), setUp,
            [&](std::size_t f, const Span& s) {
                spans[f] = packing.pack(s);
                if (s.empty()) return;
                counts.covered[c] += double(s.x1 - s.x0 + 1) * (s.y1 - s.y0 + 1);
                forBlocksOfSpan(s, [&](std::size_t block, int, int) { ++count[block]; });
            },
            [&](std::size_t f, const CarriedBox& box) {
                // A face that may lie on or behind the camera plane has no
                // window (its points near the plane project arbitrarily far
                // out): it goes to the blocks whose rays may reach it, all
                // their pixels. Not once the chunk alone has passed the
                // bins' budget: the faces then get a tree anyway, and each
                // such search costs up to twice the blocks.
                if (counts.covered[c] > mostTests) return;
                forBlocksReaching(box, setUp, [&](std::size_t block) {
                    counts.wholeBlocks[c].push_back({static_cast<std::uint32_t>(f), static_cast<std::uint32_t>(block)});
                    ++count[block];
                    const PixelRect pixels = pixelsOfBlock(block);
                    counts.covered[c] += double(pixels.width()) * pixels.height();
                });
            });
    });
    return counts;
}

void ScreenBins::fillEntries(const bvh_build::Chunks& chunks, const SpanPacking& packing,
                             const LargeArray<std::uint64_t>& spans, const ChunkCounts& counts) {
    // Block by block, chunk by chunk: where each chunk's entries of a block go.
    const std::size_t blocks = std::size_t(blocksX_) * blocksY_;
    start_.assign(blocks + 1, 0);
    std::vector<std::vector<std::uint32_t>> at(chunks.chunks, std::vector<std::uint32_t>(blocks));
    std::uint32_t total = 0;
    for (std::size_t block = 0; block < blocks; ++block) {
        start_[block] = total;
        for (int c = 0; c < chunks.chunks; ++c) {
            at[c][block] = total;
            total += counts.entries[c][block];
        }
    }
    start_[blocks] = total;
    entries_ = LargeArray<Entry>(total);
    runOnThreads(chunks.chunks, [&](int c) {
        std::vector<std::uint32_t>& next = at[c];
        for (std::size_t f = chunks.begin(c), end = chunks.end(c); f < end; ++f) {
            const Span s = packing.unpack(spans[f]);
            forBlocksOfSpan(s, [&](std::size_t block, int bx, int by) {
                const int x = rect_.x0 + bx * kBlockSize, y = rect_.y0 + by * kBlockSize;
                entries_[next[block]++] = {static_cast<std::uint32_t>(f),
                                           static_cast<std::uint8_t>(std::max(s.x0, x) - x),
                                           static_cast<std::uint8_t>(std::min(s.x1, x + kBlockSize - 1) - x),
                                           static_cast<std::uint8_t>(std::max(s.y0, y) - y),
                                           static_cast<std::uint8_t>(std::min(s.y1, y + kBlockSize - 1) - y)};
            });
        }
        for (const BlockOfFace& whole : counts.wholeBlocks[c]) {
            const PixelRect pixels = pixelsOfBlock(whole.block);
            entries_[next[whole.block]++] = {whole.face, 0, static_cast<std::uint8_t>(pixels.x1 - 1), 0,
                                             static_cast<std::uint8_t>(pixels.y1 - 1)};
        }
    });
}

void ScreenBins::offer(BlockSearch& block, int p, Real t, std::uint32_t face) const {
    const int best = block.order[p];
    if (best >= 0 && !(t < block.t[p] || (t == block.t[p] && (order_ < best || (order_ == best && face < block.face[p])))))
        return;
    block.t[p] = t;
    block.order[p] = order_;
    block.face[p] = face;
    // An equal t may still win with a lower file order or face.
    block.bound[p] = nextUp(t);
}

template <int Kx, int Ky, int Kz>
void ScreenBins::testPixel(const BlockShears& rays, BlockSearch& block, std::uint32_t face, const Corners& corners,
                           int p) const {
    Real t = 0;
    if (intersectTriangleSheared<Kx, Ky, Kz>(rays.origin, rays.sx[p], rays.sy[p], rays.sz[p], *corners[0], *corners[1],
                                             *corners[2], block.bound[p], t))
        offer(block, p, t, face);
}

// A face on this many pixels or fewer (most faces of a mesh finer than the
// pixels) is tested ray by ray: a register of rays would be mostly idle lanes.
constexpr int kMostPixelsRayByRay = 2;

template <int Kx, int Ky, int Kz>
void ScreenBins::testEntry(const BlockShears& rays, BlockSearch& block, std::uint32_t face,
                           const PixelRect& pixels) const {
    const auto& f = data_.faces[face];
    const Vec3 &v0 = data_.vertices[f[0]], &v1 = data_.vertices[f[1]], &v2 = data_.vertices[f[2]];
    if (pixels.width() * pixels.height() <= kMostPixelsRayByRay) {
        for (int y = pixels.y0; y < pixels.y1; ++y)
            for (int x = pixels.x0; x < pixels.x1; ++x)
                testPixel<Kx, Ky, Kz>(rays, block, face, {&v0, &v1, &v2}, y * kBlockSize + x);
        return;
    }
    const RealLanes origin[3] = {RealLanes{} + rays.origin[0], RealLanes{} + rays.origin[1],
                                 RealLanes{} + rays.origin[2]};
    const auto load = [](const Real* from) {
        RealLanes lanes;
        std::memcpy(&lanes, from, sizeof lanes);
        return lanes;
    };
    for (int y = pixels.y0; y < pixels.y1; ++y)
        for (int x = pixels.x0; x < pixels.x1; x += kRealLanes) {
            const int p = y * kBlockSize + x;
            RealLanes t{};
            const auto hit = intersectTriangleSheared<Kx, Ky, Kz>(origin, load(rays.sx + p), load(rays.sy + p),
                                                                  load(rays.sz + p), v0, v1, v2,
                                                                  load(block.bound + p), t);
            const int inRow = std::min(kRealLanes, pixels.x1 - x);
            for (unsigned lanes = laneBitsOf(hit) & ((2u << (inRow - 1)) - 1); lanes != 0; lanes &= lanes - 1) {
                const int l = std::countr_zero(lanes);
                offer(block, p + l, t[l], face);
            }
        }
}

void ScreenBins::testEntryMixed(const BlockShears& rays, BlockSearch& block, std::uint32_t face,
                                const PixelRect& pixels) const {
    const auto& f = data_.faces[face];
    const Vec3 &v0 = data_.vertices[f[0]], &v1 = data_.vertices[f[1]], &v2 = data_.vertices[f[2]];
    for (int y = pixels.y0; y < pixels.y1; ++y)
        for (int x = pixels.x0; x < pixels.x1; ++x) {
            const int p = y * kBlockSize + x;
            withPermutation(rays.permutation[p], [&]<int Kx, int Ky, int Kz>() {
                testPixel<Kx, Ky, Kz>(rays, block, face, {&v0, &v1, &v2}, p);
            });
        }
}

template <typename Each>
void ScreenBins::forBlocksOf(const PixelRect& r, const Each& each) const {
    if (r.x1 <= rect_.x0 || r.x0 >= rect_.x1 || r.y1 <= rect_.y0 || r.y0 >= rect_.y1) return;
    const int bx0 = std::max(r.x0 - rect_.x0, 0) / kBlockSize, bx1 = std::min((r.x1 - 1 - rect_.x0) / kBlockSize, blocksX_ - 1);
    const int by0 = std::max(r.y0 - rect_.y0, 0) / kBlockSize, by1 = std::min((r.y1 - 1 - rect_.y0) / kBlockSize, blocksY_ - 1);
    for (int by = by0; by <= by1; ++by)
        for (int bx = bx0; bx <= bx1; ++bx)
            each(std::size_t(by) * blocksX_ + bx, rect_.x0 + bx * kBlockSize - r.x0, rect_.y0 + by * kBlockSize - r.y0);
}

bool ScreenBins::lists(const PixelRect& rect) const {
    bool any = false;
    forBlocksOf(rect, [&](std::size_t b, int, int) { any = any || start_[b] < start_[b + 1]; });
    return any;
}

void ScreenBins::search(BlockSearch& block) const {
    const PixelRect& r = block.rays.rect;
    // The rays in this mesh's space (the world's are shared by every mesh
    // under no Transform), in the rows its faces here reach.
    std::unique_ptr<BlockShears> own;
    if (chain_.empty() && !block.world) block.world = std::make_unique<BlockShears>(block.rays, chain_);
    if (!chain_.empty()) own = std::make_unique<BlockShears>(block.rays, chain_);
    BlockShears& rays = own ? *own : *block.world;
    int rowsFrom = r.height(), rowsTo = -1;
    forBlocksOf(r, [&](std::size_t b, int, int dy) {
        for (std::uint32_t e = start_[b]; e < start_[b + 1]; ++e) {
            rowsFrom = std::min(rowsFrom, std::max(entries_[e].y0 + dy, 0));
            rowsTo = std::max(rowsTo, std::min(entries_[e].y1 + dy, r.height() - 1));
        }
    });
    if (rowsFrom > rowsTo) return;
    rays.prepare(rowsFrom, rowsTo);
    const auto run = [&](auto&& test) {
        // (dx, dy): from the searched block's corner to the bin's, whose
        // entries are clipped to the searched one.
        forBlocksOf(r, [&](std::size_t b, int dx, int dy) {
            for (std::uint32_t e = start_[b]; e < start_[b + 1]; ++e) {
                const Entry& entry = entries_[e];
                const PixelRect pixels{std::max(entry.x0 + dx, 0), std::max(entry.y0 + dy, 0),
                                       std::min(entry.x1 + dx + 1, r.width()), std::min(entry.y1 + dy + 1, r.height())};
                if (pixels.x0 < pixels.x1 && pixels.y0 < pixels.y1) test(entry.face, pixels);
            }
        });
    };
    if (rays.onePermutation) {
        withPermutation(rays.first, [&]<int Kx, int Ky, int Kz>() {
            run([&](std::uint32_t face, const PixelRect& pixels) { testEntry<Kx, Ky, Kz>(rays, block, face, pixels); });
        });
    } else {
        run([&](std::uint32_t face, const PixelRect& pixels) { testEntryMixed(rays, block, face, pixels); });
    }
}

Hit ScreenBins::hitOf(Real t, std::uint32_t face) const {
    const auto& f = data_.faces[face];
    const Vec3& v0 = data_.vertices[f[0]];
    Vec3 normal = normalize(cross(data_.vertices[f[1]] - v0, data_.vertices[f[2]] - v0));
    for (auto t = chain_.rbegin(); t != chain_.rend(); ++t) normal = (*t)->normalToWorld(normal);
    return {t, normal, material_};
}

}  // namespace raycast
