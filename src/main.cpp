// The command line: argument handling, messages and exit codes. Everything
// else lives in the library.
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <limits>
#include <cstdio>
#include <fstream>
#include <memory>
#include <thread>
#include <iostream>
#include <new>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "raycast/bmp.h"
#include "raycast/error.h"
#include "raycast/explain_command.h"
#include "raycast/image_diff.h"
#include "raycast/obj_loader.h"
#include "raycast/output_set.h"
#include "raycast/parse_number.h"
#include "raycast/renderer.h"
#include "raycast/scene_bvh.h"
#include "raycast/scene_parser.h"
#include "raycast/signal_cleanup.h"
#include "raycast/tile.h"
#include "raycast/tile_merge.h"

using namespace raycast;

namespace {

constexpr std::string_view kUsage =
    "usage: raycast [--threads N] [--accel bvh|none] [--spp N] [--seed S] [--size W H]\n"
    "               [--depth FILE [NEAR FAR]] [--normals FILE] [--tile K/N] [--crop X0 Y0 X1 Y1]\n"
    "               [--stats] [--quiet]\n"
    "               SCENE.txt OUT.bmp|-\n"
    "       raycast merge OUT.bmp TILE...\n"
    "       raycast diff A.bmp B.bmp [--tolerance LEVELS] [--max-fraction F] [--out DIFF.bmp] [--list N]\n"
    "       raycast explain SCENE.txt X Y [--spp N] [--seed S] [--sample K] [--size W H] [--accel bvh|none] [--json]\n"
    "       raycast --help | --version\n";

constexpr std::string_view kHelp =
    "Renders a scene in the MIT 6.837 / Tsinghua PA1 ray caster format to a 24-bit BMP.\n"
    "OUT '-' is standard output. No output may be an input or another output; all are\n"
    "written to temporary files and renamed into place together once complete.\n"
    "\n"
    "  --threads N          render on N threads (default: all hardware threads); the image\n"
    "                       is the same for every N\n"
    "  --accel bvh|none     bvh (default): bounding volume hierarchies; none: test every\n"
    "                       primitive (the reference path; the same image, slower)\n"
    "  --spp N              N samples per pixel, averaged (default 1: the course's one ray\n"
    "                       through the integer pixel position); a sqrt(N) x sqrt(N) grid\n"
    "                       when N is square, else stratified jitter\n"
    "  --seed S             the jitter's seed (default 0); the image depends on it only\n"
    "  --size W H           render at W x H pixels instead of the camera's size, keeping\n"
    "                       its vertical field of view\n"
    "  --depth FILE [NEAR FAR]  also write the hit distance as grey, white at NEAR, black\n"
    "                       at FAR and for misses (default: the range of the hits)\n"
    "  --normals FILE       also write |normal| per channel, black for misses\n"
    "  --tile K/N           render only band K (0..N-1, 0 at the top) of N equal row bands,\n"
    "                       into a tile file for `raycast merge` instead of a BMP\n"
    "  --crop X0 Y0 X1 Y1   render only pixels X0 <= x < X1, Y0 <= y < Y1 (y = 0 the bottom\n"
    "                       row) into an image of that size: the same bytes as that part of\n"
    "                       the whole render (the default --depth range is the crop's own)\n"
    "  --stats              print timings and counts to stderr, one 'key: value' per line\n"
    "  --quiet              print nothing but errors\n"
    "  --help               show this help\n"
    "  --version            show the version\n"
    "\n"
    "diff compares two BMPs: it prints the largest and mean channel difference and the\n"
    "share of pixels off by more than LEVELS (default 0); it exits 0 when that share is\n"
    "at most F (default 0), 1 when not, 2 when an image cannot be read. --out writes a\n"
    "picture of the difference: A in dim grey, offending pixels in red. --list N prints the\n"
    "N pixels that differ most (largest channel difference first, ties top row first, then\n"
    "left to right), as X Y from the bottom row, ready for `raycast explain SCENE X Y`.\n"
    "\n"
    "explain prints everything the render computes for pixel (X, Y), X from the left, Y from\n"
    "the bottom row: samples, rays, every object tested and where it is written, the nearest\n"
    "hit, its shading per light and the stored bytes; --json as one JSON object (README).\n"
    "--sample K reports only sample K; the other options are the render's.\n"
    "\n"
    "merge assembles the tiles of one render into OUT.bmp, byte for byte the image of the\n"
    "whole render; it refuses tiles that are missing, given twice, or from another scene,\n"
    "size or setting.\n"
    "\n"
    "Exit codes: 0 success, 1 images differ (diff), 2 bad usage, 3 malformed scene or mesh,\n"
    "4 file cannot be read or written.\n";

// What the run is doing, for the message when memory runs out.
std::string_view stage = "starting";

struct UsageFailure {
    std::string message;
};

// The scene file itself cannot be read: an I/O failure, reported with the usage.
struct SceneUnreadable {
    std::string message;
};

int runDiff(const std::vector<std::string_view>& args) {
    std::vector<std::string> files;
    int tolerance = 0;
    Real maxFraction = 0;
    std::string out;
    int listCount = 0;
    for (std::size_t i = 0; i < args.size(); ++i) {
        const std::string_view a = args[i];
        auto value = [&]() -> std::string_view {
            if (i + 1 >= args.size()) throw UsageFailure{"option " + std::string(a) + " needs a value"};
            return args[++i];
        };
        if (a == "--tolerance") {
            const std::string_view v = value();
            if (!parseInt(v, tolerance) || tolerance < 0 || tolerance > 255)
                throw UsageFailure{"--tolerance takes a level 0..255, not '" + std::string(v) + "'"};
        } else if (a == "--max-fraction") {
            const std::string_view v = value();
            if (!parseReal(v, maxFraction) || maxFraction < 0 || maxFraction > 1)
                throw UsageFailure{"--max-fraction takes a number in 0..1, not '" + std::string(v) + "'"};
        } else if (a == "--out") {
            out = std::string(value());
        } else if (a == "--list") {
            const std::string_view v = value();
            if (!parseInt(v, listCount) || listCount < 1)
                throw UsageFailure{"--list takes a count of at least 1, not '" + std::string(v) + "'"};
        } else if (a.size() > 1 && a[0] == '-') {
            throw UsageFailure{"unknown option '" + std::string(a) + "'"};
        } else {
            files.emplace_back(a);
        }
    }
    if (files.size() != 2) throw UsageFailure{"diff needs exactly two images"};
    OutputSet outputs;
    if (!out.empty()) {
        outputs.add(out, "--out");
        outputs.refuseInput(files[0], "image A");
        outputs.refuseInput(files[1], "image B");
    }
    stage = "reading the images";
    RgbImage a, b;
    try {
        a = decodeBmp(readFile(files[0]), files[0]);
        b = decodeBmp(readFile(files[1]), files[1]);
    } catch (const IoError& e) {
        std::cerr << "raycast diff: " << e.what() << '\n';
        return 2;
    }
    if (a.width != b.width || a.height != b.height) {
        std::cout << "size: " << a.width << "x" << a.height << " vs " << b.width << "x" << b.height << '\n';
        std::cerr << "raycast diff: images differ in size\n";
        return 1;
    }
    const ImageDiff diff = compareImages(a, b, tolerance);
    std::cout << "max_difference: " << diff.maxDifference << '\n'
              << "mean_difference: " << diff.meanDifference << '\n'
              << "pixels_over_tolerance: " << diff.pixelsOver << '\n'
              << "fraction_over_tolerance: " << diff.fractionOver << '\n';
    if (listCount > 0) std::cout << differenceListText(largestDifferences(a, b, listCount), a.height);
    if (!out.empty()) {
        stage = "writing the difference picture";
        outputs.stage(0, encodeBmp(diff.picture));
        outputs.commit();
    }
    return diff.fractionOver <= maxFraction ? 0 : 1;
}

int runMerge(const std::vector<std::string_view>& args) {
    if (args.size() < 2) throw UsageFailure{"merge needs OUT.bmp and at least one tile"};
    const std::string out(args[0]);
    for (const auto a : args)
        if (a.size() > 1 && a[0] == '-') throw UsageFailure{"unknown option '" + std::string(a) + "'"};
    OutputSet outputs;
    outputs.add(out, "OUT");
    std::vector<std::string> names(args.begin() + 1, args.end());
    for (const std::string& name : names) outputs.refuseInput(name, "the tile");
    stage = "merging the tiles";
    outputs.stage(0, encodeBmp(mergeTileFiles(names)));
    outputs.commit();
    return 0;
}

TileSpec parseTile(std::string_view v) {
    const std::size_t slash = v.find('/');
    TileSpec tile;
    if (slash == std::string_view::npos || !parseInt(v.substr(0, slash), tile.index) ||
        !parseInt(v.substr(slash + 1), tile.count) || tile.count < 1 || tile.index < 0 || tile.index >= tile.count)
        throw UsageFailure{"--tile takes K/N with 0 <= K < N, not '" + std::string(v) + "'"};
    return tile;
}

// What the pixel bytes depend on besides the scene and the size: a tile's
// `settings`, so that only tiles of one render merge.
std::string renderSettings(int samplesPerPixel, std::uint64_t seed) {
    return std::string("raycast=") + RAYCAST_VERSION + " real=" + (sizeof(Real) == sizeof(float) ? "float" : "double") +
           " spp=" + std::to_string(samplesPerPixel) + " seed=" + std::to_string(seed);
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

// A bar on a terminal's stderr, shown only once a render has run a second.
class ProgressBar {
public:
    ProgressBar() : start_(Clock::now()) {}
    void update(double done) {
        const double elapsed = secondsSince(start_);
        if (elapsed < 1 || (done >= 1 && !shown_)) return;
        shown_ = true;
        constexpr int kWidth = 40;
        const int filled = static_cast<int>(done * kWidth);
        const double remaining = done > 0 ? elapsed * (1 - done) / done : 0;
        std::fprintf(stderr, "\r[%s%s] %3d%%  %.0f s left ", std::string(filled, '#').c_str(),
                     std::string(kWidth - filled, ' ').c_str(), static_cast<int>(done * 100), remaining);
        if (done >= 1) std::fputc('\n', stderr);
        std::fflush(stderr);
    }

private:
    Clock::time_point start_;
    bool shown_ = false;
};

int parseThreads(std::string_view v) {
    int threads = 0;
    if (!parseInt(v, threads) || threads < 1 || threads > 1024)
        throw UsageFailure{"--threads takes a count 1..1024, not '" + std::string(v) + "'"};
    return threads;
}

// --crop X0 Y0 X1 Y1: x from the left, y from the bottom row, X1 and Y1 excluded.
void checkCrop(const PixelRect& r, const PerspectiveCamera& camera) {
    if (!(0 <= r.x0 && r.x0 < r.x1 && r.x1 <= camera.width() && 0 <= r.y0 && r.y0 < r.y1 && r.y1 <= camera.height()))
        throw UsageFailure{"--crop " + std::to_string(r.x0) + " " + std::to_string(r.y0) + " " + std::to_string(r.x1) +
                           " " + std::to_string(r.y1) + " is not inside the " + std::to_string(camera.width()) + "x" +
                           std::to_string(camera.height()) + " image (0 <= X0 < X1 <= W, 0 <= Y0 < Y1 <= H)"};
}

int runRender(const std::vector<std::string_view>& args) {
    const auto start = Clock::now();
    std::vector<std::string> files;
    bool quiet = false, stats = false, accelerate = true;
    int samplesPerPixel = 1;
    std::uint64_t seed = 0;
    int sizeWidth = 0, sizeHeight = 0;
    std::string depthPath, normalsPath;
    bool depthRangeGiven = false;
    Real depthNear = 0, depthFar = 0;
    std::optional<TileSpec> tile;
    std::optional<PixelRect> crop;
    int threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    for (std::size_t i = 0; i < args.size(); ++i) {
        const std::string_view a = args[i];
        auto value = [&]() -> std::string_view {
            if (i + 1 >= args.size()) throw UsageFailure{"option " + std::string(a) + " needs a value"};
            return args[++i];
        };
        if (a == "--quiet") {
            quiet = true;
        } else if (a == "--stats") {
            stats = true;
        } else if (a == "--threads") {
            threads = parseThreads(value());
        } else if (a == "--spp") {
            const std::string_view v = value();
            if (!parseInt(v, samplesPerPixel) || samplesPerPixel < 1 || samplesPerPixel > 65536)
                throw UsageFailure{"--spp takes a count 1..65536, not '" + std::string(v) + "'"};
        } else if (a == "--seed") {
            const std::string_view v = value();
            const auto [end, ec] = std::from_chars(v.data(), v.data() + v.size(), seed);
            if (v.empty() || ec != std::errc() || end != v.data() + v.size())
                throw UsageFailure{"--seed takes a non-negative integer, not '" + std::string(v) + "'"};
        } else if (a == "--size") {
            const std::string_view w = value(), h = value();
            if (!parseInt(w, sizeWidth) || !parseInt(h, sizeHeight) || sizeWidth < 1 || sizeHeight < 1 ||
                static_cast<long long>(sizeWidth) * sizeHeight > SceneParser::kMaxPixels)
                throw UsageFailure{"--size takes a width and a height, at least 1 and at most 2^28 pixels in all, not '" +
                                   std::string(w) + " " + std::string(h) + "'"};
        } else if (a == "--depth") {
            depthPath = std::string(value());
            // NEAR FAR are optional: taken when the next two words are numbers.
            Real nearValue = 0, farValue = 0;
            if (i + 2 < args.size() && parseReal(args[i + 1], nearValue) && parseReal(args[i + 2], farValue)) {
                depthRangeGiven = true;
                depthNear = nearValue;
                depthFar = farValue;
                i += 2;
            }
        } else if (a == "--normals") {
            normalsPath = std::string(value());
        } else if (a == "--tile") {
            tile = parseTile(value());
        } else if (a == "--crop") {
            PixelRect rect;
            for (int* bound : {&rect.x0, &rect.y0, &rect.x1, &rect.y1})
                if (const std::string_view v = value(); !parseInt(v, *bound))
                    throw UsageFailure{"--crop takes four pixel positions X0 Y0 X1 Y1, not '" + std::string(v) + "'"};
            crop = rect;
        } else if (a == "--accel") {
            const std::string_view v = value();
            if (v != "bvh" && v != "none") throw UsageFailure{"--accel takes bvh or none, not '" + std::string(v) + "'"};
            accelerate = v == "bvh";
        } else if (a.size() > 1 && a[0] == '-') {
            throw UsageFailure{"unknown option '" + std::string(a) + "'"};
        } else {
            files.emplace_back(a);
        }
    }
    if (files.size() != 2) throw UsageFailure{files.size() < 2 ? "missing arguments" : "too many arguments"};
    if (tile && crop) throw UsageFailure{"--crop cannot be combined with --tile"};
    if (tile && (!depthPath.empty() || !normalsPath.empty()))
        throw UsageFailure{"--tile cannot be combined with --depth or --normals (render those whole)"};
    const std::string& scenePath = files[0];
    const std::string& outPath = files[1];
    OutputSet outputs;
    const std::size_t outIndex = outputs.add(outPath, "OUT");
    const std::size_t depthIndex = depthPath.empty() ? 0 : outputs.add(depthPath, "--depth");
    const std::size_t normalsIndex = normalsPath.empty() ? 0 : outputs.add(normalsPath, "--normals");
    outputs.refuseInput(scenePath, "the scene file");
    stage = "parsing the scene";

    // An unreadable scene is a misuse too: the usage follows the message.
    const auto readScene = [&] {
        try {
            return loadScene(scenePath, [&](const std::string& warning) {
                if (!quiet) std::cerr << warning << '\n';
            });
        } catch (const IoError& e) {
            throw SceneUnreadable{e.what()};
        }
    };
    Scene scene = readScene();
    for (std::size_t k = 1; k < scene.sourceFiles.size(); ++k)
        outputs.refuseInput(scene.sourceFiles[k], "a mesh of the scene");
    if (sizeWidth > 0) scene.camera = scene.camera.withResolution(sizeWidth, sizeHeight);
    if (crop) checkCrop(*crop, scene.camera);
    if (tile && tile->count > scene.camera.height())
        throw UsageFailure{"--tile " + std::to_string(tile->index) + "/" + std::to_string(tile->count) +
                           ": the image has only " + std::to_string(scene.camera.height()) + " rows"};
    // The files are read a second time for this, and only for tiles: hashing
    // them during every parse would cost plain renders the time.
    std::string sceneFingerprint;
    if (tile) {
        Fingerprint fingerprint;
        for (const std::string& file : scene.sourceFiles) fingerprint.add(readFile(file));
        sceneFingerprint = fingerprint.hex();
    }
    const double parseSeconds = secondsSince(start);

    stage = "building the BVH";
    const auto buildStart = Clock::now();
    std::unique_ptr<SceneBvh> bvh;
    if (accelerate) bvh = std::make_unique<SceneBvh>(*scene.group, threads);
    const Object3D& objects = bvh ? static_cast<const Object3D&>(*bvh) : *scene.group;
    const double buildSeconds = secondsSince(buildStart);

    stage = "rendering";
    const auto renderStart = Clock::now();
    RenderOptions options;
    options.threads = threads;
    options.samplesPerPixel = samplesPerPixel;
    options.seed = seed;
    if (tile) options.rows = tileRows(scene.camera.height(), *tile);
    options.crop = crop;
    ProgressBar bar;
    if (!quiet && isatty(fileno(stderr))) options.progress = [&](double done) { bar.update(done); };
    PixelHits hits;
    const bool wantHits = !depthPath.empty() || !normalsPath.empty();
    const RgbImage image = renderBytes(scene, objects, options, wantHits ? &hits : nullptr);
    const double renderSeconds = secondsSince(renderStart);

    stage = "writing the images";
    const auto writeStart = Clock::now();
    if (tile) {
        const TileHeader header{sceneFingerprint, renderSettings(samplesPerPixel, seed), scene.camera.width(),
                                scene.camera.height(), *tile};
        outputs.stage(outIndex, encodeTile(header, image));
    } else {
        outputs.stage(outIndex, encodeBmp(image));
    }
    if (!depthPath.empty()) {
        if (!depthRangeGiven) {
            depthNear = std::numeric_limits<Real>::infinity();
            depthFar = -depthNear;
            for (const Real t : hits.distance)
                if (std::isfinite(t)) {
                    depthNear = std::min(depthNear, t);
                    depthFar = std::max(depthFar, t);
                }
        }
        outputs.stage(depthIndex, encodeBmp(depthImage(hits, image.width, image.height, depthNear, depthFar)));
    }
    if (!normalsPath.empty()) outputs.stage(normalsIndex, encodeBmp(normalImage(hits, image.width, image.height)));
    outputs.commit();
    const double writeSeconds = secondsSince(writeStart);

    if (stats) {
        const PrimitiveCounts counts = countPrimitives(*scene.group);
        const double rays = double(image.width) * image.height * samplesPerPixel;
        std::fprintf(stderr,
                     "triangles: %zu\nobjects: %zu\nbvh_nodes: %zu\nparse_s: %.6f\nbuild_s: %.6f\n"
                     "render_s: %.6f\nwrite_s: %.6f\ntotal_s: %.6f\nrays: %.0f\nmrays_per_s: %.3f\n"
                     "threads: %d\npeak_rss_mb: %.1f\n",
                     counts.triangles, counts.objects, bvh ? bvh->nodeCount() : 0, parseSeconds,
                     buildSeconds, renderSeconds, writeSeconds, secondsSince(start), rays,
                     rays / renderSeconds / 1e6, threads, peakRssMb());
    }
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    installSignalCleanup();
    const std::vector<std::string_view> args(argv + 1, argv + argc);
    try {
        if (args.size() == 1 && args[0] == "--help") {
            std::cout << kUsage << '\n' << kHelp;
            return 0;
        }
        if (args.size() == 1 && args[0] == "--version") {
            std::cout << "raycast " << RAYCAST_VERSION << '\n';
            return 0;
        }
        if (!args.empty() && args[0] == "diff") return runDiff({args.begin() + 1, args.end()});
        if (!args.empty() && args[0] == "merge") return runMerge({args.begin() + 1, args.end()});
        if (!args.empty() && args[0] == "explain") return runExplain({args.begin() + 1, args.end()});
        return runRender(args);
    } catch (const UsageFailure& e) {
        std::cerr << "raycast: error: " << e.message << '\n' << kUsage;
        return static_cast<int>(ExitCode::Usage);
    } catch (const SceneUnreadable& e) {
        std::cerr << "raycast: " << e.message << '\n' << kUsage;
        return static_cast<int>(ExitCode::Io);
    } catch (const InputError& e) {
        std::cerr << e.what() << '\n';
        return static_cast<int>(e.code());
    } catch (const Error& e) {
        std::cerr << "raycast: " << e.what() << '\n';
        if (e.code() == ExitCode::Usage) std::cerr << kUsage;
        return static_cast<int>(e.code());
    } catch (const std::bad_alloc&) {
        std::cerr << "raycast: error: out of memory while " << stage << '\n';
        return static_cast<int>(ExitCode::Io);
    }
}
