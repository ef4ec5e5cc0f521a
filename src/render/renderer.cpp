#include "raycast/render/renderer.h"

#include "raycast/core/memory.h"
#include "raycast/core/threads.h"
#include "raycast/render/sampler.h"
#include "render/adaptive_tracer.h"
#include "render/tracing.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <bit>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <type_traits>
#include <vector>

namespace raycast {

PixelRect renderedRect(const Scene& scene, const RenderOptions& options) {
    if (options.crop) return *options.crop;
    const RowRange rows = options.rows.value_or(RowRange{0, scene.camera.height()});
    return {0, rows.begin, scene.camera.width(), rows.end};
}

namespace {

// The sum over the scene's lights of phongTerm() at a point, for one ray
// (V = Vec3) or a register of them (V = Vec3Lanes), lanes of `lit` in use.
template <typename V, typename T>
V sumOfLights(const Scene& scene, const V& kd, const V& ks, const T& shininess, const V& point, const V& normal,
              const V& toViewer, unsigned lit) {
    V color{};
    for (const auto& light : scene.lights)
        color += phongTerm(kd, ks, shininess, normal, light->directionFrom(point), toViewer, V(light->color()), lit);
    return color;
}

}  // namespace

Vec3 PairShader::shade(const Ray& ray, const Hit& hit) const {
    const PhongMaterial& material = scene_.materials[hit.material];
    return sumOfLights(scene_, material.diffuseColor, material.specularColor, material.shininess, ray.at(hit.t),
                       hit.normal, -normalize(ray.direction), 1u);
}

Vec3Lanes PairShader::shadeRegister(const Ray* rays, const Hit* hits, unsigned lit) const {
    // Lanes out of `lit` take t = 0, a zero normal and a black material:
    // finite values, no pow, their colours ignored.
    static const PhongMaterial kUnlit{{0, 0, 0}, {0, 0, 0}, 0};
    static const Vec3 kNoNormal{};
    const auto isLit = [lit](int l) { return ((lit >> l) & 1u) != 0; };
    const PhongMaterial* material[kRealLanes];
    for (int l = 0; l < kRealLanes; ++l) material[l] = isLit(l) ? &scene_.materials[hits[l].material] : &kUnlit;
    const Vec3Lanes origin = vec3LanesOf([&](int l) -> const Vec3& { return rays[l].origin; });
    const Vec3Lanes direction = vec3LanesOf([&](int l) -> const Vec3& { return rays[l].direction; });
    const Vec3Lanes normal = vec3LanesOf([&](int l) -> const Vec3& { return isLit(l) ? hits[l].normal : kNoNormal; });
    const Vec3Lanes kd = vec3LanesOf([&](int l) -> const Vec3& { return material[l]->diffuseColor; });
    const Vec3Lanes ks = vec3LanesOf([&](int l) -> const Vec3& { return material[l]->specularColor; });
    const RealLanes t = lanesOf([&](int l) { return isLit(l) ? hits[l].t : Real(0); });
    const RealLanes shininess = lanesOf([&](int l) { return material[l]->shininess; });
    return sumOfLights(scene_, kd, ks, shininess, origin + direction * t, normal, -normalize(direction), lit);
}

void PairShader::shadePacket(const RayPacket& packet, const Hit (&hits)[kPacketSize], LaneMask lanes,
                             LaneMask found, Vec3 (&colours)[kPacketSize]) const {
    for (int first = 0; first < kPacketSize; first += kRealLanes) {
        const LaneMask inUse = (lanes >> first) & kRegisterLanes, lit = (found >> first) & inUse;
        if (inUse == 0) continue;
        const Vec3Lanes shaded = lit != 0 ? shadeRegister(packet.rays + first, hits + first, lit) : Vec3Lanes{};
        for (LaneMask rest = inUse; rest != 0; rest &= rest - 1) {
            const int l = std::countr_zero(rest);
            colours[first + l] = (lit >> l) & 1u ? shaded.lane(l) : scene_.background;
        }
    }
}

Vec3 traceRay(const Scene& scene, const Object3D& objects, const Ray& ray) {
    Hit hit;
    return traceRay(scene, objects, ray, hit);
}

Vec3 traceRay(const Scene& scene, const Object3D& objects, const Ray& ray, Hit& hit) {
    if (!objects.intersect(ray, hit)) return scene.background;
    return PairShader(scene, objects).shade(ray, hit);
}

namespace {

// A thread's share of a uniform render (--spp): blocks taken as they come
// free, each traced in pairs of packets side by side, sample by sample; each
// pixel's samples are averaged in sample order, as a pixel traced alone would
// average them. Held by value by each thread: the calling thread renders too,
// so the helpers read nothing of its frame while they work (a cache line it
// keeps writing, read by the other core for every packet, slows two threads
// by a fifth).
template <typename Store>
class BlockTracer {
public:
    BlockTracer(const Scene& scene, const Object3D& objects, const RenderOptions& options, Store& store,
                RenderCounters& counters)
        : shader_(scene, objects),
          store_(store),
          counters_(counters),
          grid_(renderedRect(scene, options), kBlockSize),
          sampler_(std::max(1, options.samplesPerPixel), options.seed),
          blocks_(options.blocks) {}

