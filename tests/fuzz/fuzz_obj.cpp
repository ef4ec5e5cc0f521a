// libFuzzer target: the buffer is a Wavefront OBJ text, parsed as `fuzz.obj`.
//
// raycast::Error is the expected answer to bad input; any other exception, a
// sanitizer report, a crash, a leak or a slow input is a bug. A mesh that
// parses must have faces, all indices in range and no zero-area face; then a
// few rays aimed at face centroids from outside the mesh's box must meet the
// same Hit (found, t, normal, material) through Mesh::intersect (brute force)
// and through a MeshBvh, and the same again cast as packets; otherwise
// __builtin_trap(). No file is read.
//
// And a differential check of the number fast path: the first words of the
// input are read as a vertex coordinate by `v X 0 0` (the fast path, Clinger's
// algorithm) and by `v X 0 0 1` (the general path, std::from_chars, taken for
// any vertex with a fourth number); both must accept or refuse X alike and
// agree on its bits.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

#include "raycast/core/error.h"
#include "raycast/scene/mesh.h"
#include "raycast/accel/mesh_bvh.h"
#include "raycast/io/obj_loader.h"
#include "packet_check.h"

namespace {

using raycast::Real;
using raycast::Vec3;

bool sameReal(Real a, Real b) { return a == b || (std::isnan(a) && std::isnan(b)); }
bool sameVec(const Vec3& a, const Vec3& b) { return sameReal(a.x, b.x) && sameReal(a.y, b.y) && sameReal(a.z, b.z); }

bool isBlank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v'; }

// The first coordinate of `v <word> 0 0<tail>` and two more vertices with a face, or false if refused.
bool readCoordinate(std::string_view word, const char* tail, Real& x) {
    const std::string text = "v " + std::string(word) + " 0 0" + tail + "\nv 0 1 0\nv 0 0 1\nf 1 2 3\n";
    try {
        x = raycast::parseObj(text, "number.obj").mesh.vertices.at(0).x;
        return true;
    } catch (const raycast::Error&) {
        return false;
    }
}

void checkNumbers(std::string_view text) {
    int checked = 0;
    for (std::size_t i = 0; i < text.size() && checked < 4;) {
        while (i < text.size() && isBlank(text[i])) ++i;
        std::size_t j = i;
        while (j < text.size() && !isBlank(text[j])) ++j;
        const std::string_view word = text.substr(i, j - i);
        i = j;
        // Only words that could be numbers; '#' would start a comment.
        if (word.empty() || word.size() > 40 || word.find('#') != std::string_view::npos ||
            !(word[0] == '-' || word[0] == '+' || word[0] == '.' || (word[0] >= '0' && word[0] <= '9')))
            continue;
        ++checked;
        Real fast = 0, general = 0;
        const bool fastOk = readCoordinate(word, "", fast);
        const bool generalOk = readCoordinate(word, " 1", general);
        if (fastOk != generalOk || (fastOk && std::memcmp(&fast, &general, sizeof(Real)) != 0)) {
            std::fprintf(stderr, "fuzz_obj: '%.*s' reads as %s %.17g (v X 0 0) but as %s %.17g (v X 0 0 1)\n",
                         static_cast<int>(word.size()), word.data(), fastOk ? "" : "an error,", fast,
                         generalOk ? "" : "an error,", general);
            __builtin_trap();
        }
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    checkNumbers(text);
    raycast::ObjResult result;
    try {
        result = raycast::parseObj(text, "fuzz.obj");
    } catch (const raycast::Error&) {
        return 0;
    }
    const auto& vertices = result.mesh.vertices;
    const auto& faces = result.mesh.faces;
    if (faces.empty() || result.degenerateFaces < 0) __builtin_trap();
    for (const auto& f : faces)
        for (const int index : f)
            if (index < 0 || static_cast<std::size_t>(index) >= vertices.size()) __builtin_trap();
    for (const auto& v : vertices)
        if (!raycast::isFinite(v)) __builtin_trap();

    // The box of the vertices, and origins a little outside it on all six sides.
    Vec3 lo = vertices[0], hi = vertices[0];
    for (const auto& v : vertices) {
        lo = {std::min(lo.x, v.x), std::min(lo.y, v.y), std::min(lo.z, v.z)};
        hi = {std::max(hi.x, v.x), std::max(hi.y, v.y), std::max(hi.z, v.z)};
    }
    const Vec3 centre = (lo + hi) * Real(0.5);
    const Real reach = std::max({hi.x - lo.x, hi.y - lo.y, hi.z - lo.z, Real(1)});
    const Vec3 origins[6] = {centre + Vec3{reach, 0, 0}, centre - Vec3{reach, 0, 0}, centre + Vec3{0, reach, 0},
                             centre - Vec3{0, reach, 0}, centre + Vec3{0, 0, reach}, centre - Vec3{0, 0, reach}};

    const raycast::Mesh mesh(std::move(result.mesh), 0);
    const raycast::MeshBvh tree(mesh.data(), 1);
    const raycast::MeshInstance bvh(tree, mesh.material());
    const auto& v = mesh.data().vertices;
    const auto& fs = mesh.data().faces;
    const std::size_t samples = std::min<std::size_t>(fs.size(), 8);
    std::vector<raycast::Ray> cast;
    for (std::size_t s = 0; s < samples; ++s) {
        const auto& f = fs[s * fs.size() / samples];
        const Vec3 target = (v[f[0]] + v[f[1]] + v[f[2]]) / Real(3);
        for (const Vec3& origin : origins) {
            const raycast::Ray ray{origin, target - origin};
            if (!raycast::isFinite(ray.origin) || !raycast::isFinite(ray.direction)) continue;
            cast.push_back(ray);
            raycast::Hit brute, fast;
            const bool hitBrute = mesh.intersect(ray, brute);
            const bool hitFast = bvh.intersect(ray, fast);
            if (hitBrute != hitFast || hitBrute != brute.found() || hitFast != fast.found() ||
                (brute.found() && (!sameReal(brute.t, fast.t) || !sameVec(brute.normal, fast.normal) ||
                                   brute.material != fast.material))) {
                std::fprintf(stderr,
                             "fuzz_obj: hits differ for the ray from (%.17g %.17g %.17g) to (%.17g %.17g %.17g):\n"
                             "  Mesh:    found %d t %.17g normal (%.17g %.17g %.17g)\n"
                             "  MeshBvh: found %d t %.17g normal (%.17g %.17g %.17g)\n",
                             origin.x, origin.y, origin.z, target.x, target.y, target.z, brute.found(), brute.t,
                             brute.normal.x, brute.normal.y, brute.normal.z, fast.found(), fast.t, fast.normal.x,
                             fast.normal.y, fast.normal.z);
                __builtin_trap();
            }
        }
    }
    fuzzcheck::checkPackets(bvh, cast);
    return 0;
}
