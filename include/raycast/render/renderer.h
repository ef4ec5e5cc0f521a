#pragma once
#include <cstdint>
#include <functional>
#include <optional>
#include <utility>
#include <vector>

#include "raycast/core/image.h"
#include "raycast/core/memory.h"
#include "raycast/scene/block_query.h"
#include "raycast/scene/scene.h"

namespace raycast {

// The colour a ray carries back: the background on a miss, otherwise the
// course's Phong sum over all lights at the nearest hit (no shadows).
// `objects` answers the intersection queries: the scene's Group itself (brute
// force) or an acceleration structure over it.
Vec3 traceRay(const Scene& scene, const Object3D& objects, const Ray& ray);
// The same, also handing back the nearest hit (hit.found() false on a miss).
Vec3 traceRay(const Scene& scene, const Object3D& objects, const Ray& ray, Hit& hit);

// The mean of a pixel's samples 0..s after sample s: m += (x - m) / (s + 1).
// Equal samples give exactly that sample (a sum then a division drifts by an
// ulp, which truncating quantization can turn into a level).
inline Vec3 runningMean(const Vec3& mean, const Vec3& sample, int s) {
    return s == 0 ? sample : mean + (sample - mean) / Real(s + 1);
}

// --adaptive: every pixel takes `minSamples` samples (NestedSampler), then
// more, doubling its count up to `maxSamples`, while the error its samples
// leave is estimated above `threshold` levels (of 255), or while its first
// samples differ from a neighbour's first samples by more than a thin
// feature missed by them could explain (adaptive_tracer.h).
struct AdaptiveSampling {
    int minSamples = 4;
    int maxSamples = 64;
    Real threshold = Real(0.5);
};

struct RenderOptions {
    int threads = 1;
    // Samples per pixel (PixelSampler); 1 is the course's single ray at (i, j).
    int samplesPerPixel = 1;
    std::uint64_t seed = 0;
    // Instead of samplesPerPixel, when set.
    std::optional<AdaptiveSampling> adaptive;
    // Only these rows of the camera's image (a --tile band); all when empty.
    std::optional<RowRange> rows;
    // Only this rectangle of the camera's image (--crop); overrides `rows`.
    std::optional<PixelRect> crop;
    // For a uniform render: what answers each block's rays at once (screen
    // bins over the same objects, for this render's rays); null: the rays
    // go pair by pair to the objects.
    const BlockQuery* blocks = nullptr;
    // Called now and then from the calling thread with the finished share, 0..1.
    std::function<void(double)> progress;
};

// The camera pixels a render covers: options.crop, options.rows, or all of them.
PixelRect renderedRect(const Scene& scene, const RenderOptions& options);

// One ray per pixel through image-plane point (i, j), the course convention,
// or the mean of samplesPerPixel rays, unclamped, quantized only after.
// 32x32 blocks are handed to threads as they come free; each pixel depends only on
// its own ray, so the image does not depend on the thread count.
Image render(const Scene& scene, const Object3D& objects, const RenderOptions& options);

// What the rays of a render met, per pixel (row 0 the bottom): the hit
// distance (infinity for a miss) and the unit world normal, from the pixel's
// first sample, the one ray of the default --spp 1. In huge pages: 33 bytes a
// pixel in 4 KiB pages cost a 1080p frame some 17,000 page faults.
struct PixelHits {
    LargeVector<Real> distance;
    LargeVector<Vec3> normal;
    LargeVector<char> unbounded;  // the hit is on a Plane
};

// How many samples each pixel took (row 0 the bottom), and every ray cast:
// those samples, and with --adaptive the first samples of the pixels around
// each block, cast again there for the decisions of its border pixels.
// A uniform render keeps no count per pixel (every pixel took `uniform`): a
// 1080p frame's counts alone would be 8 MB of fresh pages.
struct PixelSamples {
    LargeVector<std::uint32_t> count;  // --adaptive only
    int uniform = 0;                    // a uniform render's samples per pixel; 0 with --adaptive
    std::uint64_t rays = 0;

    // The samples a pixel took, on average and at most.
    double mean() const;
    std::uint32_t most() const;
};

// The same pixels, quantized as they are computed: what the command line
// writes, without holding 24 bytes of Real colour per pixel. With `hits`,
// also what each pixel's first ray met, at no extra intersection. With
// `options.rows` or `options.crop`, the image holds just those pixels (its
// pixel (0, 0) their first).
RgbImage renderBytes(const Scene& scene, const Object3D& objects, const RenderOptions& options,
                     PixelHits* hits = nullptr, PixelSamples* samples = nullptr);

// --samples-map: grey 255 (count - low) / (high - low), rounded: black at
// `low` (the fewest samples a pixel can take), white at `high` (the most).
RgbImage samplesImage(const PixelSamples& samples, int width, int height, int low, int high);

// The 6.837 ray caster's depth image: grey (near - t) / (near - far) from
// white at `near` to black at `far`, black for misses.
RgbImage depthImage(const PixelHits& hits, int width, int height, Real near, Real far);
// --depth's range when the user gives none: the nearest and the farthest hit
// on a bounded object (sphere, triangle, mesh), so that a plane running to
// the horizon does not squeeze them all into one grey; plane hits beyond it
// are black. The range of all hits when only planes are hit; (inf, -inf)
// when nothing is.
std::pair<Real, Real> defaultDepthRange(const PixelHits& hits);
// Its normal image: |n| per channel, black for misses.
RgbImage normalImage(const PixelHits& hits, int width, int height);

}  // namespace raycast