    int blocks() const { return grid_.blocks(); }

    // Renders blocks until none is left, calling afterBlock() after each.
    template <typename AfterBlock>
    void run(AfterBlock&& afterBlock) const {
        // A thread's buffers for whole blocks, made once (some 150 KB).
        const std::unique_ptr<WholeBlock> whole = blocks_ ? std::make_unique_for_overwrite<WholeBlock>() : nullptr;
        takeBlocks(grid_, counters_, [&](const PixelRect& b) { return renderBlock(b, whole.get()); }, afterBlock);
    }

private:
    // A block's rays of one sample, the hits of its first sample and of a
    // later one, and each pixel's running mean.
    struct WholeBlock {
        BlockRays rays;
        BlockHits first, later;
        Vec3 mean[kBlockPacketsY][kBlockPacketsX][kPacketSize];
    };

    // Returns the rays cast.
    std::uint64_t renderBlock(const PixelRect& b, WholeBlock* whole) const {
        if (blocks_) {
            traceWhole(b, *whole);
            return std::uint64_t(sampler_.count()) * b.width() * b.height();
        }
        for (int y = b.y0; y < b.y1; y += kPacketHeight)
            for (int x = b.x0; x < b.x1; x += 2 * kPacketWidth) {
                if (x + kPacketWidth < b.x1)
                    tracePackets<2>(x, y, b.x1, b.y1);
                else
                    tracePackets<1>(x, y, b.x1, b.y1);
            }
        return std::uint64_t(sampler_.count()) * b.width() * b.height();
    }

    // Lane k of packet p of a pair from (x0, y0) is the pixel (column(x0, p, k), y0 + row(k)).
    static int column(int x0, int p, int k) { return x0 + p * kPacketWidth + k % kPacketWidth; }
    static int row(int k) { return k / kPacketWidth; }

    // The pixels of N (1 or 2) packets side by side from (x0, y0), clipped
    // to the block's corner (x1, y1), through every sample.
    template <int N>
    void tracePackets(int x0, int y0, int x1, int y1) const {
        const PairLanes lanes = pairLanes<N>(x0, y0, x1, y1);
        // The first sample's hits stay for `store`.
        PacketPairHits first;
        PairColours colours;
        PairPoints points;
        traceSample<N>(x0, y0, lanes, 0, points, first, colours);
        // One sample is its own mean: no means kept (accumulate reads none).
        const int samples = sampler_.count();
        if (samples == 1) return accumulate(x0, y0, lanes, 0, colours, first, nullptr);
        Vec3 mean[2][kPacketSize];
        accumulate(x0, y0, lanes, 0, colours, first, mean);
        // Later samples' hits, cleared for each (a hit only replaces a nearer one).
        PacketPairHits later;
        for (int s = 1; s < samples; ++s) {
            for (auto& packetHits : later) std::fill(std::begin(packetHits), std::end(packetHits), Hit{});
            traceSample<N>(x0, y0, lanes, s, points, later, colours);
            accumulate(x0, y0, lanes, s, colours, first, mean);
        }
    }

    // Sample s's colours of N packets from (x0, y0), into hits that come cleared.
    template <int N>
    void traceSample(int x0, int y0, const PairLanes& lanes, int s, PairPoints& points, PacketPairHits& hits,
                     PairColours& colours) const {
        for (int p = 0; p < N; ++p) samplePoints(x0, y0, p, lanes[p], s, points);
        shader_.trace<N>(points, lanes, hits, colours);
    }

