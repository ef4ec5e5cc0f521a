#pragma once
// --adaptive (internal to render/): each pixel takes a few samples, then more
// where they say the pixel is not yet known to within the threshold.
#include <algorithm>
#include <bit>
#include <cstdint>
#include <vector>

#include "raycast/render/renderer.h"
#include "raycast/render/sampler.h"
#include "render/tracing.h"

namespace raycast {

// What a pixel's samples say so far: their count, their mean in sample order
// (runningMean: the pixel's colour) and their squared deviations summed as
// they come (Welford 1962).
struct PixelEstimate {
    int count = 0;
    Vec3 mean, squares;

    void add(const Vec3& sample) {
        const Vec3 before = mean;
        mean = runningMean(mean, sample, count);
        ++count;
        squares += (sample - before) * (sample - mean);
    }
    // The error the mean may still carry, in levels, the largest over the
    // channels: the samples' standard deviation over n^(3/4), the rate at
    // which stratified samples converge in a pixel crossed by an edge
    // (Mitchell 1996, "Consequences of stratified sampling in graphics"),
    // which is what the pixels that need samples mostly hold; n^(1/2), the
    // rate of independent samples, spent a quarter more rays for the same
    // error on the benchmark's scenes. Counted only as far as it reaches
    // into [0, 1], where quantization clamps: a channel beyond 1 on both
    // sides of its error is 255 however many samples follow.
    Real errorLevels() const;
};

// How far apart two first estimates are, in levels: the largest channel
// difference after clamping to [0, 1] (clampedColour), as quantization does.
Vec3 clampedColour(const Vec3& c);
Real contrastOfClamped(const Vec3& a, const Vec3& b);
inline Real contrastLevels(const Vec3& a, const Vec3& b) { return contrastOfClamped(clampedColour(a), clampedColour(b)); }

// Whether a pixel with estimate `e` takes more samples: its own error, or a
// neighbour whose first samples differ by `contrast` levels. A feature that
// n well-spread samples all missed covers about 1/n of the pixel or less,
// so it can move the pixel by about contrast / n levels: the pixel goes on
// until that is within the threshold too.
// --max-spp caps it; each round doubles the count.
inline bool refinesFurther(const PixelEstimate& e, Real contrast, const AdaptiveSampling& settings) {
    return e.count < settings.maxSamples &&
           (e.errorLevels() > settings.threshold || contrast > settings.threshold * Real(e.count));
}
inline int nextCount(int count, const AdaptiveSampling& settings) { return std::min(2 * count, settings.maxSamples); }

// Larger than the uniform tracer's blocks: the ring cast again around each
// is then a smaller share of the first samples (4 * 65 / 64^2).
constexpr int kAdaptiveBlockSize = 64;

// A thread's share of an adaptive render. For each block it first casts the
// minimum of samples for the block and the ring of pixels around it (inside
// the camera's image), then refines each of the block's pixels on its own,
// in rounds that double its count, its rounds' samples side by side in
// packets. A pixel's decisions read its own samples and its neighbours'
// first ones only, which every block and tile computes alike: the image
// does not depend on threads, blocks or tiles. Held by value per thread.
template <typename Store>
class AdaptiveTracer {
public:
    AdaptiveTracer(const Scene& scene, const Object3D& objects, const RenderOptions& options, Store& store,
                   RenderCounters& counters)
        : scene_(scene),
          shader_(scene, objects),
          store_(store),
          counters_(counters),
          grid_(renderedRect(scene, options), kAdaptiveBlockSize),
          settings_(*options.adaptive),
          sampler_(options.seed) {}

    int blocks() const { return grid_.blocks(); }

    template <typename AfterBlock>
    void run(AfterBlock&& afterBlock) const {
        takeBlocks(grid_, counters_, [this](const PixelRect& b) { return renderBlock(b); }, afterBlock);
    }

private:
    // A sample to cast in a round: of pixel `pixel`, at estimates[index].
    struct Job {
        int index, sample;
        NestedSampler::Pixel pixel;
    };

    // The block `b` (rendered-rect coordinates) and the ring of camera
    // pixels around it, in camera coordinates.
    struct Patch {
        PixelRect block, ring;
        int index(int i, int j) const { return (j - ring.y0) * ring.width() + (i - ring.x0); }
    };

