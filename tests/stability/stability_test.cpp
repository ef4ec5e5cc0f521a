// Numerical stability: extreme but legal scenes (tests/stability/scenes, made
// by gen_scenes.py) rendered through the library, with properties checked on
// the float Image that render() returns, before any quantization:
//
//   * no pixel holds NaN or infinity;
//   * where a ray certainly hits or certainly misses (decided in long double,
//     outside a band of a few rounding errors of Real around the silhouette),
//     the image agrees: no holes below a horizon, no leaks between the
//     triangles of a closed mesh, nothing where there is nothing;
//   * shading agrees with the course formula evaluated in long double, and its
//     error does not jump from pixel to pixel (no speckle);
//   * exact ties go to the primitive first in the file, and everything is the
//     same on 1 and 7 threads, through the BVH and by brute force.
//
// Marker convention of the scenes: the background is pure blue (0 0 1) and no
// material or light has any blue, so a pixel hit something iff its blue is 0.
//
//   stability_test --scenes DIR [--raycast EXE --work DIR] [--list] [CASE...]
//
// runs the named cases (all without names); --list prints the case names. The
// cases that check the command line's BMP files need --raycast and --work.
// Tolerances are multiples of Real's unit roundoff kU or stated in levels
// (1/255), each justified where it is used; the CMake side (translations and
// scalings through `raycast diff`) is justified in CMakeLists.txt.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "check.h"
#include "raycast/io/bmp.h"
#include "raycast/core/image.h"
#include "raycast/render/renderer.h"
#include "raycast/accel/scene_bvh.h"
#include "raycast/io/scene_parser.h"

using namespace raycast;

