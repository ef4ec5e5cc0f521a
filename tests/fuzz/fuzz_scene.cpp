// libFuzzer target: the buffer is a scene text, parsed as `fuzz.txt`.
//
// raycast::Error (InputError, IoError) is the expected answer to bad input;
// any other exception, a sanitizer report, a crash, a leak or a slow input is
// a bug. A scene that parses is then traced for a 5x5 grid of pixels (never at
// its own resolution, which may be 2^28 pixels), once through the brute-force
// Group and once through a SceneBvh, and the two must agree on every Hit
// (found, t, normal, material) and every colour; cast as packets, every lane
// must get the SceneBvh's single-ray hit; otherwise __builtin_trap().
//
// Files: `TriangleMesh { obj_file PATH }` reads PATH, so a fuzzed scene could
// name any file. The parser's scene folder is a fresh temporary folder that
// holds only copies of the project's own small meshes (mesh/cube.obj,
// mesh/forms.obj, mesh/bunny_200.obj and the malformed ones of
// tests/malformed/mesh), so that meshes, their BVHs and Transforms of them are
// fuzzed too. Inputs that mention obj_file together with ".." or with a '/'
// that starts a word (an absolute path) are skipped, so only paths inside that
// folder or inside the working directory can be reached: run the target with
// an empty working directory, as tests/fuzz/run.sh does.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <random>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "raycast/core/error.h"
#include "raycast/render/renderer.h"
#include "raycast/accel/scene_bvh.h"
#include "raycast/io/scene_parser.h"
#include "packet_check.h"

#ifndef RAYCAST_SOURCE_DIR
#define RAYCAST_SOURCE_DIR "."
#endif

namespace fs = std::filesystem;

namespace {

fs::path g_sceneDir;

void removeSceneDir() {
    std::error_code ec;
    if (!g_sceneDir.empty()) fs::remove_all(g_sceneDir, ec);
}

void copyMeshes(const fs::path& from, const fs::path& to, bool skipLarge) {
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(from, ec)) {
        if (!entry.is_regular_file(ec) || entry.path().extension() != ".obj") continue;
        // bunny_1k would let a 64 KiB scene load ~1600 meshes of 1000 faces: slow, not buggy.
        if (skipLarge && entry.file_size(ec) > 8192) continue;
        fs::copy_file(entry.path(), to / entry.path().filename(), fs::copy_options::overwrite_existing, ec);
    }
}

bool nameChar(unsigned char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-' ||
           c == '.';
}

// True when the input could name a file outside the scene and working folders.
bool mayEscape(std::string_view text) {
    if (text.find("obj_file") == std::string_view::npos) return false;
    if (text.find("..") != std::string_view::npos) return true;
    for (std::size_t i = 0; i < text.size(); ++i)
        if (text[i] == '/' && (i == 0 || !nameChar(static_cast<unsigned char>(text[i - 1])))) return true;
    return false;
}

bool sameReal(raycast::Real a, raycast::Real b) { return a == b || (std::isnan(a) && std::isnan(b)); }
bool sameVec(const raycast::Vec3& a, const raycast::Vec3& b) {
    return sameReal(a.x, b.x) && sameReal(a.y, b.y) && sameReal(a.z, b.z);
}