    Patch patchOf(const PixelRect& b) const {
        const PixelRect& r = grid_.rect();
        const PixelRect block{r.x0 + b.x0, r.y0 + b.y0, r.x0 + b.x1, r.y0 + b.y1};
        const PixelRect ring{std::max(block.x0 - 1, 0), std::max(block.y0 - 1, 0),
                             std::min(block.x1 + 1, scene_.camera.width()),
                             std::min(block.y1 + 1, scene_.camera.height())};
        return {block, ring};
    }

    // Renders one block; returns the rays it cast.
    std::uint64_t renderBlock(const PixelRect& b) const {
        const Patch patch = patchOf(b);
        Scratch& w = scratch_;
        const std::size_t size = std::size_t(patch.ring.width()) * patch.ring.height();
        w.estimates.assign(size, PixelEstimate{});
        w.firstHits.assign(size, Hit{});
        std::uint64_t rays = firstSamples(patch, w.estimates, w.firstHits);
        w.firstClamped.resize(size);
        for (std::size_t k = 0; k < size; ++k) w.firstClamped[k] = clampedColour(w.estimates[k].mean);
        w.contrast.assign(size, 0);
        w.refining.clear();
        for (int j = patch.block.y0; j < patch.block.y1; ++j)
            for (int i = patch.block.x0; i < patch.block.x1; ++i) {
                const int index = patch.index(i, j);
                w.contrast[index] = neighbourContrast(patch, w.firstClamped, i, j);
                if (refinesFurther(w.estimates[index], w.contrast[index], settings_)) w.refining.push_back(index);
            }
        while (!w.refining.empty()) {
            rays += moreSamples(patch, w.refining, w.estimates);
            std::erase_if(w.refining, [&](int index) {
                return !refinesFurther(w.estimates[index], w.contrast[index], settings_);
            });
        }
        for (int j = patch.block.y0; j < patch.block.y1; ++j)
            for (int i = patch.block.x0; i < patch.block.x1; ++i) {
                const int index = patch.index(i, j);
                store_(i - grid_.rect().x0, j - grid_.rect().y0, 1, &w.estimates[index].mean, &w.firstHits[index],
                       w.estimates[index].count);
            }
        return rays;
    }

    // The first samples' largest difference from a neighbour's (read before
    // any pixel is refined: every block sees the same first samples).
    Real neighbourContrast(const Patch& patch, const std::vector<Vec3>& firstClamped, int i, int j) const {
        Real contrast = 0;
        const Vec3& own = firstClamped[patch.index(i, j)];
        for (int y = std::max(j - 1, patch.ring.y0); y < std::min(j + 2, patch.ring.y1); ++y)
            for (int x = std::max(i - 1, patch.ring.x0); x < std::min(i + 2, patch.ring.x1); ++x)
                contrast = std::max(contrast, contrastOfClamped(own, firstClamped[patch.index(x, y)]));
        return contrast;
    }

    // Lane k of packet p of a pair from (x0, y0) is the pixel (column(x0, p, k), y0 + row(k)).
    static int column(int x0, int p, int k) { return x0 + p * kPacketWidth + k % kPacketWidth; }
    static int row(int k) { return k / kPacketWidth; }

    // The minimum of samples of every pixel of the ring, in pairs of packets
    // of neighbouring pixels, sample by sample; returns the rays cast.
    std::uint64_t firstSamples(const Patch& patch, std::vector<PixelEstimate>& estimates,
                               std::vector<Hit>& firstHits) const {
        const PixelRect& ring = patch.ring;
        for (int y = ring.y0; y < ring.y1; y += kPacketHeight)
            for (int x = ring.x0; x < ring.x1; x += 2 * kPacketWidth) {
                PairLanes lanes{};
                PairPoints points;
                NestedSampler::Pixel pixels[2][kPacketSize];
                for (int p = 0; p < 2; ++p)
                    for (int k = 0; k < kPacketSize; ++k) {
                        if (column(x, p, k) < ring.x1 && y + row(k) < ring.y1) lanes[p] |= 1u << k;
                        pixels[p][k] = sampler_.pixel(column(x, p, k), y + row(k));
                    }
                for (int s = 0; s < settings_.minSamples; ++s) {
                    for (int p = 0; p < 2; ++p)
                        for (int k = 0; k < kPacketSize; ++k)
                            sampler_.position(pixels[p][k], s, points.x[p][k], points.y[p][k]);
                    traceEach(points, lanes, [&](int p, int k, const Vec3& colour, const Hit& hit) {
                        const int index = patch.index(column(x, p, k), y + row(k));
                        estimates[index].add(colour);
                        if (s == 0) firstHits[index] = hit;
                    });
                }
            }
        return std::uint64_t(settings_.minSamples) * ring.width() * ring.height();
    }