    // The whole block's rays of each sample at once, from blocks_, shaded
    // and averaged pair by pair as tracePackets does.
    void traceWhole(const PixelRect& b, WholeBlock& whole) const {
        const PixelRect& rect = grid_.rect();
        const PixelRect camera{rect.x0 + b.x0, rect.y0 + b.y0, rect.x0 + b.x1, rect.y0 + b.y1};
        if (!blocks_->mayHit(camera)) {
            // Every sample is the background, and so is their mean (runningMean):
            // a row of copies that no store can reach, handed over row by row.
            Vec3 background[kBlockSize];
            std::fill(std::begin(background), std::end(background), shader_.background());
            static const std::array<Hit, kBlockSize> kNoHits{};
            const int samples = sampler_.count();
            for (int y = b.y0; y < b.y1; ++y) store_(b.x0, y, b.width(), background, kNoHits.data(), samples);
            return;
        }
        BlockRays& rays = whole.rays;
        rays.rect = camera;
        PairLanes lanes[kBlockPacketsY][kBlockPacketsX / 2];
        for (int py = 0; py < kBlockPacketsY; ++py)
            for (int q = 0; q < kBlockPacketsX / 2; ++q) lanes[py][q] = rays.lanesOfPair(q, py);
        const int samples = sampler_.count();
        for (int s = 0; s < samples; ++s) {
            for (int py = 0; py < kBlockPacketsY; ++py)
                for (int q = 0; q < kBlockPacketsX / 2; ++q) {
                    const int x0 = b.x0 + 2 * q * kPacketWidth, y0 = b.y0 + py * kPacketHeight;
                    PairPoints points;
                    for (int p = 0; p < 2; ++p) samplePoints(x0, y0, p, lanes[py][q][p], s, points);
                    shader_.generate<2>(points, rays.pairs[py][q].packets, rays.pairs[py][q].region);
                }
            BlockHits& hits = s == 0 ? whole.first : whole.later;
            blocks_->intersectBlock(rays, hits);
            for (int py = 0; py < kBlockPacketsY; ++py)
                for (int q = 0; q < kBlockPacketsX / 2; ++q) {
                    const int x0 = b.x0 + 2 * q * kPacketWidth, y0 = b.y0 + py * kPacketHeight;
                    const PairLanes& in = lanes[py][q];
                    if ((in[0] | in[1]) == 0) continue;
                    PairColours colours;
                    for (int p = 0; p < 2; ++p)
                        shader_.shadeFound(rays.pairs[py][q].packets[p], hits.pairs[py][q][p], in[p], colours[p]);
                    accumulate(x0, y0, in, s, colours, whole.first.pairs[py][q], whole.mean[py] + 2 * q);
                }
        }
    }

    // The lanes of N packets from (x0, y0) short of the block's corner (x1, y1).
    template <int N>
    static PairLanes pairLanes(int x0, int y0, int x1, int y1) {
        constexpr LaneMask kAll = kPacketSize >= 32 ? ~0u : (1u << kPacketSize) - 1;
        if (column(x0, N - 1, kPacketWidth - 1) < x1 && y0 + kPacketHeight <= y1) return {kAll, N == 2 ? kAll : 0};
        PairLanes lanes{};
        for (int p = 0; p < N; ++p)
            for (int k = 0; k < kPacketSize; ++k)
                if (column(x0, p, k) < x1 && y0 + row(k) < y1) lanes[p] |= 1u << k;
        return lanes;
    }

    // Sample s's colours of the pair from (x0, y0) into the running means
    // of its two packets; after the last sample each pixel goes to store_
    // with its first sample's hit. `mean` is read from the second sample on
    // and written before the last: under one sample, not at all.
    void accumulate(int x0, int y0, const PairLanes& lanes, int s, const PairColours& colours,
                    const Hit (*first)[kPacketSize], Vec3 (*mean)[kPacketSize]) const {
        const int samples = sampler_.count();
        const bool last = s + 1 == samples;
        for (int p = 0; p < 2; ++p) {
            if (s == 0 && last) {
                storePacket(x0, y0, p, lanes[p], colours[p], first[p], samples);
                continue;
            }
            Vec3 sofar[kPacketSize];
            for (LaneMask rest = lanes[p]; rest != 0; rest &= rest - 1) {
                const int k = std::countr_zero(rest);
                sofar[k] = s == 0 ? colours[p][k] : runningMean(mean[p][k], colours[p][k], s);
                if (!last) mean[p][k] = sofar[k];
            }
            if (last) storePacket(x0, y0, p, lanes[p], sofar, first[p], samples);
        }
    }

    // The pixels of `lanes` of packet p from (x0, y0) to store_, each run of
    // them side by side in a row at once.
    void storePacket(int x0, int y0, int p, LaneMask lanes, const Vec3 (&colours)[kPacketSize],
                     const Hit (&hits)[kPacketSize], int samples) const {
        constexpr LaneMask kRow = (LaneMask{1} << kPacketWidth) - 1;
        for (int r = 0; r < kPacketHeight; ++r)
            for (LaneMask rest = (lanes >> (r * kPacketWidth)) & kRow; rest != 0;) {
                const int start = std::countr_zero(rest), n = std::countr_one(rest >> start);
                const int k = r * kPacketWidth + start;
                store_(column(x0, p, k), y0 + r, n, colours + k, hits + k, samples);
                rest &= ~(((LaneMask{1} << n) - 1) << start);
            }
    }