void report(const char* what, int i, int j, const raycast::Hit& a, const raycast::Hit& b) {
    std::fprintf(stderr,
                 "fuzz_scene: %s differ at pixel (%d, %d):\n"
                 "  Group:    found %d t %.17g normal (%.17g %.17g %.17g) material %d\n"
                 "  SceneBvh: found %d t %.17g normal (%.17g %.17g %.17g) material %d\n",
                 what, i, j, a.found(), a.t, a.normal.x, a.normal.y, a.normal.z, a.material, b.found(), b.t,
                 b.normal.x, b.normal.y, b.normal.z, b.material);
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
    std::error_code ec;
    const fs::path base = fs::temp_directory_path(ec);
    std::random_device random;
    for (int attempt = 0; attempt < 100; ++attempt) {
        const fs::path dir = base / ("raycast-fuzz-scene-" + std::to_string(random()) + std::to_string(random()));
        if (fs::create_directory(dir, ec)) {
            g_sceneDir = dir;
            break;
        }
    }
    if (g_sceneDir.empty()) {
        std::fprintf(stderr, "fuzz_scene: cannot create a temporary scene folder\n");
        std::abort();
    }
    std::atexit(removeSceneDir);
    fs::create_directory(g_sceneDir / "mesh", ec);
    copyMeshes(fs::path(RAYCAST_SOURCE_DIR) / "testcases" / "mesh", g_sceneDir / "mesh", true);
    copyMeshes(fs::path(RAYCAST_SOURCE_DIR) / "tests" / "malformed" / "mesh", g_sceneDir / "mesh", true);
    if (!fs::is_empty(fs::current_path(ec), ec))
        std::fprintf(stderr,
                     "fuzz_scene: warning: the working directory is not empty; relative obj_file paths are also "
                     "looked up there. Run from an empty folder (tests/fuzz/run.sh does).\n");
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    std::string text(reinterpret_cast<const char*>(data), size);
    if (mayEscape(text)) return -1;  // not added to the corpus
    std::optional<raycast::Scene> parsed;
    try {
        parsed = raycast::SceneParser(std::move(text), "fuzz.txt", g_sceneDir, [](const std::string& warning) {
                    // Warnings are expected; only make sure they are well-formed strings.
                    if (warning.empty()) __builtin_trap();
                }).parse();
    } catch (const raycast::Error&) {
        return 0;
    }
    const raycast::Scene& scene = *parsed;
    if (!scene.group) __builtin_trap();

    const raycast::SceneBvh bvh(*scene.group, 1);
    const int w = scene.camera.width(), h = scene.camera.height();
    if (w <= 0 || h <= 0) __builtin_trap();
    // Corners, centre and the quarters between them: 25 pixels at most.
    const int xs[5] = {0, w / 4, w / 2, (3 * w) / 4, w - 1};
    const int ys[5] = {0, h / 4, h / 2, (3 * h) / 4, h - 1};
    std::vector<raycast::Ray> cast;
    for (const int i : xs)
        for (const int j : ys) {
            const raycast::Ray ray = scene.camera.generateRay(i, j);
            cast.push_back(ray);
            raycast::Hit brute, fast;
            const bool hitBrute = scene.group->intersect(ray, brute);
            const bool hitFast = bvh.intersect(ray, fast);
            if (hitBrute != brute.found() || hitFast != fast.found() ||
                brute.found() != fast.found() || !sameReal(brute.t, fast.t) || brute.material != fast.material ||
                (brute.found() && !sameVec(brute.normal, fast.normal))) {
                report("hits", i, j, brute, fast);
                __builtin_trap();
            }
            if (brute.found() && brute.material >= static_cast<int>(scene.materials.size())) __builtin_trap();
            const raycast::Vec3 colourBrute = raycast::traceRay(scene, *scene.group, ray);
            const raycast::Vec3 colourFast = raycast::traceRay(scene, bvh, ray);
            if (!sameVec(colourBrute, colourFast)) {
                report("colours", i, j, brute, fast);
                __builtin_trap();
            }
        }
    // As packets of those rays, and of the square of pixels the renderer
    // would cast at the image centre.
    fuzzcheck::checkPackets(bvh, cast);
    cast.clear();
    for (int k = 0; k < raycast::kPacketSize; ++k)
        cast.push_back(scene.camera.generateRay(std::min(w - 1, w / 2 + k % raycast::kPacketWidth),
                                                std::min(h - 1, h / 2 + k / raycast::kPacketWidth)));
    fuzzcheck::checkPackets(bvh, cast);
    return 0;
}