    // One round: each refining pixel's count doubles (up to the maximum).
    // The new samples of all of them go side by side into packets, pixel
    // after pixel, each pixel's in sample order, and are added in that
    // order: a pixel's mean is the same however its samples were grouped.
    // They are queued a few thousand at a time, which the caches hold.
    // Returns the rays cast.
    std::uint64_t moreSamples(const Patch& patch, const std::vector<int>& refining,
                              std::vector<PixelEstimate>& estimates) const {
        constexpr std::size_t kPair = 2 * kPacketSize, kBatch = 64 * kPair;
        std::vector<Job>& jobs = scratch_.jobs;
        jobs.clear();
        std::uint64_t rays = 0;
        for (const int index : refining) {
            const int i = patch.ring.x0 + index % patch.ring.width(), j = patch.ring.y0 + index / patch.ring.width();
            const NestedSampler::Pixel pixel = sampler_.pixel(i, j);
            const int count = estimates[index].count, next = nextCount(count, settings_);
            for (int s = count; s < next; ++s) jobs.push_back({index, s, pixel});
            rays += next - count;
            if (jobs.size() >= kBatch) {
                // Whole pairs now; the rest goes first into the next batch.
                const std::size_t whole = jobs.size() / kPair * kPair;
                castJobs(jobs, whole, estimates);
                jobs.erase(jobs.begin(), jobs.begin() + static_cast<std::ptrdiff_t>(whole));
            }
        }
        castJobs(jobs, jobs.size(), estimates);
        return rays;
    }

    // Casts jobs[0 .. count), a pair of packets at a time, and adds each
    // colour to its pixel's estimate in job order.
    void castJobs(const std::vector<Job>& jobs, std::size_t count, std::vector<PixelEstimate>& estimates) const {
        constexpr std::size_t kPair = 2 * kPacketSize;
        for (std::size_t j0 = 0; j0 < count; j0 += kPair) {
            PairLanes lanes{};
            PairPoints points;
            for (int p = 0; p < 2; ++p)
                for (int k = 0; k < kPacketSize; ++k) {
                    const std::size_t job = j0 + p * kPacketSize + k;
                    // Lanes past the last job repeat it, traced and ignored.
                    if (job < count) lanes[p] |= 1u << k;
                    const Job& from = jobs[std::min(job, count - 1)];
                    sampler_.position(from.pixel, from.sample, points.x[p][k], points.y[p][k]);
                }
            traceEach(points, lanes, [&](int p, int k, const Vec3& colour, const Hit&) {
                estimates[jobs[j0 + p * kPacketSize + k].index].add(colour);
            });
        }
    }

    // Traces the points of the lanes in use, then calls each(p, k, colour,
    // hit) for every one of them in lane order.
    template <typename Each>
    void traceEach(const PairPoints& points, PairLanes lanes, Each&& each) const {
        PacketPairHits hits;
        PairColours colours;
        if (lanes[1] != 0)
            shader_.trace<2>(points, lanes, hits, colours);
        else
            shader_.trace<1>(points, lanes, hits, colours);
        for (int p = 0; p < 2; ++p)
            for (LaneMask rest = lanes[p]; rest != 0; rest &= rest - 1) {
                const int k = std::countr_zero(rest);
                each(p, k, colours[p][k], hits[p][k]);
            }
    }

    // A block's buffers, kept from block to block, so that none is allocated
    // (and its pages faulted in) again: each thread holds its own tracer.
    struct Scratch {
        std::vector<PixelEstimate> estimates;
        std::vector<Hit> firstHits;
        std::vector<Vec3> firstClamped;
        std::vector<Real> contrast;
        std::vector<int> refining;
        std::vector<Job> jobs;
    };

    const Scene& scene_;
    PairShader shader_;
    Store& store_;
    RenderCounters& counters_;
    BlockGrid grid_;
    AdaptiveSampling settings_;
    mutable Scratch scratch_;
    NestedSampler sampler_;
};

}  // namespace raycast