    // Sample s's points of packet p. One sample is the course's ray through
    // (i, j) itself; lanes outside the block trace (i, j) too and are not
    // stored. (The test of the sample count first lets the compiler drop the
    // branch from the loop of the default --spp 1.)
    void samplePoints(int x0, int y0, int p, LaneMask lanes, int s, PairPoints& points) const {
        const int samples = sampler_.count();
        const PixelRect& rect = grid_.rect();
        for (int k = 0; k < kPacketSize; ++k) {
            const int i = rect.x0 + column(x0, p, k), j = rect.y0 + y0 + row(k);
            if (samples > 1 && ((lanes >> k) & 1u)) {
                sampler_.position(i, j, s, points.x[p][k], points.y[p][k]);
            } else {
                points.x[p][k] = i;
                points.y[p][k] = j;
            }
        }
    }

    PairShader shader_;
    Store& store_;
    RenderCounters& counters_;
    BlockGrid grid_;
    PixelSampler sampler_;
    const BlockQuery* blocks_;
};

// Reports progress at most every 100 ms, from the calling thread between its
// blocks: a thread fewer to start, and none of the cores waits idle.
class ProgressReport {
public:
    ProgressReport(const RenderOptions& options, const BlockCount& doneBlocks, int blocks)
        : options_(options), doneBlocks_(doneBlocks), blocks_(blocks) {}
    void operator()() {
        if (!options_.progress || Clock::now() < next_) return;
        options_.progress(double(doneBlocks_.value) / blocks_);
        next_ = Clock::now() + std::chrono::milliseconds(100);
    }

private:
    using Clock = std::chrono::steady_clock;
    const RenderOptions& options_;
    const BlockCount& doneBlocks_;
    int blocks_;
    Clock::time_point next_ = Clock::now();
};

template <typename Tracer>
void runTracer(const Tracer& tracer, const RenderOptions& options, RenderCounters& counters) {
    ProgressReport report(options, counters.doneBlocks, tracer.blocks());
    // `tracer` by value: each helper reads its own copy (see BlockTracer).
    const auto task = [tracer, &report](int t) {
        if (t == 0) {
            tracer.run(report);
        } else {
            tracer.run([] {});
        }
    };
    runOnThreads(std::clamp(options.threads, 1, tracer.blocks()), task);
    if (options.progress) options.progress(1.0);
}

// Hands every pixel of renderedRect() to store once, from `options.threads`
// threads, in runs of pixels side by side in a row: store(i, j, n, colours,
// hits, samples) for the n >= 1 pixels from (i, j) (counted from the rect's
// corner), their colours, their first samples' hits and the samples taken.
// Returns the rays cast.
template <typename Store>
std::uint64_t renderPixels(const Scene& scene, const Object3D& objects, const RenderOptions& options,
                           Store&& store) {
    using StoreType = std::remove_reference_t<Store>;
    RenderCounters counters;
    if (options.adaptive)
        runTracer(AdaptiveTracer<StoreType>(scene, objects, options, store, counters), options, counters);
    else
        runTracer(BlockTracer<StoreType>(scene, objects, options, store, counters), options, counters);
    return counters.rays.value;
}

}  // namespace

Image render(const Scene& scene, const Object3D& objects, const RenderOptions& options) {
    const PixelRect rect = renderedRect(scene, options);
    Image image(rect.width(), rect.height());
    renderPixels(scene, objects, options, [&](int i, int j, int n, const Vec3* c, const Hit*, int) {
        std::copy(c, c + n, &image.at(i, j));
    });
    return image;
}

RgbImage renderBytes(const Scene& scene, const Object3D& objects, const RenderOptions& options, PixelHits* hits,
                     PixelSamples* samples) {
    const PixelRect rect = renderedRect(scene, options);
    RgbImage image{rect.width(), rect.height(), {}};
    const std::size_t bytes = 3 * static_cast<std::size_t>(image.width) * image.height;
    image.rgb.resize(bytes);
    const std::size_t pixels = bytes / 3;
    if (hits) {
        hits->distance.assign(pixels, std::numeric_limits<Real>::infinity());
        hits->normal.assign(pixels, Vec3{});
        hits->unbounded.assign(pixels, 0);
    }
    std::uint32_t* counts = nullptr;
    if (samples) {
        samples->uniform = options.adaptive ? 0 : std::max(1, options.samplesPerPixel);
        if (options.adaptive) {
            samples->count.assign(pixels, 0);
            counts = samples->count.data();
        }
    }
    // By value, like renderPixels' own state: the helper threads read it for every pixel.
    std::uint8_t* const rgb = image.rgb.data();
    const std::size_t rowLength = image.width;
    const std::uint64_t rays = renderPixels(
        scene, objects, options,
        [rgb, rowLength, hits, counts](int i, int j, int n, const Vec3* c, const Hit* hit, int taken) {
            const std::size_t index = static_cast<std::size_t>(j) * rowLength + i;
            if (hits)
                for (int k = 0; k < n; ++k)
                    if (hit[k].found()) {
                        hits->distance[index + k] = hit[k].t;
                        hits->normal[index + k] = hit[k].normal;
                        hits->unbounded[index + k] = hit[k].unbounded;
                    }
            if (counts) std::fill_n(counts + index, n, static_cast<std::uint32_t>(taken));
            quantizeRun(c, n, &rgb[3 * index]);
        });
    if (samples) samples->rays = rays;
    return image;
}

double PixelSamples::mean() const {
    if (count.empty()) return uniform;
    std::uint64_t taken = 0;
    for (const std::uint32_t n : count) taken += n;
    return double(taken) / double(count.size());
}

std::uint32_t PixelSamples::most() const {
    return count.empty() ? static_cast<std::uint32_t>(uniform) : *std::max_element(count.begin(), count.end());
}

RgbImage samplesImage(const PixelSamples& samples, int width, int height, int low, int high) {
    RgbImage image{width, height, LargeVector<std::uint8_t>(3 * samples.count.size())};
    const long long range = std::max(high - low, 1);
    for (std::size_t p = 0; p < samples.count.size(); ++p) {
        const long long above = std::clamp<long long>(static_cast<long long>(samples.count[p]) - low, 0, range);
        // Rounded, so that a count comes back as low + round(grey * range / 255).
        const auto grey = static_cast<std::uint8_t>((above * 255 + range / 2) / range);
        image.rgb[3 * p] = image.rgb[3 * p + 1] = image.rgb[3 * p + 2] = grey;
    }
    return image;
}

namespace {

// (far - t) / (far - near): 1 at near, 0 at far, clamped later. With near ==
// far, white up to it and black beyond, as for any range. A range wider than
// the largest Real (-1e308 to 1e308) is taken in halves, which are exact
// there, so that it does not overflow to an infinite width.
Real depthGrey(Real t, Real near, Real far) {
    const Real width = far - near;
    if (width == 0) return t <= near ? Real(1) : Real(0);
    if (!std::isfinite(width)) return (far / 2 - t / 2) / (far / 2 - near / 2);
    return (far - t) / width;
}

}  // namespace

RgbImage depthImage(const PixelHits& hits, int width, int height, Real near, Real far) {
    RgbImage image{width, height, LargeVector<std::uint8_t>(3 * hits.distance.size())};
    for (std::size_t p = 0; p < hits.distance.size(); ++p) {
        const Real t = hits.distance[p];
        if (!std::isfinite(t)) continue;
        image.rgb[3 * p] = image.rgb[3 * p + 1] = image.rgb[3 * p + 2] = quantize(depthGrey(t, near, far));
    }
    return image;
}

std::pair<Real, Real> defaultDepthRange(const PixelHits& hits) {
    const auto rangeOf = [&](bool bounded) {
        Real nearest = std::numeric_limits<Real>::infinity(), farthest = -nearest;
        for (std::size_t p = 0; p < hits.distance.size(); ++p) {
            const Real t = hits.distance[p];
            if (!std::isfinite(t) || (bounded && hits.unbounded[p])) continue;
            nearest = std::min(nearest, t);
            farthest = std::max(farthest, t);
        }
        return std::pair{nearest, farthest};
    };
    const auto bounded = rangeOf(true);
    return std::isfinite(bounded.first) ? bounded : rangeOf(false);
}

RgbImage normalImage(const PixelHits& hits, int width, int height) {
    RgbImage image{width, height, LargeVector<std::uint8_t>(3 * hits.normal.size())};
    for (std::size_t p = 0; p < hits.normal.size(); ++p) {
        if (!std::isfinite(hits.distance[p])) continue;
        const Vec3& n = hits.normal[p];
        image.rgb[3 * p] = quantize(std::abs(n.x));
        image.rgb[3 * p + 1] = quantize(std::abs(n.y));
        image.rgb[3 * p + 2] = quantize(std::abs(n.z));
    }
    return image;
}

}  // namespace raycast
