// `raycast SCENE.txt OUT`: options -> load -> accelerate -> render -> write.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <tuple>

#include "commands.h"
#include "progress_bar.h"
#include "raycast/io/image_format.h"
#include "raycast/core/error.h"
#include "raycast/io/obj_loader.h"
#include "raycast/io/output_set.h"
#include "raycast/io/parse_number.h"
#include "raycast/render/renderer.h"
#include "raycast/accel/scene_bvh.h"
#include "raycast/io/scene_parser.h"
#include "raycast/io/tile.h"

namespace raycast::cli {

namespace {

// Everything the command line asks of one render.
struct RenderRequest {
    std::string scenePath, outPath;
    bool quiet = false, stats = false;
    Accel accel;
    int threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    int samplesPerPixel = 1;
    AdaptiveArgs adaptiveArgs;
    std::optional<AdaptiveSampling> adaptive;  // from adaptiveArgs
    std::uint64_t seed = 0;
    int width = 0, height = 0;  // --size; 0: the camera's
    std::string depthPath, normalsPath;
    std::optional<std::pair<Real, Real>> depthRange;
    std::optional<TileSpec> tile;
    std::optional<PixelRect> crop;
    std::optional<ImageFormat> format;  // --format, for OUT '-'
};

TileSpec parseTile(std::string_view v) {
    const std::size_t slash = v.find('/');
    TileSpec tile;
    if (slash == std::string_view::npos || !parseInt(v.substr(0, slash), tile.index) ||
        !parseInt(v.substr(slash + 1), tile.count) || tile.count < 1 || tile.index < 0 || tile.index >= tile.count)
        throw UsageFailure{"--tile takes K/N, whole numbers with 0 <= K < N (N at most the image's rows), not " +
                           quoteForMessage(v)};
    return tile;
}

// --crop X0 Y0 X1 Y1: x from the left, y from the bottom row, X1 and Y1 excluded.
PixelRect parseCrop(const Args& v) {
    PixelRect rect;
    int* bounds[] = {&rect.x0, &rect.y0, &rect.x1, &rect.y1};
    for (int k = 0; k < 4; ++k)
        if (!parseInt(v[k], *bounds[k]))
            throw UsageFailure{"--crop takes four pixel positions X0 Y0 X1 Y1, not " + quoteForMessage(v[k])};
    return rect;
}

void checkCrop(const PixelRect& r, const PerspectiveCamera& camera) {
    if (!(0 <= r.x0 && r.x0 < r.x1 && r.x1 <= camera.width() && 0 <= r.y0 && r.y0 < r.y1 && r.y1 <= camera.height()))
        throw UsageFailure{"--crop " + std::to_string(r.x0) + " " + std::to_string(r.y0) + " " + std::to_string(r.x1) +
                           " " + std::to_string(r.y1) + " is not inside the " + std::to_string(camera.width()) + "x" +
                           std::to_string(camera.height()) + " image (0 <= X0 < X1 <= W, 0 <= Y0 < Y1 <= H)"};
}

Command makeRenderCommand(RenderRequest& r) {
    return withAdaptiveRows(Command{
        "",
        "SCENE.txt OUT",
        {
            {"--threads", "N", 1, {}, "render on N threads (default: all hardware threads); the image\nis the same for every N",
             [&r](const Args& v) { r.threads = intValue("--threads", v[0], 1, 1024, "a count 1..1024"); }},
            {"--accel", "auto|bvh|lbvh|screen|none", 1, {}, "auto (default): a mesh of a render without --adaptive is binned by\nthe screen (each face listed in the blocks of pixels it may cover)\nunless that costs over 64 tests a pixel, else it gets a BVH, by a\nMorton sort from 500,000 triangles on, else by the SAH; bvh: BVHs\nonly, all by the SAH; lbvh: BVHs only, meshes' by the Morton sort;\nscreen: every mesh binned (not with --adaptive); none: test every\nprimitive (the reference path); the same image every way",
             [&r](const Args& v) { r.accel = parseAccel(v[0]); }},
            {"--spp", "N", 1, {}, "N samples per pixel, averaged (default 1: the course's one ray\nthrough the integer pixel position); a sqrt(N) x sqrt(N) grid\nwhen N is square, else stratified jitter",
             [&r](const Args& v) {
                 r.samplesPerPixel = intValue("--spp", v[0], 1, 65536, "a count 1..65536");
                 r.adaptiveArgs.sppGiven = true;
             }},
            {"--seed", "S", 1, {}, "the jitter's seed (default 0); the image depends on it only",
             [&r](const Args& v) { r.seed = parseSeed(v[0]); }},
            {"--size", "W H", 2, {}, "render at W x H pixels instead of the camera's size, keeping\nits vertical field of view",
             [&r](const Args& v) { std::tie(r.width, r.height) = parseSize(v); }},
            {"--depth", "FILE [NEAR FAR]", 1, {"NEAR", "FAR"}, "also write the hit distance as grey, white at NEAR, black\nat FAR and for misses (default: the range of the hits on\nbounded objects: planes only when nothing else is hit)",
             [&r](const Args& v) {
                 setOutputPath(r.depthPath, v[0], "--depth");
                 if (v.size() == 3)
                     r.depthRange.emplace(realValue("--depth", v[1], -std::numeric_limits<Real>::max(),
                                                    std::numeric_limits<Real>::max(), "finite numbers"),
                                          realValue("--depth", v[2], -std::numeric_limits<Real>::max(),
                                                    std::numeric_limits<Real>::max(), "finite numbers"));
             }},
            {"--normals", "FILE", 1, {}, "also write |normal| per channel, black for misses",
             [&r](const Args& v) { setOutputPath(r.normalsPath, v[0], "--normals"); }},
            {"--tile", "K/N", 1, {}, "render only band K (0..N-1, 0 at the top) of N equal row bands,\ninto a tile file for `raycast merge` instead of an image (OUT\nmay then have any name)",
             [&r](const Args& v) { r.tile = parseTile(v[0]); }},
            {"--crop", "X0 Y0 X1 Y1", 4, {}, "render only pixels X0 <= x < X1, Y0 <= y < Y1 (y = 0 the bottom\nrow) into an image of that size: the same bytes as that part of\nthe whole render, --depth and --normals too",
             [&r](const Args& v) { r.crop = parseCrop(v); }},
            {"--format", "bmp|png|ppm", 1, {}, "the format of OUT (and of --depth, --normals, --samples-map)\nwhen it is -, or a FIFO or device whose name has no extension\n(default bmp); for any other OUT it must agree with the extension",
             [&r](const Args& v) { r.format = imageFormatValue(v[0]); }},
            {"--stats", "", 0, {}, "print timings and counts to stderr, one 'key: value' per line\n(also with --quiet)",
             [&r](const Args&) { r.stats = true; }},
            {"--quiet", "", 0, {}, "print no warnings and no progress bar (errors, and the figures\nof --stats, still)",
             [&r](const Args&) { r.quiet = true; }},
        },
        "Renders a scene in the MIT 6.837 / Tsinghua PA1 ray caster format to an image. Every\n"
        "image written (OUT, --depth, --normals, merge's OUT, diff's --out) has the format of\n"
        "its name's extension, in any case: .bmp (24-bit), .png (8-bit RGB) or .ppm (binary P6).\n"
        "OUT '-' is standard output. No output may be an input or another output; all are\n"
        "written to temporary files and renamed into place together once complete.\n"
        "\n"
        "Exit codes: 0 success, 1 images differ (diff), 2 bad usage, 3 malformed scene or mesh,\n"
        "4 file cannot be read or written, or memory ran out.\n"
        "Other commands, each with its --help: raycast merge, raycast diff, raycast explain.\n"},
        r.adaptiveArgs, true);
}

RenderRequest parseRequest(const Args& args) {
    RenderRequest r;
    const Args files = parseOptions(makeRenderCommand(r), args);
    r.adaptive = adaptiveSettings(r.adaptiveArgs);
    if (r.tile && !r.adaptiveArgs.samplesMapPath.empty())
        throw UsageFailure{"--tile cannot be combined with --samples-map (render it whole, or with --crop)"};
    if (files.size() != 2) throw UsageFailure{files.size() < 2 ? "missing arguments" : "too many arguments"};
    if (r.tile && r.crop) throw UsageFailure{"--crop cannot be combined with --tile"};
    if (r.tile && (!r.depthPath.empty() || !r.normalsPath.empty()))
        throw UsageFailure{"--tile cannot be combined with --depth or --normals (render those whole)"};
    if (r.tile && r.format)
        throw UsageFailure{"--tile writes a tile file, which has no image format: give --format to the render "
                           "whole, and name merge's OUT .bmp, .png or .ppm (or give merge --format for a stream)"};
    if (r.accel.bins == Accel::Bins::kAlways && r.adaptive)
        throw UsageFailure{"--accel screen bins a uniform render's samples, and --adaptive places its own as it goes: "
                           "use --accel auto, bvh or lbvh with it"};
    r.scenePath = std::string(files[0]);
    r.outPath = std::string(files[1]);
    return r;
}

Scene loadRequestedScene(const RenderRequest& r, const OutputSet& outputs) {
    Scene scene = [&] {
        try {
            return loadScene(
                r.scenePath, [&](const std::string& warning) {
                    if (!r.quiet) std::cerr << warning << '\n';
                },
                r.threads);
        } catch (const IoError& e) {
            throw SceneUnreadable{e.what()};
        }
    }();
    for (std::size_t k = 1; k < scene.sourceFiles.size(); ++k)
        outputs.refuseInput(scene.sourceFiles[k], "a mesh of the scene");
    if (r.width > 0) scene.camera = scene.camera.withResolution(r.width, r.height);
    if (r.crop) checkCrop(*r.crop, scene.camera);
    if (r.tile && r.tile->count > scene.camera.height())
        throw UsageFailure{"--tile " + std::to_string(r.tile->index) + "/" + std::to_string(r.tile->count) +
                           ": the image has only " + std::to_string(scene.camera.height()) + " rows"};
    return scene;
}

std::string thresholdText(Real threshold) {
    char text[32];
    std::snprintf(text, sizeof text, "%.17g", double(threshold));
    return text;
}

// What the pixel bytes depend on besides the scene and the size: a tile's
// `settings`, so that only tiles of one render merge.
std::string renderSettings(const RenderRequest& r) {
    return std::string("raycast=") + RAYCAST_VERSION + " real=" + (sizeof(Real) == sizeof(float) ? "float" : "double") +
           (r.adaptive ? " adaptive=" + std::to_string(r.adaptive->minSamples) + ".." +
                             std::to_string(r.adaptive->maxSamples) + "/" + thresholdText(r.adaptive->threshold)
                       : " spp=" + std::to_string(r.samplesPerPixel)) +
           " seed=" + std::to_string(r.seed);
}

// Every primary ray a tile casts: its band of rows across the whole width,
// widened by the half pixel a sample may lie from its pixel's position
// (sampler.h) and by the ring of neighbours whose first samples --adaptive
// reads (the frustum itself covers the rays' rounding); a tile's trees then
// hold only what that band can see.
std::optional<RayFrustum> tileRegion(const Scene& scene, const RenderRequest& r) {
    if (!r.tile) return std::nullopt;
    constexpr Real kSampleReach = 0.5;
    const Real kWiden = kSampleReach + (r.adaptive ? 1 : 0);
    const PerspectiveCamera& camera = scene.camera;
    const RowRange rows = tileRows(camera.height(), *r.tile);
    return camera.frustum(-kWiden, rows.begin - kWiden, camera.width() - 1 + kWiden, rows.end - 1 + kWiden);
}

// Screen bins serve the uniform renders of --accel auto where cheaper than
// a tree, and of --accel screen (a render with --adaptive places its samples
// as it goes); with --crop and a --depth whose range is taken from the whole
// frame, they cover the whole frame.
std::optional<ScreenView> screenViewOf(const RenderRequest& r, const Scene& scene, RenderOptions options) {
    if (r.accel.bins == Accel::Bins::kNever || r.adaptive) return std::nullopt;
    if (r.crop && !r.depthPath.empty() && !r.depthRange) options.crop.reset();
    const double most = r.accel.bins == Accel::Bins::kAlways ? std::numeric_limits<double>::infinity()
                                                             : kMostBinTestsPerPixel;
    return ScreenView{&scene.camera, renderedRect(scene, options), r.samplesPerPixel > 1 ? Real(0.5) : Real(0), most};
}

// The files are read a second time for this, a piece at a time, and only for
// tiles: hashing them during every parse would cost plain renders the time.
std::string sceneFingerprint(const Scene& scene) {
    Fingerprint fingerprint;
    for (const std::string& file : scene.sourceFiles) fingerprint.addFile(file);
    return fingerprint.hex();
}

using Clock = std::chrono::steady_clock;
double secondsSince(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

// Peak resident memory in MiB (Linux's VmHWM); 0 where it is not available.
double peakRssMb() {
    std::ifstream status("/proc/self/status");
    std::string line;
    while (std::getline(status, line))
        if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024;
    return 0;
}

struct Timings {
    double parse = 0, build = 0, render = 0, write = 0, total = 0;
};

// `moreRays`: cast besides the image's own (a crop's whole-frame depth range).
void printStats(const RenderRequest& r, const Scene& scene, const SceneBvh* bvh, const PixelSamples& samples,
                std::uint64_t moreRays, const Timings& t) {
    const PrimitiveCounts counts = countPrimitives(*scene.group);
    const double rays = double(samples.rays + moreRays);
    std::fprintf(stderr,
                 "triangles: %zu\nobjects: %zu\nbvh_nodes: %zu\nbin_entries: %zu\nparse_s: %.6f\nbuild_s: %.6f\n"
                 "render_s: %.6f\nwrite_s: %.6f\ntotal_s: %.6f\nrays: %.0f\nmrays_per_s: %.3f\n"
                 "spp_mean: %.4f\nspp_max: %u\nthreads: %d\npeak_rss_mb: %.1f\n",
                 counts.triangles, counts.objects, bvh ? bvh->nodeCount() : 0, bvh ? bvh->binEntryCount() : 0, t.parse, t.build, t.render, t.write,
                 t.total, rays, rays / t.render / 1e6, samples.mean(), samples.most(), r.threads, peakRssMb());
    if (!r.depthPath.empty()) {
        const auto [nearest, farthest] = *r.depthRange;
        std::fprintf(stderr, "depth_near: %.9g\ndepth_far: %.9g\n", double(nearest), double(farthest));
    }
}

// --depth's default range for a --crop: the whole frame's, so that the crop's
// depth image is byte for byte that part of the whole one. It costs the
// frame's rays once more, and only with --crop --depth FILE and no NEAR FAR.
// `rays` counts what it casts, for --stats.
std::pair<Real, Real> fullFrameDepthRange(const Scene& scene, const Object3D& objects, RenderOptions options,
                                          std::uint64_t& rays) {
    options.crop.reset();
    options.progress = nullptr;
    // The first samples' hits are all it needs.
    if (options.adaptive) options.adaptive->minSamples = options.adaptive->maxSamples = 1;
    PixelHits hits;
    PixelSamples samples;
    renderBytes(scene, objects, options, &hits, &samples);
    rays = samples.rays;
    return defaultDepthRange(hits);
}

// The outputs of the request, checked before any work (OutputSet).
// and the format of each, from its name (or --format for a stream).
struct PlannedOutputs {
    OutputSet set;
    std::size_t out = 0, depth = 0, normals = 0, samplesMap = 0;
    ImageFormat outFormat = ImageFormat::Bmp, depthFormat = ImageFormat::Bmp, normalsFormat = ImageFormat::Bmp,
                samplesMapFormat = ImageFormat::Bmp;
};

void planOutputs(const RenderRequest& r, PlannedOutputs& p) {
    // A tile file has a format of its own, whatever its name.
    p.out = p.set.add(r.outPath, "OUT", r.tile ? OutputSet::Name::kAny : OutputSet::Name::kImage);
    if (!r.depthPath.empty()) p.depth = p.set.add(r.depthPath, "--depth");
    if (!r.normalsPath.empty()) p.normals = p.set.add(r.normalsPath, "--normals");
    if (!r.adaptiveArgs.samplesMapPath.empty()) p.samplesMap = p.set.add(r.adaptiveArgs.samplesMapPath, "--samples-map");
    p.set.refuseInput(r.scenePath, "the scene file");
}

// After the scene is read, so that an output that is one of its meshes is
// named as such, and before the render.
void chooseFormats(const RenderRequest& r, PlannedOutputs& p) {
    if (!r.tile) p.outFormat = p.set.imageFormatOf(p.out, r.format);
    // --format names OUT's format; of the images beside it, a stream's.
    const auto besideOut = [&](std::size_t k) { return p.set.imageFormatOf(k, p.set.isStream(k) ? r.format : std::nullopt); };
    if (!r.depthPath.empty()) p.depthFormat = besideOut(p.depth);
    if (!r.normalsPath.empty()) p.normalsFormat = besideOut(p.normals);
    if (!r.adaptiveArgs.samplesMapPath.empty()) p.samplesMapFormat = besideOut(p.samplesMap);
}

void writeImages(const RenderRequest& r, const Scene& scene, const RgbImage& image, const PixelHits& hits,
                 const PixelSamples& samples, PlannedOutputs& p) {
    if (r.tile) {
        const TileHeader header{sceneFingerprint(scene), renderSettings(r), scene.camera.width(),
                                scene.camera.height(), *r.tile};
        p.set.stage(p.out, encodeTile(header, image));
    } else {
        stageImage(p.set, p.out, image, p.outFormat);
    }
    if (!r.depthPath.empty()) {
        const auto [nearest, farthest] = *r.depthRange;
        stageImage(p.set, p.depth, depthImage(hits, image.width, image.height, nearest, farthest), p.depthFormat);
    }
    if (!r.normalsPath.empty())
        stageImage(p.set, p.normals, normalImage(hits, image.width, image.height), p.normalsFormat);
    if (!r.adaptiveArgs.samplesMapPath.empty())
        stageImage(p.set, p.samplesMap,
                   samplesImage(samples, image.width, image.height, r.adaptive->minSamples, r.adaptive->maxSamples),
                   p.samplesMapFormat);
    p.set.commit();
}

}  // namespace

std::uint64_t parseSeed(std::string_view v) {
    std::uint64_t seed = 0;
    if (!parseWhole(v, seed))
        throw UsageFailure{"--seed takes a whole number from 0 to 18446744073709551615, not " + quoteForMessage(v)};
    return seed;
}

std::pair<int, int> parseSize(const Args& v) {
    int w = 0, h = 0;
    if (!parseInt(v[0], w) || !parseInt(v[1], h) || w < 1 || h < 1 ||
        static_cast<long long>(w) * h > kMaxPixels)
        throw UsageFailure{"--size takes a width and a height, at least 1 and at most 2^28 pixels in all, not " +
                           quoteForMessage(std::string(v[0]) + " " + std::string(v[1]))};
    return {w, h};
}

Accel parseAccel(std::string_view v) {
    using Bins = Accel::Bins;
    if (v == "auto") return {};
    if (v == "bvh") return {true, BvhBuild::kSah, Bins::kNever};
    if (v == "lbvh") return {true, BvhBuild::kMorton, Bins::kNever};
    if (v == "screen") return {true, std::nullopt, Bins::kAlways};
    if (v != "none") throw UsageFailure{"--accel takes auto, bvh, lbvh, screen or none, not " + quoteForMessage(v)};
    return {false, std::nullopt, Bins::kNever};
}

const Command& renderCommand() {
    static RenderRequest unused;
    static const Command command = makeRenderCommand(unused);
    return command;
}

int runRender(const Args& args) {
    const auto start = Clock::now();
    RenderRequest r = parseRequest(args);
    PlannedOutputs outputs;
    planOutputs(r, outputs);
    Timings t;

    setStage("parsing the scene");
    const Scene scene = loadRequestedScene(r, outputs.set);
    chooseFormats(r, outputs);
    t.parse = secondsSince(start);

    RenderOptions options;
    options.threads = r.threads;
    options.samplesPerPixel = r.samplesPerPixel;
    options.seed = r.seed;
    options.adaptive = r.adaptive;
    if (r.tile) options.rows = tileRows(scene.camera.height(), *r.tile);
    options.crop = r.crop;

    setStage("building the BVH");
    const auto buildStart = Clock::now();
    const std::optional<RayFrustum> region = tileRegion(scene, r);
    const std::optional<ScreenView> screen = screenViewOf(r, scene, options);
    const std::unique_ptr<SceneBvh> bvh =
        r.accel.trees ? std::make_unique<SceneBvh>(*scene.group, r.threads, region ? &*region : nullptr, r.accel.meshBuild,
                                                     scene.camera.frame(), screen ? &*screen : nullptr)
                      : nullptr;
    const Object3D& objects = bvh ? static_cast<const Object3D&>(*bvh) : *scene.group;
    if (bvh && bvh->answersBlocks()) options.blocks = bvh.get();
    t.build = secondsSince(buildStart);

    setStage("rendering");
    const auto renderStart = Clock::now();
    ProgressBar bar;
    if (!r.quiet && isatty(fileno(stderr))) options.progress = [&](double done) { bar.update(done); };
    std::uint64_t depthRangeRays = 0;
    if (r.crop && !r.depthPath.empty() && !r.depthRange)
        r.depthRange = fullFrameDepthRange(scene, objects, options, depthRangeRays);
    PixelHits hits;
    const bool wantHits = !r.depthPath.empty() || !r.normalsPath.empty();
    // Adaptive counts cost 4 bytes a pixel: kept only when asked for.
    PixelSamples samples;
    const bool wantSamples = r.stats || !r.adaptiveArgs.samplesMapPath.empty();
    const RgbImage image =
        renderBytes(scene, objects, options, wantHits ? &hits : nullptr, wantSamples ? &samples : nullptr);
    // Once, for the depth image and --stats alike.
    if (!r.depthPath.empty() && !r.depthRange) r.depthRange = defaultDepthRange(hits);
    t.render = secondsSince(renderStart);

    setStage("writing the images");
    const auto writeStart = Clock::now();
    writeImages(r, scene, image, hits, samples, outputs);
    t.write = secondsSince(writeStart);
    t.total = secondsSince(start);
    if (r.stats) printStats(r, scene, bvh.get(), samples, depthRangeRays, t);
    return 0;
}

}  // namespace raycast::cli