namespace {

std::string gScenes;   // tests/stability/scenes
std::string gRaycast;  // the raycast executable
std::string gWork;     // a scratch folder for the command line's outputs

constexpr bool kFloat = sizeof(Real) == 4;
// The unit roundoff of Real: every bound below is a small multiple of it.
constexpr long double kU = std::numeric_limits<Real>::epsilon() / 2.0L;

// ---------------------------------------------------------------------------
// Loading and rendering

Scene load(const std::string& name) {
    return loadScene(gScenes + "/" + name, [](const std::string&) {});
}

Image renderWith(const Scene& scene, const Object3D& objects, int threads) {
    RenderOptions options;
    options.threads = threads;
    return render(scene, objects, options);
}

// The brute-force path, as the issue asks: render(scene, *scene.group, ...).
Image renderGroup(const Scene& scene, int threads = 2) { return renderWith(scene, *scene.group, threads); }

Image renderBvh(const Scene& scene, int threads = 2) {
    const SceneBvh bvh(*scene.group, threads);
    return renderWith(scene, bvh, threads);
}

bool sameImage(const Image& a, const Image& b) {
    if (a.width != b.width || a.height != b.height) return false;
    for (std::size_t k = 0; k < a.pixels.size(); ++k)
        if (!(a.pixels[k] == b.pixels[k])) return false;
    return true;
}

bool isHit(const Vec3& c) { return c.z < Real(0.5); }

void setCamera(Scene& scene, Vec3 center, Vec3 direction, Vec3 up, Real degrees, int width, int height) {
    scene.camera = PerspectiveCamera(center, direction, up, degreesToRadians(degrees), width, height);
}

std::string describe(const Vec3& v) {
    std::ostringstream out;
    out.precision(9);
    out << "(" << v.x << ", " << v.y << ", " << v.z << ")";
    return out.str();
}

// ---------------------------------------------------------------------------
// Image properties; each returns a count of offending pixels (0 = property
// holds), and reports the first offender on stderr.

long long countNonFinite(const Image& image, const std::string& what) {
    long long bad = 0;
    for (int j = 0; j < image.height; ++j)
        for (int i = 0; i < image.width; ++i)
            if (!isFinite(image.at(i, j)) && bad++ == 0)
                std::cerr << what << ": pixel (" << i << ", " << j << ") = " << describe(image.at(i, j)) << '\n';
    return bad;
}

long long countMisses(const Image& image, const std::string& what) {
    long long bad = 0;
    for (int j = 0; j < image.height; ++j)
        for (int i = 0; i < image.width; ++i)
            if (!isHit(image.at(i, j)) && bad++ == 0)
                std::cerr << what << ": pixel (" << i << ", " << j << ") is background\n";
    return bad;
}

// Holes below a horizon: background pixels with a hit somewhere above them in
// their column (row 0 is the bottom; the ground fills each column from below).
long long countHolesBelowHorizon(const Image& image, const std::string& what) {
    long long bad = 0;
    for (int i = 0; i < image.width; ++i) {
        int top = -1;
        for (int j = 0; j < image.height; ++j)
            if (isHit(image.at(i, j))) top = j;
        for (int j = 0; j < top; ++j)
            if (!isHit(image.at(i, j)) && bad++ == 0)
                std::cerr << what << ": hole at (" << i << ", " << j << ") below the hit at row " << top << '\n';
    }
    return bad;
}

// The largest change of the horizon's row between neighbouring columns.
int horizonJump(const Image& image) {
    int jump = 0, previous = -1;
    for (int i = 0; i < image.width; ++i) {
        int hits = 0;
        for (int j = 0; j < image.height; ++j) hits += isHit(image.at(i, j));
        if (i > 0) jump = std::max(jump, std::abs(hits - previous));
        previous = hits;
    }
    return jump;
}

// ---------------------------------------------------------------------------
// What a ray certainly does, in long double from the ray raycast's camera made.

using LD = long double;
struct VL {
    LD x, y, z;
};
VL toL(const Vec3& v) { return {v.x, v.y, v.z}; }
VL operator-(VL a, VL b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
VL operator+(VL a, VL b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
VL operator*(VL a, LD s) { return {a.x * s, a.y * s, a.z * s}; }
LD dotL(VL a, VL b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
LD lengthL(VL a) { return std::sqrt(dotL(a, a)); }

enum class Expect { Hit, Miss, Either };

Expect either(Expect a, Expect b) {
    if (a == Expect::Hit || b == Expect::Hit) return Expect::Hit;
    if (a == Expect::Miss && b == Expect::Miss) return Expect::Miss;
    return Expect::Either;
}

// A sphere of centre c and radius r. The band left undecided is 4 u (|o - c| + r)
// wide in distance from the centre: raycast's closest-approach computation
// (the Ray Tracing Gems formulation) rounds |o - c|-sized numbers a few times.
Expect sphereExpect(const Ray& ray, VL c, LD r, LD rInner = -1) {
    if (rInner < 0) rInner = r;
    const VL d = toL(ray.direction), f = toL(ray.origin) - c;
    const LD a = dotL(d, d), b = dotL(f, d);
    const LD rho = lengthL(f - d * (b / a));
    const LD band = 4 * kU * (lengthL(f) + r);
    if (rho > r + band) return Expect::Miss;
    if (rho > rInner - band) return Expect::Either;
    const LD tFar = (-b + std::sqrt(a * (rInner * rInner - rho * rho))) / a;
    const LD tBand = 4 * kU * (std::abs(b) / a + r);
    if (tFar > tBand) return Expect::Hit;
    // Behind the camera entirely: the outer sphere's far root decides.
    const LD tFarOuter = (-b + std::sqrt(a * std::max<LD>(0, r * r - rho * rho))) / a;
    return tFarOuter < -tBand ? Expect::Miss : Expect::Either;
}

// The plane n.x = offset, the camera on its positive side: a ray hits iff it
// goes toward the plane, n.d < 0, decided outside a band of a few roundings.
Expect planeExpect(const Ray& ray, VL n, LD offset) {
    const VL d = toL(ray.direction);
    const LD side = dotL(n, toL(ray.origin)) - offset;
    const LD nd = dotL(n, d);
    const LD band = 8 * kU * lengthL(n) * lengthL(d) * (1 + std::abs(side));
    if (side <= 0) return Expect::Either;  // not used: cameras sit above their planes
    if (nd < -band) return Expect::Hit;
    if (nd > band) return Expect::Miss;
    return Expect::Either;
}

// The box [lo, hi]^3 (slabs). Certain when the ray's overlap with the box is
// clearly positive or clearly negative.
Expect boxExpect(const Ray& ray, LD lo, LD hi, LD* entry = nullptr) {
    const VL o = toL(ray.origin), d = toL(ray.direction);
    LD tNear = -std::numeric_limits<LD>::infinity(), tFar = std::numeric_limits<LD>::infinity();
    const LD oc[3] = {o.x, o.y, o.z}, dc[3] = {d.x, d.y, d.z};
    for (int k = 0; k < 3; ++k) {
        if (dc[k] == 0) {
            const LD edge = 64 * kU * (std::abs(oc[k]) + hi - lo);
            if (oc[k] < lo - edge || oc[k] > hi + edge) return Expect::Miss;
            if (oc[k] < lo + edge || oc[k] > hi - edge) return Expect::Either;
            continue;
        }
        LD t0 = (lo - oc[k]) / dc[k], t1 = (hi - oc[k]) / dc[k];
        if (t0 > t1) std::swap(t0, t1);
        tNear = std::max(tNear, t0);
        tFar = std::min(tFar, t1);
    }
    const LD band = 64 * kU * (lengthL(o) + hi - lo);
    if (entry) *entry = tNear;
    if (tFar - tNear > band && tFar > band) return Expect::Hit;
    if (tFar - tNear < -band || tFar < -band) return Expect::Miss;
    return Expect::Either;
}

struct MaskReport {
    long long tested = 0, wrongHits = 0, wrongMisses = 0;
};

// Compares the image's hits with `expect(ray)` for every pixel.
template <typename F>
MaskReport compareMask(const Scene& scene, const Image& image, F&& expect, const std::string& what) {
    MaskReport report;
    for (int j = 0; j < image.height; ++j)
        for (int i = 0; i < image.width; ++i) {
            const Ray ray = scene.camera.generateRay(Real(i), Real(j));
            const Expect e = expect(ray);
            if (e == Expect::Either) continue;
            ++report.tested;
            const bool hit = isHit(image.at(i, j));
            if (e == Expect::Hit && !hit && report.wrongMisses++ == 0)
                std::cerr << what << ": pixel (" << i << ", " << j << ") should hit, is background\n";
            if (e == Expect::Miss && hit && report.wrongHits++ == 0)
                std::cerr << what << ": pixel (" << i << ", " << j << ") should miss, is "
                          << describe(image.at(i, j)) << '\n';
        }
    return report;
}

#define CHECK_MASK(report, minimumTested)           \
    do {                                            \
        const MaskReport check_r = (report);        \
        CHECK_EQ(check_r.wrongMisses, 0LL);         \
        CHECK_EQ(check_r.wrongHits, 0LL);           \
        CHECK(check_r.tested >= (minimumTested));   \
    } while (0)

// The course's shading of the nearest hit, evaluated in long double from the
// ray raycast's camera made: the hit point, normal, the Phong sum. Lights are
// asked for their direction at the exact hit point rounded to Real, so what
// differs from raycast is its own hit point and normal: a wrong t (a speckle)
// or a wrong normal shows as a colour error.
struct Surface {
    bool sphere;
    VL centreOrNormal;
    LD radiusOrOffset;
    int material;
};

bool referenceColour(const Scene& scene, const Ray& ray, const Surface& s, VL& colour) {
    const VL o = toL(ray.origin), d = toL(ray.direction);
    LD t = 0;
    VL n;
    if (s.sphere) {
        const VL f = o - s.centreOrNormal;
        const LD a = dotL(d, d), b = dotL(f, d), c = dotL(f, f) - s.radiusOrOffset * s.radiusOrOffset;
        const LD disc = b * b - a * c;
        if (disc < 0) return false;
        const LD t0 = (-b - std::sqrt(disc)) / a, t1 = (-b + std::sqrt(disc)) / a;
        t = t0 > 0 ? t0 : t1;
        if (!(t > 0)) return false;
        n = ((o - s.centreOrNormal) + VL{d.x * t, d.y * t, d.z * t}) * (1 / s.radiusOrOffset);
    } else {
        const LD nd = dotL(s.centreOrNormal, d);
        if (nd == 0) return false;
        t = (s.radiusOrOffset - dotL(s.centreOrNormal, o)) / nd;
        if (!(t > 0)) return false;
        n = s.centreOrNormal * (1 / lengthL(s.centreOrNormal));
    }
    const VL p{o.x + d.x * t, o.y + d.y * t, o.z + d.z * t};
    const VL v = d * (-1 / lengthL(d));
    const PhongMaterial& m = scene.materials[s.material];
    colour = {0, 0, 0};
    for (const auto& light : scene.lights) {
        const VL l = toL(light->directionFrom(Vec3(Real(p.x), Real(p.y), Real(p.z))));
        const LD nl = dotL(n, l);
        const VL r = n * (2 * nl) - l;
        const LD spec = std::pow(std::max<LD>(0, dotL(r, v)), LD(m.shininess));
        const LD diff = std::max<LD>(0, nl);
        const Vec3& lc = light->color();
        colour.x += lc.x * (m.diffuseColor.x * diff + m.specularColor.x * spec);
        colour.y += lc.y * (m.diffuseColor.y * diff + m.specularColor.y * spec);
        colour.z += lc.z * (m.diffuseColor.z * diff + m.specularColor.z * spec);
    }
    return true;
}

// The image against the long-double shading, over the pixels whose hit is
// certain (`expect` says Hit): the signed error E = image - reference, in
// levels (255 per unit) per channel, summarized as
//   error:   max |E|, the accuracy;
//   speckle: max |E - mean of E over the 4 neighbours| (where all 4 are
//            certain hits): how much the error jumps from one pixel to the
//            next. A systematic error (float rounding of a sphere's r^2 shifts
//            the whole ground) is smooth; a wrong t or normal on one pixel is not.
struct ShadingReport {
    double error = 0, speckle = 0;
};

template <typename F>
ShadingReport shadingReport(const Scene& scene, const Image& image, const Surface& surface, F&& expect,
                            const std::string& what) {
    const int w = image.width, h = image.height;
    std::vector<Vec3> err(std::size_t(w) * h);
    std::vector<char> known(std::size_t(w) * h, 0);
    ShadingReport report;
    int ei = -1, ej = -1, si = -1, sj = -1;
    for (int j = 0; j < h; ++j)
        for (int i = 0; i < w; ++i) {
            const Ray ray = scene.camera.generateRay(Real(i), Real(j));
            VL ref;
            if (expect(ray) != Expect::Hit || !referenceColour(scene, ray, surface, ref)) continue;
            const Vec3 c = image.at(i, j);
            const std::size_t k = std::size_t(j) * w + i;
            err[k] = Vec3(Real((c.x - ref.x) * 255), Real((c.y - ref.y) * 255), Real((c.z - ref.z) * 255));
            known[k] = 1;
            const double e = std::max({std::abs(err[k].x), std::abs(err[k].y), std::abs(err[k].z)});
            if (!(e <= report.error)) report.error = e, ei = i, ej = j;
        }
    for (int j = 1; j + 1 < h; ++j)
        for (int i = 1; i + 1 < w; ++i) {
            const std::size_t k = std::size_t(j) * w + i;
            if (!known[k] || !known[k - 1] || !known[k + 1] || !known[k - w] || !known[k + w]) continue;
            for (int c = 0; c < 3; ++c) {
                const double jump = std::abs(double(err[k][c]) - (double(err[k - 1][c]) + err[k + 1][c] +
                                                                   err[k - w][c] + err[k + w][c]) / 4);
                if (!(jump <= report.speckle)) report.speckle = jump, si = i, sj = j;
            }
        }
    std::cout << what << ": shading error " << report.error << " levels at (" << ei << ", " << ej << "), speckle "
              << report.speckle << " levels at (" << si << ", " << sj << ")\n";
    return report;
}

// Bounds on those, in levels. double: the reference and raycast differ by a
// few roundings of quantities of size ~1 (measured: 2e-12 levels); 1e-6 levels
// leaves six orders of margin and still means no byte can move except where
// c * 255 lies within 1e-6 of an integer. float: at most 1 level, the goldens'
// float budget (a byte moves by at most one level); measured 0.96 on the ground
// sphere, whose r^2 = 1e12 rounds by up to 2^15 in float and so lifts the whole
// ground by up to 0.03 (a smooth, systematic error), 3e-4 on the planes.
// Speckle: 0.05 levels in either build (measured: 1e-12 in double, 0.011 in
// float); one pixel with a wrong hit point stands out by far more.
constexpr double kShadingError = kFloat ? 1.0 : 1e-6;
constexpr double kSpeckle = 0.05;

#define CHECK_SHADING(report)                           \
    do {                                                \
        const ShadingReport check_s = (report);         \
        CHECK(check_s.error <= kShadingError);          \
        CHECK(check_s.speckle <= kSpeckle);             \
    } while (0)

// From outside a closed mesh, a ray that certainly hits must meet a face
// turned toward it (dot(normal, d) < 0) at a t inside [tLo, tHi]: a ray that
// slipped between the front faces would hit a back face, farther. Checked
// through the Group (brute force) and the BVH. Returns the offenders.
template <typename F>
long long frontHitFailures(const Scene& scene, F&& expectRange, const std::string& what) {
    const SceneBvh bvh(*scene.group, 2);
    long long bad = 0, tested = 0;
    for (int j = 0; j < scene.camera.height(); ++j)
        for (int i = 0; i < scene.camera.width(); ++i) {
            const Ray ray = scene.camera.generateRay(Real(i), Real(j));
            LD tLo = 0, tHi = 0;
            if (!expectRange(ray, tLo, tHi)) continue;
            ++tested;
            for (const Object3D* objects : {static_cast<const Object3D*>(scene.group.get()),
                                            static_cast<const Object3D*>(&bvh)}) {
                Hit hit;
                const bool found = objects->intersect(ray, hit);
                if (found && dot(hit.normal, ray.direction) < 0 && hit.t >= tLo && hit.t <= tHi) continue;
                if (bad++ == 0)
                    std::cerr << what << ": pixel (" << i << ", " << j << ") "
                              << (found ? "hit t = " + std::to_string(double(hit.t)) + ", normal " + describe(hit.normal)
                                        : std::string("missed"))
                              << ", expected a front face at t in [" << double(tLo) << ", " << double(tHi) << "]\n";
            }
        }
    if (tested < scene.camera.width() * scene.camera.height() / 10) ++bad;
    return bad;
}

// Renders both ways (brute force and BVH) and checks they agree bit for bit and
// hold no NaN or infinity; returns the brute-force image.
Image renderChecked(const Scene& scene, const std::string& what) {
    const Image group = renderGroup(scene);
    CHECK_EQ(countNonFinite(group, what), 0LL);
    CHECK(sameImage(group, renderBvh(scene)));
    return group;
}

// ---------------------------------------------------------------------------
// BMP files as bytes, read here without the project's decoder.

std::string readBytes(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream out;
    out << in.rdbuf();
    return out.str();
}

unsigned le32(const std::string& b, std::size_t at) {
    return unsigned((unsigned char)b[at]) | unsigned((unsigned char)b[at + 1]) << 8 |
           unsigned((unsigned char)b[at + 2]) << 16 | unsigned((unsigned char)b[at + 3]) << 24;
}

// The course's quantization, written out again: int(c * 255), clamped.
int expectedLevel(Real c) {
    if (!(c > 0)) return 0;
    if (c >= 1) return 255;
    return static_cast<int>(c * 255);
}

// Runs the command line on a scene and returns the BMP's bytes ("" on failure).
std::string renderCli(const std::string& scene, const std::string& args, const std::string& out) {
    if (gRaycast.empty() || gWork.empty()) {
        std::cerr << "this case needs --raycast and --work\n";
        return "";
    }
    std::filesystem::create_directories(gWork);
    const std::string path = gWork + "/" + out;
    const std::string command =
        "\"" + gRaycast + "\" --quiet " + args + " \"" + gScenes + "/" + scene + "\" \"" + path + "\"";
    if (std::system(command.c_str()) != 0) {
        std::cerr << "failed: " << command << '\n';
        return "";
    }
    return readBytes(path);
}

// Compares a 24-bit bottom-up BMP with the float image: header fields, zero
// row padding, and every pixel's bytes equal to expectedLevel. Returns the
// number of discrepancies (the first is reported).
long long bmpMismatches(const std::string& bmp, const Image& image, const std::string& what) {
    const std::size_t row = (3 * std::size_t(image.width) + 3) / 4 * 4;
    if (bmp.size() != 54 + row * image.height) {
        std::cerr << what << ": " << bmp.size() << " bytes, expected " << 54 + row * image.height << '\n';
        return 1;
    }
    long long bad = 0;
    auto header = [&](bool ok, const char* field) {
        if (!ok && bad++ == 0) std::cerr << what << ": wrong BMP header field " << field << '\n';
    };
    header(bmp.compare(0, 2, "BM") == 0, "signature");
    header(le32(bmp, 2) == bmp.size(), "file size");
    header(le32(bmp, 10) == 54, "pixel offset");
    header(le32(bmp, 18) == unsigned(image.width), "width");
    header(le32(bmp, 22) == unsigned(image.height), "height (positive: bottom-up)");
    for (int j = 0; j < image.height; ++j) {
        const std::size_t start = 54 + row * j;
        for (std::size_t p = start + 3 * image.width; p < start + row; ++p)
            if (bmp[p] != 0 && bad++ == 0) std::cerr << what << ": padding byte of row " << j << " not zero\n";
        for (int i = 0; i < image.width; ++i) {
            const Vec3 c = image.at(i, j);
            const int b = (unsigned char)bmp[start + 3 * i], g = (unsigned char)bmp[start + 3 * i + 1],
                      r = (unsigned char)bmp[start + 3 * i + 2];
            if ((r != expectedLevel(c.x) || g != expectedLevel(c.y) || b != expectedLevel(c.z)) && bad++ == 0)
                std::cerr << what << ": pixel (" << i << ", " << j << ") is " << r << " " << g << " " << b
                          << ", colour " << describe(c) << '\n';
        }
    }
    return bad;
}

}  // namespace

// ===========================================================================
// The checkers themselves must fail on what they are meant to catch.

TEST(checkers_detect_faults) {
    Image image(8, 6);
    for (auto& p : image.pixels) p = Vec3(Real(0.5), Real(0.4), 0);  // all hits, flat
    for (int i = 0; i < 8; ++i) image.at(i, 5) = Vec3(0, 0, 1);      // sky in the top row
    CHECK_EQ(countNonFinite(image, "clean"), 0LL);
    CHECK_EQ(countHolesBelowHorizon(image, "clean"), 0LL);
    CHECK_EQ(horizonJump(image), 0);
    Image hole = image;
    hole.at(3, 2) = Vec3(0, 0, 1);
    CHECK_EQ(countHolesBelowHorizon(hole, "expected hole"), 1LL);
    CHECK_EQ(countMisses(hole, "expected miss"), 9LL);
    CHECK_EQ(horizonJump(hole), 1);
    // The shading reference: exact on a real render, and a pixel 2 levels off is seen.
    {
        const Scene scene = load("grazing_plane_roll.txt");
        Image speck = renderGroup(scene);
        const Surface plane{false, {0.1L, 2, 0.05L}, -0.3L, 0};
        auto expect = [&](const Ray& r) { return planeExpect(r, {0.1L, 2, 0.05L}, -0.3L); };
        const ShadingReport clean = shadingReport(scene, speck, plane, expect, "clean render");
        CHECK(clean.error < 0.5);
        CHECK(clean.speckle < 0.5);
        speck.at(40, 10).x += Real(2.0 / 255);
        const ShadingReport bad = shadingReport(scene, speck, plane, expect, "expected speckle");
        CHECK(bad.error > 1.9);
        CHECK(bad.speckle > 1.4);
    }
    Image nan = image;
    nan.at(1, 1).y = std::numeric_limits<Real>::quiet_NaN();
    nan.at(2, 1).x = std::numeric_limits<Real>::infinity();
    CHECK_EQ(countNonFinite(nan, "expected NaN and infinity"), 2LL);
    // The long-double predictions on hand-made rays.
    const Ray ahead{{0, 0, 5}, {0, 0, -1}}, aside{{0, 0, 5}, {0.6, 0, -0.8}}, back{{0, 0, 5}, {0, 0, 1}};
    CHECK(sphereExpect(ahead, {0, 0, 0}, 1) == Expect::Hit);
    CHECK(sphereExpect(aside, {0, 0, 0}, 1) == Expect::Miss);
    CHECK(sphereExpect(back, {0, 0, 0}, 1) == Expect::Miss);
    CHECK(sphereExpect(Ray{{0, 0, 1}, {1, 0, 0}}, {0, 0, 0}, 1) == Expect::Either);  // tangent
    CHECK(planeExpect(ahead, {0, 0, 1}, 0) == Expect::Hit);
    CHECK(planeExpect(back, {0, 0, 1}, 0) == Expect::Miss);
    CHECK(planeExpect(Ray{{0, 0, 5}, {1, 0, 0}}, {0, 0, 1}, 0) == Expect::Either);
    CHECK(boxExpect(ahead, -1, 1) == Expect::Hit);
    CHECK(boxExpect(aside, -1, 1) == Expect::Miss);
    CHECK(boxExpect(Ray{{1, 1, 5}, {0, 0, -1}}, -1, 1) == Expect::Either);  // along an edge
    // A BMP with one wrong byte.
    Image tiny(2, 1);
    tiny.at(0, 0) = Vec3(Real(0.5), 2, 0);
    tiny.at(1, 0) = Vec3(0, 0, 1);
    const std::string good(std::string_view(encodeBmp(quantize(tiny))));
    CHECK_EQ(bmpMismatches(good, tiny, "good bmp"), 0LL);
    std::string bad = good;
    bad[54 + 2] = char(128);  // red of pixel 0: 127 expected
    CHECK_EQ(bmpMismatches(bad, tiny, "expected wrong byte"), 1LL);
    bad = good;
    bad[54 + 6] = 1;  // the row's padding
    CHECK_EQ(bmpMismatches(bad, tiny, "expected padding"), 1LL);
    CHECK_EQ(bmpMismatches(good.substr(0, good.size() - 1), tiny, "expected short file"), 1LL);
}

// ===========================================================================
// Horizons: a sphere of radius 1e6 as the ground, and planes at grazing angles.

TEST(ground_sphere_horizon) {
    Scene scene = load("ground_sphere.txt");
    const Image image = renderChecked(scene, "ground_sphere");
    const VL centre{0, -1e6L, 0};
    CHECK_MASK(compareMask(scene, image, [&](const Ray& r) { return sphereExpect(r, centre, 1e6L); }, "ground_sphere"),
               image.width * image.height * 9 / 10);
    CHECK_EQ(countHolesBelowHorizon(image, "ground_sphere"), 0LL);
    // The horizon is a circle of dip 0.08 degrees: across the image it is
    // straight to well under a row, so neighbouring columns differ by at most 1.
    CHECK(horizonJump(image) <= 1);
    CHECK_SHADING(shadingReport(scene, image, Surface{true, centre, 1e6L, 0},
                                [&](const Ray& r) { return sphereExpect(r, centre, 1e6L); }, "ground_sphere"));
    // From below: the camera inside the sphere, 1 under its surface.
    setCamera(scene, {0, -1, 0}, {0.2, 0.1, -1}, {0, 1, 0}, 120, 96, 64);
    const Image below = renderChecked(scene, "ground_sphere from inside");
    CHECK_EQ(countMisses(below, "ground_sphere from inside"), 0LL);
}

TEST(grazing_plane_horizon) {
    const Scene scene = load("grazing_plane.txt");
    const Image image = renderChecked(scene, "grazing_plane");
    CHECK_MASK(compareMask(scene, image, [&](const Ray& r) { return planeExpect(r, {0, 1, 0}, 0); }, "grazing_plane"),
               image.width * image.height * 9 / 10);
    CHECK_EQ(countHolesBelowHorizon(image, "grazing_plane"), 0LL);
    // No roll: whether a ray goes down does not depend on its column, so every
    // column has the same rows hit; and with one directional light and no
    // specular term every hit pixel has exactly the same colour.
    CHECK_EQ(horizonJump(image), 0);
    long long hits = 0, odd = 0;
    Vec3 first;
    for (int j = 0; j < image.height; ++j)
        for (int i = 0; i < image.width; ++i) {
            const Vec3 c = image.at(i, j);
            if (!isHit(c)) continue;
            if (hits++ == 0) first = c;
            if (!(c == first) && odd++ == 0)
                std::cerr << "grazing_plane: pixel (" << i << ", " << j << ") " << describe(c) << " vs "
                          << describe(first) << '\n';
        }
    CHECK_EQ(odd, 0LL);
    CHECK(hits > image.width * image.height / 2);
}

TEST(grazing_plane_rolled) {
    const Scene scene = load("grazing_plane_roll.txt");
    const Image image = renderChecked(scene, "grazing_plane_roll");
    CHECK_MASK(compareMask(scene, image, [&](const Ray& r) { return planeExpect(r, {0.1L, 2, 0.05L}, -0.3L); },
                           "grazing_plane_roll"),
               image.width * image.height * 9 / 10);
    CHECK_SHADING(shadingReport(scene, image, Surface{false, {0.1L, 2, 0.05L}, -0.3L, 0},
                                [&](const Ray& r) { return planeExpect(r, {0.1L, 2, 0.05L}, -0.3L); },
                                "grazing_plane_roll"));
}

TEST(grazing_plane_from_1e_9) {
    const Scene scene = load("grazing_plane_low.txt");
    const Image image = renderChecked(scene, "grazing_plane_low");
    CHECK_MASK(compareMask(scene, image, [&](const Ray& r) { return planeExpect(r, {0, 1, 0}, 0); },
                           "grazing_plane_low"),
               image.width * (image.height - 1));
    CHECK_EQ(countHolesBelowHorizon(image, "grazing_plane_low"), 0LL);
    CHECK_SHADING(shadingReport(scene, image, Surface{false, {0, 1, 0}, 0, 0},
                                [&](const Ray& r) { return planeExpect(r, {0, 1, 0}, 0); }, "grazing_plane_low"));
    CHECK_EQ(horizonJump(image), 0);
    // Rows below the centre go down (hit), the centre row is exactly parallel
    // (py = 0: no hit), rows above go up.
    for (int i = 0; i < image.width; i += 17) {
        CHECK(isHit(image.at(i, image.height / 2 - 1)));
        CHECK(!isHit(image.at(i, image.height / 2)));
    }
}

// ===========================================================================
// Closed meshes: no ray slips between the triangles.

TEST(cube_from_outside) {
    for (const char* name : {"cube_outside_front.txt", "cube_outside_oblique.txt"}) {
        const Scene scene = load(name);
        const Image image = renderChecked(scene, name);
        CHECK_MASK(compareMask(scene, image, [&](const Ray& r) { return boxExpect(r, -1, 1); }, name),
                   image.width * image.height * 9 / 10);
    }
    for (const char* name : {"cube_outside_front.txt", "cube_outside_oblique.txt"}) {
        const Scene scene = load(name);
        CHECK_EQ(frontHitFailures(scene,
                                  [](const Ray& r, LD& lo, LD& hi) {
                                      LD entry = 0;
                                      if (boxExpect(r, -1, 1, &entry) != Expect::Hit) return false;
                                      const LD band = 64 * kU * (lengthL(toL(r.origin)) + 2);
                                      lo = entry - band, hi = entry + band;
                                      return true;
                                  },
                                  name),
                 0LL);
    }
    // Straight on, the rays of |i - 60| = |j - 60| lie exactly in the planes
    // x = +-y through the front face's diagonals, and pixel (60, 60) looks at its
    // centre vertex: all of them must hit.
    const Scene front = load("cube_outside_front.txt");
    const Image image = renderGroup(front);
    long long onEdges = 0, leaks = 0;
    for (int j = 0; j < image.height; ++j)
        for (int i = 0; i < image.width; ++i) {
            const Ray r = front.camera.generateRay(Real(i), Real(j));
            if (std::abs(i - 60) != std::abs(j - 60) || boxExpect(r, -1, 1) != Expect::Hit) continue;
            ++onEdges;
            if (!isHit(image.at(i, j))) ++leaks;
        }
    CHECK_EQ(leaks, 0LL);
    CHECK(onEdges >= 100);
}

TEST(cube_from_inside) {
    Scene scene = load("cube_inside.txt");
    const Vec3 cameras[][2] = {
        {{0.3, -0.5, 0.7}, {0.4, 0.2, -1}},  // the file's
        {{0, 0, 0}, {1, 0, 0}},              // the centre, rays through the +x face's diagonals
        {{0, 0, 0}, {1, 1, 1}},              // the centre, toward a corner
        {{0.99, 0.99, 0.99}, {-1, -1, -1}},  // near a corner, looking back
        {{0, 0, 0.999}, {0, 0, 1}},          // just under the fan's centre vertex
        {{0.5, 0.5, 0}, {0, 0, -1}},         // looking along the edge direction
    };
    for (const auto& c : cameras) {
        const Vec3 up = std::abs(c[1].y) > 0.9 * length(c[1]) ? Vec3(1, 0, 0) : Vec3(0, 1, 0);
        setCamera(scene, c[0], c[1], up, 120, 64, 64);
        const Image image = renderChecked(scene, "cube_inside from " + describe(c[0]));
        CHECK_EQ(countMisses(image, "cube_inside from " + describe(c[0])), 0LL);
    }
}

TEST(icosphere_from_outside) {
    const Scene scene = load("icosphere_outside.txt");
    const Image image = renderChecked(scene, "icosphere_outside");
    // Certainly hit inside the inscribed sphere (inradius 0.995471, computed by
    // gen_scenes.py), certainly missed outside the unit sphere its vertices lie on.
    CHECK_MASK(compareMask(scene, image, [&](const Ray& r) { return sphereExpect(r, {0, 0, 0}, 1, 0.99547L); },
                           "icosphere_outside"),
               image.width * image.height * 8 / 10);
    // Entering between the circumscribed and the inscribed sphere, at a front face.
    CHECK_EQ(frontHitFailures(scene,
                              [](const Ray& r, LD& lo, LD& hi) {
                                  if (sphereExpect(r, {0, 0, 0}, 1, 0.99547L) != Expect::Hit) return false;
                                  const VL d = toL(r.direction), f = toL(r.origin);
                                  const LD a = dotL(d, d), b = dotL(f, d), c2 = dotL(f, f);
                                  const LD band = 64 * kU * (std::sqrt(c2) + 1);
                                  lo = (-b - std::sqrt(b * b - a * (c2 - 1))) / a - band;
                                  hi = (-b - std::sqrt(b * b - a * (c2 - 0.99547L * 0.99547L))) / a + band;
                                  return true;
                              },
                              "icosphere_outside"),
             0LL);
}

TEST(icosphere_from_inside) {
    Scene scene = load("icosphere_inside.txt");
    const Vec3 cameras[][2] = {
        {{0.2, -0.3, 0.1}, {0.3, 0.1, -1}},  // the file's
        {{0, 0, 0}, {0, 0, -1}},
        {{0, 0, 0}, {0.3, 0.8, 0.1}},
        {{0, 0, 0.99}, {0, 0, 1}},  // 0.0055 under a face, looking out through it
        {{0.6, -0.5, 0.4}, {-1, 0.3, -0.2}},
    };
    for (const auto& c : cameras) {
        setCamera(scene, c[0], c[1], {0, 1, 0}, 130, 48, 48);
        const Image image = renderChecked(scene, "icosphere_inside from " + describe(c[0]));
        CHECK_EQ(countMisses(image, "icosphere_inside from " + describe(c[0])), 0LL);
    }
}

TEST(grid_on_pixel_rays) {
    for (const char* name : {"grid_flat.txt", "grid_bumpy.txt"}) {
        const Scene scene = load(name);
        const Image image = renderChecked(scene, name);
        CHECK_EQ(countMisses(image, name), 0LL);
        // A hit through an edge or vertex still shades: every pixel lit.
        long long dark = 0;
        for (const Vec3& c : image.pixels) dark += !(c.x > 0);
        CHECK_EQ(dark, 0LL);
    }
}

// ===========================================================================
// Camera extremes.

TEST(fov_179) {
    const Scene scene = load("fov_179.txt");
    const Image image = renderChecked(scene, "fov_179");
    CHECK_EQ(countMisses(image, "fov_179"), 0LL);
    const int w = image.width, h = image.height;
    // Mirror symmetry, bit for bit: pixel i mirrors pixel w - i (px negates
    // exactly), j mirrors h - j; walls, floor and ceiling are symmetric.
    long long asymmetric = 0;
    for (int j = 1; j < h; ++j)
        for (int i = 1; i < w; ++i)
            if (!(image.at(i, j) == image.at(w - i, j)) || !(image.at(i, j) == image.at(i, h - j))) ++asymmetric;
    CHECK_EQ(asymmetric, 0LL);
    // Orientation: side walls (red) left and right, floor and ceiling (green)
    // below and above; only the central ray (0, 0, -1) reaches the back wall, at
    // t = 5 with N.L = 1: (0.9 * 0.9, 0.9 * 0.8, 0).
    auto kind = [&](int i, int j) {
        const Vec3 c = image.at(i, j);
        const Real ratio = c.x / c.y;
        return ratio > 3 ? 'w' : ratio < Real(0.6) ? 'f' : ratio > Real(0.9) && ratio < Real(1.5) ? 'b' : '?';
    };
    CHECK_EQ(kind(0, h / 2), 'w');
    CHECK_EQ(kind(w - 1, h / 2), 'w');
    CHECK_EQ(kind(w / 2, 0), 'f');
    CHECK_EQ(kind(w / 2, h - 1), 'f');
    long long back = 0;
    for (int j = 0; j < h; ++j)
        for (int i = 0; i < w; ++i) back += kind(i, j) == 'b';
    CHECK_EQ(back, 1LL);
    CHECK_NEAR(image.at(w / 2, h / 2).x, 0.81, 8 * kU);
    CHECK_NEAR(image.at(w / 2, h / 2).y, 0.72, 8 * kU);
}

TEST(fov_0_01) {
    const Scene scene = load("fov_0_01.txt");
    const Image image = renderChecked(scene, "fov_0_01");
    CHECK_MASK(compareMask(scene, image,
                           [&](const Ray& r) {
                               return either(sphereExpect(r, {0, 0, -10000}, 0.5L),
                                             sphereExpect(r, {0.6L, 0.45L, -10000}, 0.1L));
                           },
                           "fov_0_01"),
               image.width * image.height * 9 / 10);
    // The small green sphere is up and to the right.
    long long green = 0, misplaced = 0;
    for (int j = 0; j < image.height; ++j)
        for (int i = 0; i < image.width; ++i) {
            const Vec3 c = image.at(i, j);
            if (isHit(c) && c.y > c.x) {
                ++green;
                if (i <= image.width / 2 || j <= image.height / 2) ++misplaced;
            }
        }
    CHECK(green > 10);
    CHECK_EQ(misplaced, 0LL);
}

// Double only (tests/stability/CMakeLists.txt): in float the hit points, 1e4
// away, carry an absolute error of ~1e-3, 0.2% of the radius, so the normals
// jitter from pixel to pixel: measured shading error 0.16 levels, speckle 0.27.
TEST(fov_0_01_shading) {
    const Scene scene = load("fov_0_01.txt");
    const Image image = renderGroup(scene);
    CHECK_SHADING(shadingReport(scene, image, Surface{true, {0, 0, -10000}, 0.5L, 0},
                                [&](const Ray& r) {
                                    return sphereExpect(r, {0.6L, 0.45L, -10000}, 0.1L) == Expect::Miss
                                               ? sphereExpect(r, {0, 0, -10000}, 0.5L)
                                               : Expect::Either;
                                },
                                "fov_0_01"));
}

TEST(up_nearly_parallel) {
    const Scene scene = load("up_nearly_parallel.txt");
    const Image image = renderChecked(scene, "up_nearly_parallel");
    CHECK_MASK(compareMask(scene, image, [&](const Ray& r) { return sphereExpect(r, {0.5L, 0.3L, 0}, 1); },
                           "up_nearly_parallel"),
               image.width * image.height * 9 / 10);
    CHECK_SHADING(shadingReport(scene, image, Surface{true, {0.5L, 0.3L, 0}, 1, 0},
                                [&](const Ray& r) { return sphereExpect(r, {0.5L, 0.3L, 0}, 1); },
                                "up_nearly_parallel"));
}

TEST(non_square_orientation) {
    for (const char* name : {"nonsquare_300x100.txt", "nonsquare_100x300.txt"}) {
        const Scene scene = load(name);
        const Image image = renderChecked(scene, name);
        const int w = image.width, h = image.height;
        // Red (1, 0, 0) up-right, green down-left, yellow centred and round.
        long long red = 0, green = 0, misplaced = 0;
        int x0 = w, x1 = -1, y0 = h, y1 = -1;
        for (int j = 0; j < h; ++j)
            for (int i = 0; i < w; ++i) {
                const Vec3 c = image.at(i, j);
                if (!isHit(c)) continue;
                if (c.x > 0 && c.y > 0) {
                    x0 = std::min(x0, i), x1 = std::max(x1, i), y0 = std::min(y0, j), y1 = std::max(y1, j);
                } else if (c.x > 0) {
                    ++red;
                    misplaced += !(i > w / 2 && j > h / 2);
                } else if (c.y > 0) {
                    ++green;
                    misplaced += !(i < w / 2 && j < h / 2);
                }
            }
        CHECK(red > 20);
        CHECK(green > 20);
        CHECK_EQ(misplaced, 0LL);
        // Square pixels: the sphere on the axis is as wide as it is high, centred.
        CHECK(std::abs((x1 - x0) - (y1 - y0)) <= 1);
        CHECK(std::abs((x0 + x1) - w) <= 1);
        CHECK(std::abs((y0 + y1) - h) <= 1);
        CHECK(x1 - x0 > 20);
        // The command line's file: the same orientation (rows bottom-up).
        const std::string out = std::string(name) + ".bmp";
        CHECK_EQ(bmpMismatches(renderCli(name, "--threads 2", out), image, name), 0LL);
    }
}

TEST(camera_inside_sphere) {
    Scene scene = load("camera_inside_sphere.txt");
    const Vec3 cameras[][2] = {
        {{0.3, -0.2, 0.5}, {0.2, 0.1, -1}},  // the file's
        {{0, 0, 0}, {0, 0, -1}},             // the centre
        {{0, 0, Real(1 - 1e-6)}, {0, 0, 1}}, // 1e-6 under the surface, looking out
        {{0, 0, Real(1 - 1e-6)}, {0, 0, -1}},// and in
        {{0, Real(-0.999), 0}, {1, 0, 0}},   // near the bottom, looking along the tangent
    };
    for (const auto& c : cameras) {
        setCamera(scene, c[0], c[1], {0, 1, 0}, 150, 64, 64);
        const Image image = renderChecked(scene, "camera_inside_sphere at " + describe(c[0]));
        CHECK_EQ(countMisses(image, "camera_inside_sphere at " + describe(c[0])), 0LL);
    }
    const Scene ellipsoid = load("camera_inside_ellipsoid.txt");
    CHECK_EQ(countMisses(renderChecked(ellipsoid, "camera_inside_ellipsoid"), "camera_inside_ellipsoid"), 0LL);
}

// ===========================================================================
// Shading extremes.

TEST(shininess_0) {
    const Scene scene = load("shininess_0.txt");
    const Image image = renderChecked(scene, "shininess_0");
    // max(0, R.V)^0 = 1 everywhere, lit or not: ks * (light 1 + light 2).
    const Vec3 expected(Real(0.8) * Real(0.3) + Real(0.8) * Real(0.25), Real(0.6) * Real(0.2) + Real(0.6) * Real(0.1), 0);
    long long hits = 0, wrong = 0;
    for (const Vec3& c : image.pixels) {
        if (!isHit(c)) continue;
        ++hits;
        if (std::abs(c.x - expected.x) > 4 * kU || std::abs(c.y - expected.y) > 4 * kU || c.z != 0) ++wrong;
    }
    CHECK_EQ(wrong, 0LL);
    CHECK(hits > image.width * image.height / 2);
}

TEST(shininess_1e4) {
    const Scene scene = load("shininess_1e4.txt");
    const Image image = renderChecked(scene, "shininess_1e4");
    const int cx = image.width / 2, cy = image.height / 2;
    // The central ray meets the pole: N = L = V = R, so kd + ks.
    CHECK_NEAR(image.at(cx, cy).x, 0.9, 8 * kU);
    CHECK_NEAR(image.at(cx, cy).y, 0.85, 8 * kU);
    long long outOfRange = 0, rising = 0;
    for (const Vec3& c : image.pixels)
        if (isHit(c) && !(c.x >= 0 && c.x <= Real(0.9) + 8 * kU && c.y >= 0 && c.y <= Real(0.85) + 8 * kU))
            ++outOfRange;
    // The highlight and the diffuse term fall off monotonically from the pole.
    for (int s = 1; s < image.width / 2; ++s) {
        const Vec3 pairs[][2] = {{image.at(cx + s, cy), image.at(cx + s - 1, cy)},
                                 {image.at(cx - s, cy), image.at(cx - s + 1, cy)},
                                 {image.at(cx, cy + s), image.at(cx, cy + s - 1)},
                                 {image.at(cx, cy - s), image.at(cx, cy - s + 1)}};
        for (const auto& p : pairs)
            if (isHit(p[0]) && isHit(p[1]) && p[0].x > p[1].x) ++rising;
    }
    CHECK_EQ(outOfRange, 0LL);
    CHECK_EQ(rising, 0LL);
    // The lobe is narrow: 3 pixels off the pole the specular term is gone
    // (the red channel is below kd + 0.1 ks).
    CHECK(image.at(cx + 3, cy).x < Real(0.2 + 0.07));
}

TEST(colours_above_one) {
    const Scene scene = load("colours_above_one.txt");
    const Image image = renderChecked(scene, "colours_above_one");
    Real brightest = 0;
    long long over = 0;
    for (const Vec3& c : image.pixels) {
        brightest = std::max(brightest, c.x);
        over += c.x > 1;
    }
    CHECK(brightest > Real(1e11));  // unclamped in the float image
    CHECK(over > 100);
    // Quantized as the course says, in the library and in the file.
    const RgbImage bytes = renderBytes(scene, *scene.group, RenderOptions{});
    long long wrong = 0;
    for (int j = 0; j < image.height; ++j)
        for (int i = 0; i < image.width; ++i)
            for (int k = 0; k < 3; ++k) wrong += bytes.at(i, j)[k] != expectedLevel(image.at(i, j)[k]);
    CHECK_EQ(wrong, 0LL);
    CHECK_EQ(bmpMismatches(renderCli("colours_above_one.txt", "--threads 2", "colours_above_one.bmp"), image,
                           "colours_above_one"),
             0LL);
    // The quantizer on its own: clamped, never wrapped, NaN to 0.
    CHECK_EQ(int(quantize(Real(1))), 255);
    CHECK_EQ(int(quantize(Real(0.999999))), 254);
    CHECK_EQ(int(quantize(std::numeric_limits<Real>::max())), 255);
    CHECK_EQ(int(quantize(std::numeric_limits<Real>::infinity())), 255);
    CHECK_EQ(int(quantize(-std::numeric_limits<Real>::infinity())), 0);
    CHECK_EQ(int(quantize(std::numeric_limits<Real>::quiet_NaN())), 0);
    CHECK_EQ(int(quantize(Real(-0.0))), 0);
    CHECK_EQ(int(quantize(std::numeric_limits<Real>::denorm_min())), 0);
}

TEST(zero_and_black_lights) {
    for (const char* name : {"zero_light.txt", "black_light.txt"}) {
        const Scene scene = load(name);
        const Image image = renderChecked(scene, name);
        long long hits = 0, wrong = 0;
        for (const Vec3& c : image.pixels) {
            if (isHit(c)) {
                ++hits;
                wrong += !(c == Vec3(0, 0, 0));
            } else {
                wrong += !(c == Vec3(0, 0, 1));
            }
        }
        CHECK_EQ(wrong, 0LL);
        CHECK(hits > image.width * image.height / 4);
    }
}

TEST(light_on_surface) {
    const Scene scene = load("light_on_surface.txt");
    const Image image = renderChecked(scene, "light_on_surface");
    // The central ray hits (0, 0, 1), where the first light is: that light adds
    // nothing there, the one at the eye adds kd + ks (N = L = V): 0.3 * (0.7 + 0.5).
    const Vec3 c = image.at(image.width / 2, image.height / 2);
    CHECK_NEAR(c.x, 0.3 * 1.2, 8 * kU);
    CHECK_NEAR(c.y, 0.2 * 1.1, 8 * kU);
}

// ===========================================================================
// Image sizes.

TEST(image_1x1) {
    const Scene scene = load("image_1x1.txt");
    const Image image = renderChecked(scene, "image_1x1");
    CHECK_EQ(image.width, 1);
    CHECK_EQ(image.height, 1);
    // The ray through image-plane point (0, 0) hits the sphere at (-1.34, -1.34, 0):
    // colour (0.8, 0.5, 0) N.L with L = (0, 0, 1), computed here in long double.
    const Ray ray = scene.camera.generateRay(0, 0);
    CHECK(sphereExpect(ray, {-1.34L, -1.34L, 0}, 0.5L) == Expect::Hit);
    const VL o = toL(ray.origin), d = toL(ray.direction), c{-1.34L, -1.34L, 0};
    const VL f = o - c;
    const LD a = dotL(d, d), b = dotL(f, d), disc = b * b - a * (dotL(f, f) - 0.25L);
    const LD t = (-b - std::sqrt(disc)) / a;
    const LD nz = (o.z + t * d.z - c.z) / 0.5L;
    CHECK_NEAR(image.at(0, 0).x, double(0.8L * nz), 64 * kU);
    CHECK_NEAR(image.at(0, 0).y, double(0.5L * nz), 64 * kU);
    CHECK_EQ(bmpMismatches(renderCli("image_1x1.txt", "--threads 3", "image_1x1.bmp"), image, "image_1x1"), 0LL);
}

TEST(image_4097x3) {
    const Scene scene = load("image_4097x3.txt");
    const Image image = renderChecked(scene, "image_4097x3");
    CHECK_EQ(image.width, 4097);
    CHECK_EQ(image.height, 3);
    CHECK_EQ(countMisses(image, "image_4097x3"), 0LL);
    CHECK(sameImage(image, renderGroup(scene, 1)));
    CHECK(sameImage(image, renderGroup(scene, 7)));
    // The green sphere (kd 0.2 0.9) lies right of the centre, on rows 1 and 2.
    long long green = 0, misplaced = 0;
    for (int j = 0; j < 3; ++j)
        for (int i = 0; i < 4097; ++i)
            if (image.at(i, j).y > image.at(i, j).x) {
                ++green;
                misplaced += i <= 2048 || j == 0;
            }
    CHECK(green >= 2);
    CHECK_EQ(misplaced, 0LL);
    // Rows of 12291 bytes padded to 12292: 54 + 3 * 12292 = 36930 bytes.
    const std::string bmp = renderCli("image_4097x3.txt", "--threads 7", "image_4097x3.bmp");
    CHECK_EQ(bmp.size(), std::size_t(36930));
    CHECK_EQ(bmpMismatches(bmp, image, "image_4097x3"), 0LL);
}

// ===========================================================================
// Ties.

TEST(coplanar_and_identical) {
    const Scene scene = load("coplanar.txt");
    const Image image = renderGroup(scene, 1);
    CHECK_EQ(countNonFinite(image, "coplanar"), 0LL);
    // The same bits on 1 and 7 threads, brute force and BVH, and on a second run.
    CHECK(sameImage(image, renderGroup(scene, 7)));
    CHECK(sameImage(image, renderBvh(scene, 1)));
    CHECK(sameImage(image, renderBvh(scene, 7)));
    CHECK(sameImage(image, renderGroup(scene, 1)));
    // Every pixel shows exactly one material's flat colour (or the background);
    // exact ties go to the first in the file: 6, 8, 10 are seen, 7, 9, 11 never.
    std::vector<long long> seen(scene.materials.size() + 1, 0);
    for (const Vec3& c : image.pixels) {
        std::size_t m = 0;
        while (m < scene.materials.size() && !(scene.materials[m].specularColor == c)) ++m;
        if (m == scene.materials.size() && !(c == scene.background)) {
            if (seen.back()++ == 0) std::cerr << "coplanar: colour " << describe(c) << " of no material\n";
        } else if (m < scene.materials.size()) {
            ++seen[m];
        }
    }
    CHECK_EQ(seen.back(), 0LL);
    for (int m : {6, 8, 10}) CHECK(seen[m] > 50);
    for (int m : {7, 9, 11}) CHECK_EQ(seen[m], 0LL);
    int soupColours = 0;
    for (int m = 0; m < 6; ++m) soupColours += seen[m] > 0;
    CHECK(soupColours >= 5);
}

// ===========================================================================
// Several samples per pixel: the mean of equal samples is that sample, to the
// byte. The course quantizes by truncation, so a mean one ulp below c moves the
// pixel down a level wherever c * 255 rounds to an integer: 0.2 * 255 = 51 and
// 0.6 * 255 = 153 do, and a flat background would change level with --spp.

TEST(spp_mean_of_equal_samples) {
    const Scene scene = load("spp_background.txt");
    for (int spp : {1, 2, 4, 5, 16, 64, 256}) {
        RenderOptions options;
        options.threads = 2;
        options.samplesPerPixel = spp;
        const Image image = render(scene, *scene.group, options);
        long long off = 0;
        const Vec3& bg = scene.background;
        for (const Vec3& c : image.pixels)
            if ((expectedLevel(c.x) != expectedLevel(bg.x) || expectedLevel(c.y) != expectedLevel(bg.y) ||
                 expectedLevel(c.z) != expectedLevel(bg.z)) &&
                off++ == 0)
                std::cerr << "spp " << spp << ": mean " << describe(c) << " != background "
                          << describe(scene.background) << " (levels " << expectedLevel(c.x) << " "
                          << expectedLevel(c.y) << " " << expectedLevel(c.z) << " vs "
                          << expectedLevel(scene.background.x) << " " << expectedLevel(scene.background.y) << " "
                          << expectedLevel(scene.background.z) << ")\n";
        CHECK_EQ(off, 0LL);
    }
}

// ===========================================================================
// No NaN or infinity, in any scene of the suite, through either path.

// base.txt scaled by 1e+-30 and beyond, and the far_scale scenes: beyond
// float's range (registered in the double build only), so they get a case of
// their own.
bool isExtremeScale(const std::string& name) {
    if (name.rfind("far_scale_1e", 0) == 0) return true;  // far_scale_1e-200, 1e200, 1e300 (not far_scale_1)
    const auto at = name.find("_1e");
    if (name.rfind("scale_", 0) != 0 || at == std::string::npos) return false;
    return std::abs(std::atoi(name.c_str() + at + 3)) >= 30;  // scale_1e-4 and scale_xform_1e4 are not
}

void checkFinite(const std::vector<std::string>& names) {
    for (const std::string& name : names) {
        const Scene scene = load(name);
        // Brute force; most cases also check that the BVH gives the same bits.
        CHECK_EQ(countNonFinite(renderGroup(scene), name), 0LL);
    }
}

std::vector<std::string> sceneNames(bool extreme) {
    std::vector<std::string> names;
    for (const auto& entry : std::filesystem::directory_iterator(gScenes)) {
        const std::string name = entry.path().filename().string();
        if (entry.path().extension() == ".txt" && isExtremeScale(name) == extreme) names.push_back(name);
    }
    std::sort(names.begin(), names.end());
    return names;
}

TEST(no_nonfinite_anywhere) {
    const std::vector<std::string> names = sceneNames(false);
    CHECK(names.size() >= 35);
    checkFinite(names);
}

TEST(no_nonfinite_extreme_scales) {
    const std::vector<std::string> names = sceneNames(true);
    CHECK_EQ(names.size(), std::size_t(19));
    checkFinite(names);
}

// ===========================================================================

int main(int argc, char** argv) {
    std::vector<std::string> wanted;
    bool list = false;
    for (int k = 1; k < argc; ++k) {
        const std::string a = argv[k];
        if ((a == "--scenes" || a == "--raycast" || a == "--work") && k + 1 < argc) {
            (a == "--scenes" ? gScenes : a == "--raycast" ? gRaycast : gWork) = argv[++k];
        } else if (a == "--list") {
            list = true;
        } else if (!a.empty() && a[0] == '-') {
            std::cerr << "unknown option " << a << '\n';
            return 2;
        } else {
            wanted.push_back(a);
        }
    }
    if (list) {
        for (const auto& c : check::cases()) std::cout << c.name << '\n';
        return 0;
    }
    if (gScenes.empty()) {
        std::cerr << "usage: stability_test --scenes DIR [--raycast EXE --work DIR] [--list] [CASE...]\n";
        return 2;
    }
    std::set<std::string> known;
    for (const auto& c : check::cases()) known.insert(c.name);
    for (const auto& w : wanted)
        if (!known.count(w)) {
            std::cerr << "no case named " << w << '\n';
            return 2;
        }
    std::cout << "Real is " << (kFloat ? "float" : "double") << '\n';
    int run = 0;
    for (const auto& c : check::cases()) {
        if (!wanted.empty() && std::find(wanted.begin(), wanted.end(), c.name) == wanted.end()) continue;
        const int before = check::failures();
        try {
            c.body();
        } catch (const std::exception& e) {
            check::fail(__FILE__, __LINE__, std::string(c.name) + " threw: " + e.what());
        }
        ++run;
        std::cout << (check::failures() == before ? "ok   " : "FAIL ") << c.name << '\n';
    }
    std::cout << run << " cases, " << check::failures() << " failed checks\n";
    return check::failures() == 0 && run > 0 ? 0 : 1;
}
