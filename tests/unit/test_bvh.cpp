// Property tests of the acceleration structures: for many rays, SceneBvh (the
// four-wide BVH over instances and meshes), alone and in packets, must report exactly the hit of
// Group::intersect, the brute-force reference: the same found/not-found, the
// same t and normal bit for bit, the same material (among equal t the first
// object in file order, and within a mesh the lowest face index, wins).
// Every random choice comes from a fixed-seed std::mt19937_64.
//
// A mismatch is reported with the ray in full precision (%.17g), so that it can
// be replayed as a one-line reproducer.
#include <algorithm>
#include <array>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <type_traits>
#include <vector>

#include "check.h"
#include "raycast/accel/bvh.h"
#include "raycast/core/error.h"
#include "raycast/scene/camera.h"
#include "raycast/scene/group.h"
#include "raycast/core/mat4.h"
#include "raycast/scene/mesh.h"
#include "raycast/scene/plane.h"
#include "raycast/accel/scene_bvh.h"
#include "raycast/io/scene_parser.h"
#include "raycast/scene/sphere.h"
#include "raycast/scene/transform.h"
#include "raycast/scene/triangle.h"

using namespace raycast;

namespace {

// Debug builds run under ASan/UBSan in CI: fewer rays and triangles there.
#ifdef NDEBUG
constexpr int kDivisor = 1;
#else
constexpr int kDivisor = 8;
#endif
int scaled(int n) { return std::max(1, n / kDivisor); }

using Rng = std::mt19937_64;
using Objects = std::vector<std::unique_ptr<Object3D>>;

Real uniform(Rng& rng, double lo, double hi) {
    return static_cast<Real>(std::uniform_real_distribution<double>(lo, hi)(rng));
}
int pick(Rng& rng, int n) { return std::uniform_int_distribution<int>(0, n - 1)(rng); }
Vec3 uniformVec(Rng& rng, double lo, double hi) { return {uniform(rng, lo, hi), uniform(rng, lo, hi), uniform(rng, lo, hi)}; }
Vec3 randomUnit(Rng& rng) {
    std::normal_distribution<double> n;
    for (;;) {
        const Vec3 v{static_cast<Real>(n(rng)), static_cast<Real>(n(rng)), static_cast<Real>(n(rng))};
        if (length(v) > Real(1e-3)) return normalize(v);
    }
}

std::string str(const Vec3& v) {
    char buf[128];
    std::snprintf(buf, sizeof buf, "(%.17g, %.17g, %.17g)", double(v.x), double(v.y), double(v.z));
    return buf;
}
std::string str(const Hit& h) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "t=%.17g n=", double(h.t));
    return std::string(buf) + str(h.normal) + " material=" + std::to_string(h.material);
}

// The last kPacketSize rays of a test: every compare() also casts them as a
// packet (ray_packet.h), whose lanes then hold unrelated rays (mixed signs,
// zero components, far and near ones side by side), and each lane must get
// exactly the hit the same object gives that ray alone.
struct PacketRing {
    RayPacket packet;
    LaneMask filled = 0;
    int next = 0;
    // The packet cast before, for pairs (Object3D::intersectPacket).
    RayPacket previous;
    LaneMask previousLanes = 0;
};

// Tallies the rays one test casts; prints the first few mismatches in full.
struct Tally {
    const char* name;
    long rays = 0, hits = 0, mismatches = 0, missingHits = 0, packetLanes = 0;
    PacketRing ring;
    std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();

    explicit Tally(const char* n) : name(n) {}
    ~Tally() {
        const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        std::printf("      %s: %ld rays, %ld hits, %ld mismatches, %ld required hits missing, %ld packet lanes "
                    "(%.2f s)\n",
                    name, rays, hits, mismatches, missingHits, packetLanes, seconds);
    }
};

constexpr long kPrintLimit = 6;

// Bit for bit: stricter than == on -0 and +0, and a NaN equals the same NaN.
bool sameBits(Real a, Real b) { return std::memcmp(&a, &b, sizeof a) == 0; }
bool sameHit(const Hit& a, const Hit& b) {
    return sameBits(a.t, b.t) && sameBits(a.normal.x, b.normal.x) && sameBits(a.normal.y, b.normal.y) &&
           sameBits(a.normal.z, b.normal.z) && a.material == b.material;
}

void reportMismatch(Tally& tally, const std::string& message) {
    if (tally.mismatches++ < kPrintLimit)
        check::fail(__FILE__, __LINE__, message);
    else
        ++check::failures();
}

// Checks every lane of a packet's answer against the single-ray hit of the same object.
void checkLanes(const Object3D& accelerated, const RayPacket& packet, LaneMask lanes, LaneMask found,
                const Hit* hits, Tally& tally, const std::string& what) {
    if (found & ~lanes) reportMismatch(tally, std::string(tally.name) + ": " + what + " reports a hit in an unused lane");
    for (LaneMask rest = lanes; rest != 0; rest &= rest - 1) {
        const int k = std::countr_zero(rest);
        ++tally.packetLanes;
        Hit alone;
        const bool expected = accelerated.intersect(packet.rays[k], alone);
        const bool hit = (found >> k) & 1u;
        if (hit == expected && (!hit || sameHit(alone, hits[k]))) continue;
        reportMismatch(tally, std::string(tally.name) + ": lane " + std::to_string(k) + " of " + what +
                                  " differs from its single ray, origin " + str(packet.rays[k].origin) +
                                  " direction " + str(packet.rays[k].direction) + "\n    alone:  " +
                                  (expected ? "hit " + str(alone) : std::string("miss")) +
                                  "\n    packet: " + (hit ? "hit " + str(hits[k]) : std::string("miss")));
    }
}

void checkPair(const Object3D& accelerated, const PacketPair& pair, PairLanes lanes, Tally& tally,
               const std::string& what) {
    PacketPairHits hits;
    const PairLanes found = accelerated.intersectPacket(pair, lanes, hits);
    for (int p = 0; p < 2; ++p)
        checkLanes(accelerated, pair.packets[p], lanes[p], found[p], hits[p], tally,
                   what + " (packet " + std::to_string(p) + ")");
}

// Adds the ray to the tally's ring and, every fourth ray, casts the ring as a packet (now and
// then without one lane, so that partial packets are tried too) and checks
// every lane against the single-ray hit of the same object. The packet also
// goes in pairs: with the packet cast before it (unrelated rays), and with
// itself less its last lane (the same first ray, so that a mesh walks the two
// in turn rather than one after the other).
void comparePacket(const Object3D& accelerated, const Ray& ray, Tally& tally) {
    PacketRing& ring = tally.ring;
    const int lane = ring.next;
    ring.next = (ring.next + 1) % kPacketSize;
    ring.packet.rays[lane] = ray;
    ring.filled |= 1u << lane;
    if (tally.rays % 4 != 0) return;  // each ray still rides in four packets
    LaneMask lanes = ring.filled;
    if (tally.rays % 3 == 0) lanes &= ~(1u << ((lane + 1 + tally.rays / 3) % kPacketSize));
    checkPair(accelerated, {{ring.packet}, {}}, {lanes, 0}, tally, "a packet");
    if (ring.previousLanes != 0)
        checkPair(accelerated, {{ring.previous, ring.packet}, {}}, {ring.previousLanes, lanes}, tally, "a pair");
    const LaneMask lessLast = lanes & ~(1u << (31 - std::countl_zero(lanes)));
    if (lessLast != 0) checkPair(accelerated, {{ring.packet, ring.packet}, {}}, {lanes, lessLast}, tally, "a pair with itself");
    ring.previous = ring.packet;
    ring.previousLanes = lanes;
}

// Casts `ray` through both paths from a default Hit and checks they agree
// exactly, alone and in a packet. Returns the reference hit.
Hit compare(const Object3D& reference, const Object3D& accelerated, const Ray& ray, Tally& tally,
            const char* what = "") {
    Hit expected, actual;
    const bool e = reference.intersect(ray, expected);
    const bool a = accelerated.intersect(ray, actual);
    ++tally.rays;
    if (expected.found()) ++tally.hits;
    const bool same = e == a && e == expected.found() && a == actual.found() && sameHit(expected, actual);
    if (!same) {
        if (tally.mismatches++ < kPrintLimit) {
            check::fail(__FILE__, __LINE__,
                        std::string(tally.name) + " " + what + ": brute force and BVH differ for origin " +
                            str(ray.origin) + " direction " + str(ray.direction) + "\n    Group:    " +
                            (e ? "hit " : "miss ") + str(expected) + "\n    SceneBvh: " + (a ? "hit " : "miss ") +
                            str(actual));
        } else {
            ++check::failures();
        }
    }
    comparePacket(accelerated, ray, tally);
    return expected;
}

// Like compare(), and the ray must hit, in both paths (a watertightness requirement).
void compareMustHit(const Object3D& reference, const Object3D& accelerated, const Ray& ray, Tally& tally,
                    const char* what) {
    const Hit h = compare(reference, accelerated, ray, tally, what);
    Hit a;
    accelerated.intersect(ray, a);
    if (!h.found() || !a.found()) {
        if (tally.missingHits++ < kPrintLimit)
            check::fail(__FILE__, __LINE__,
                        std::string(tally.name) + " " + what + ": the ray must hit but " +
                            (h.found() ? "SceneBvh" : "Group") + " misses it: origin " +
                            str(ray.origin) + " direction " + str(ray.direction));
        else
            ++check::failures();
    }
}

// A scene under both paths.
struct Pair {
    std::unique_ptr<Group> group;
    std::unique_ptr<SceneBvh> bvh;

    explicit Pair(Objects objects, int threads = 1, std::optional<BvhBuild> meshBuild = std::nullopt,
                  std::optional<PinholeFrame> view = std::nullopt)
        : group(std::make_unique<Group>(std::move(objects))),
          bvh(std::make_unique<SceneBvh>(*group, threads, nullptr, meshBuild, view)) {}
};

std::unique_ptr<Object3D> mesh(MeshData data, int material) { return std::make_unique<Mesh>(std::move(data), material); }

std::unique_ptr<Object3D> placed(const Mat4& objectToWorld, std::unique_ptr<Object3D> child) {
    return std::make_unique<Transform>(objectToWorld, *objectToWorld.inverse(), std::move(child));
}

// A random triangle soup in the cube offset +- scale: triangles of sizes from
// scale/300 to the whole cube, a fifth of them sharing an edge with an earlier one.
MeshData soup(Rng& rng, int count, Real scale, Real offset) {
    MeshData m;
    const Vec3 o{offset, offset, offset};
    auto add = [&](const Vec3& v) {
        m.vertices.push_back(v);
        return static_cast<int>(m.vertices.size()) - 1;
    };
    while (static_cast<int>(m.faces.size()) < count) {
        const int kind = pick(rng, 30);
        if (kind < 6 && !m.faces.empty()) {
            const auto& g = m.faces[pick(rng, static_cast<int>(m.faces.size()))];
            const int e = pick(rng, 3);
            const int a = g[e], b = g[(e + 1) % 3];
            const Vec3 mid = (m.vertices[a] + m.vertices[b]) * Real(0.5);
            const Real size = length(m.vertices[a] - m.vertices[b]);
            const int c = add(mid + uniformVec(rng, -1, 1) * size);
            m.faces.push_back({b, a, c});  // the shared edge reversed, as a consistent neighbour has it
            continue;
        }
        const Vec3 center = o + uniformVec(rng, -1, 1) * scale;
        const Real size = kind == 29 ? scale : scale * static_cast<Real>(std::pow(10.0, uniform(rng, -2.5, -0.7)));
        const int a = add(center + uniformVec(rng, -1, 1) * size);
        const int b = add(center + uniformVec(rng, -1, 1) * size);
        const int c = add(center + uniformVec(rng, -1, 1) * size);
        m.faces.push_back({a, b, c});
    }
    return m;
}

// The same triangles as separate Triangle objects, material `material`.
Objects triangles(const MeshData& m, int material) {
    Objects out;
    for (const auto& f : m.faces)
        out.push_back(std::make_unique<Triangle>(m.vertices[f[0]], m.vertices[f[1]], m.vertices[f[2]], material));
    return out;
}

// Random rays for a soup of half-size `scale` around `center`: origins inside
// the box, just outside it, and far away; directions unit or of random length.
Ray randomRay(Rng& rng, const Vec3& center, Real scale) {
    const int where = pick(rng, 3);
    const double spread = where == 0 ? 1 : (where == 1 ? 3 : 100);
    const Vec3 origin = center + uniformVec(rng, -spread, spread) * scale;
    Vec3 direction = randomUnit(rng);
    if (pick(rng, 3) == 0) direction = direction * static_cast<Real>(std::pow(10.0, uniform(rng, -3, 3)));
    if (where == 2 && pick(rng, 2) == 0) {
        // From far away, toward the box (most would miss it otherwise).
        direction = center + uniformVec(rng, -1, 1) * scale - origin;
    }
    return {origin, direction};
}

// Rays from random origins aimed exactly at `target`, unnormalized and normalized.
void aimedRays(Rng& rng, const Vec3& target, const Vec3& center, Real scale, std::vector<Ray>& out) {
    const double spread = pick(rng, 2) == 0 ? 1.5 : 30;
    const Vec3 origin = center + uniformVec(rng, -spread, spread) * scale;
    const Vec3 d = target - origin;
    if (length(d) == 0) return;
    out.push_back({origin, d});
    out.push_back({origin, normalize(d)});
}

// Compares the two paths for random and aimed rays over the soup `m`.
void checkSoup(Rng& rng, const MeshData& m, const Object3D& reference, const Object3D& accelerated, Real scale,
               Real offset, int randomRays, int aimed, Tally& tally) {
    const Vec3 center{offset, offset, offset};
    for (int i = 0; i < randomRays; ++i) compare(reference, accelerated, randomRay(rng, center, scale), tally, "random");
    std::vector<Ray> rays;
    const int faces = static_cast<int>(m.faces.size());
    for (int i = 0; i < aimed; ++i) {
        const auto& f = m.faces[pick(rng, faces)];
        const int e = pick(rng, 3);
        aimedRays(rng, m.vertices[f[e]], center, scale, rays);
        aimedRays(rng, (m.vertices[f[e]] + m.vertices[f[(e + 1) % 3]]) * Real(0.5), center, scale, rays);
    }
    for (const Ray& r : rays) compare(reference, accelerated, r, tally, "aimed at a vertex or edge midpoint");
}

// A grid of n x n unit quads at integer coordinates x0.. x0 + n, y0.. y0 + n,
// z = 0, each split along an alternating diagonal.
MeshData grid(int n, Real x0, Real y0) {
    MeshData m;
    for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i) m.vertices.push_back({x0 + i, y0 + j, 0});
    auto at = [&](int i, int j) { return j * (n + 1) + i; };
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            const int a = at(i, j), b = at(i + 1, j), c = at(i + 1, j + 1), d = at(i, j + 1);
            if ((i + j) % 2 == 0) {
                m.faces.push_back({a, b, c});
                m.faces.push_back({a, c, d});
            } else {
                m.faces.push_back({a, b, d});
                m.faces.push_back({b, c, d});
            }
        }
    return m;
}

// Grid sample points: vertices, edge midpoints (both diagonals' worth) and
// quad centres, each flagged when strictly inside the grid.
struct GridPoint {
    Vec3 p;
    bool interior;
};
std::vector<GridPoint> gridPoints(int n, Real x0, Real y0) {
    std::vector<GridPoint> out;
    // Half-integer steps: (2i, 2j) vertices, one odd coordinate an edge midpoint,
    // both odd a quad centre (one of the diagonals' midpoints).
    for (int j = 0; j <= 2 * n; ++j)
        for (int i = 0; i <= 2 * n; ++i)
            out.push_back({{x0 + Real(i) / 2, y0 + Real(j) / 2, 0}, i > 0 && i < 2 * n && j > 0 && j < 2 * n});
    return out;
}

// The cube [-1, 1]^3 in 12 triangles.
MeshData cube() {
    MeshData m;
    for (int i = 0; i < 8; ++i) m.vertices.push_back({i & 1 ? Real(1) : -1, i & 2 ? Real(1) : -1, i & 4 ? Real(1) : -1});
    m.faces = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
               {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
    return m;
}

}  // namespace

// ---------------------------------------------------------------- 1. soups

// Random soups as one Mesh, its tree built by `build` (none: the default's
// choice), against brute force: per soup, 700 random rays and rays aimed at
// the vertices and edges of 180 triangles, both divided by `fewer`.
static void checkMeshSoups(std::uint64_t seed, std::optional<BvhBuild> build, int fewer, const char* name) {
    Rng rng(seed);
    const Real scales[] = {Real(1e-6), 1, Real(1e6)};
    const Real offsets[] = {0, Real(1e3), Real(1e6)};
    const int counts[] = {100, 5000, 1500, 3000, 300, 5000, 800, 2000, 4000};
    int config = 0;
    Tally tally(name);
    for (const Real scale : scales)
        for (const Real offset : offsets) {
            const int count = scaled(counts[config++]);
            const MeshData m = soup(rng, std::max(count, 100), scale, offset);
            Objects objects;
            objects.push_back(mesh(m, 3));
            const Pair pair(std::move(objects), 1, build);
            CHECK_EQ(pair.bvh->triangleCount(), m.faces.size());
            checkSoup(rng, m, *pair.group, *pair.bvh, scale, offset, scaled(700 / fewer), scaled(180 / fewer), tally);
        }
    CHECK(tally.hits > tally.rays / 10);
}

TEST(bvh_random_soups_match_brute_force) { checkMeshSoups(0x5eed0001, std::nullopt, 1, "soups as one Mesh"); }

// The Morton build's looser boxes still bound every triangle: the same hits
// (a fifth of the rays: the walk is the same code as for the SAH's trees).
TEST(bvh_random_soups_in_morton_trees_match_brute_force) {
    checkMeshSoups(0x5eed0101, BvhBuild::kMorton, 5, "soups as one Mesh, Morton tree");
}

TEST(bvh_random_soups_as_triangles_and_split_meshes_match_brute_force) {
    // The same kind of soup as Triangle objects, and as four meshes and a few
    // Triangles in one Group: the top-level tree over overlapping instances.
    Rng rng(0x5eed0002);
    const Real scales[] = {Real(1e-6), 1, Real(1e6)};
    const Real offsets[] = {0, Real(1e3), Real(1e6)};
    Tally tally("soups as Triangles / split meshes");
    int config = 0;
    for (const Real scale : scales)
        for (const Real offset : offsets) {
            const int count = std::max(100, scaled(config % 2 == 0 ? 2000 : 600));
            const MeshData m = soup(rng, count, scale, offset);
            ++config;
            {
                const Pair pair(triangles(m, 1));
                checkSoup(rng, m, *pair.group, *pair.bvh, scale, offset, scaled(350), scaled(90), tally);
            }
            {
                Objects objects;
                const int parts = 4;
                const std::size_t per = m.faces.size() / (parts + 1);
                for (int p = 0; p < parts; ++p) {
                    MeshData part;
                    part.vertices = m.vertices;
                    part.faces.assign(m.faces.begin() + p * per, m.faces.begin() + (p + 1) * per);
                    objects.push_back(mesh(std::move(part), p));
                }
                MeshData rest;
                rest.vertices = m.vertices;
                rest.faces.assign(m.faces.begin() + parts * per, m.faces.end());
                for (auto& t : triangles(rest, 7)) objects.push_back(std::move(t));
                const Pair pair(std::move(objects));
                checkSoup(rng, m, *pair.group, *pair.bvh, scale, offset, scaled(350), scaled(90), tally);
            }
        }
    CHECK(tally.hits > tally.rays / 10);
}

// Packet pairs of a camera's rays with their frustum (PacketPair::region), as
// the renderer casts them, against several instances (Triangles, a mesh under
// a Transform, spheres along the frustum's sides), framed at sizes from 1e-6
// to 1e6 and far from the origin, through narrow and wide fields of view: the
// region culls by boxes, and must never cull a hit of one of its rays.
namespace {

// What pairs traced by their regions met, against brute force.
struct RegionTally {
    long lanes = 0, hits = 0, mismatches = 0;
    long aimedHits = 0;     // of the pairs' first rays aimed at a point
    long hitsOf[8] = {};   // brute force's hits by material
    long foundOf[8] = {};  // the region walk's
};

// `pairs` pairs of packets of `camera` (width x height pixels) through the
// scene's walk by their region, and each lane by brute force. Every other
// pair has its first ray through one of `aims` and the others to one side of
// it and above or below: the region's corner is at that point.
void traceRegionPairs(const Pair& scene, const PerspectiveCamera& camera, int width, int height,
                      const std::vector<Vec3>& aims, int pairs, Rng& rng, RegionTally& tally) {
    const Vec3 eye = camera.frame().apex;
    for (int n = 0; n < pairs; ++n) {
        PacketPair pair{};
        Real x[2][kPacketSize], y[2][kPacketSize];
        Real i = uniform(rng, -1, width), j = uniform(rng, -1, height);
        const bool aimed = n % 2 == 1 && !aims.empty();
        const Real sx = pick(rng, 2) ? 1 : -1, sy = pick(rng, 2) ? 1 : -1;
        if (aimed) {
            const Vec3 v = aims[pick(rng, static_cast<int>(aims.size()))] - eye;
            i = dot(v, camera.h()) / dot(v, camera.w()) * camera.focal() + Real(width) / 2;
            j = dot(v, camera.u()) / dot(v, camera.w()) * camera.focal() + Real(height) / 2;
        }
        Real x0 = i, x1 = i, y0 = j, y1 = j;
        for (int p = 0; p < 2; ++p) {
            for (int k = 0; k < kPacketSize; ++k) {
                const Real dx = p * kPacketWidth + k % kPacketWidth, dy = k / kPacketWidth;
                if (aimed) {
                    const bool first = p == 0 && k == 0;
                    x[p][k] = first ? i : i + sx * (dx + uniform(rng, 0, 0.5));
                    y[p][k] = first ? j : j + sy * (dy + uniform(rng, 0, 0.5));
                } else {
                    x[p][k] = i + dx + uniform(rng, -0.5, 0.5);
                    y[p][k] = j + dy + uniform(rng, -0.5, 0.5);
                }
                x0 = std::min(x0, x[p][k]), x1 = std::max(x1, x[p][k]);
                y0 = std::min(y0, y[p][k]), y1 = std::max(y1, y[p][k]);
            }
            camera.generatePacket(x[p], y[p], pair.packets[p]);
        }
        pair.region = camera.frustum(x0, y0, x1, y1);
        PacketPairHits found;
        const LaneMask all = ~0u >> (32 - kPacketSize);
        const PairLanes met = scene.bvh->intersectPacket(pair, {all, all}, found);
        for (int p = 0; p < 2; ++p)
            for (int k = 0; k < kPacketSize; ++k) {
                Hit alone;
                const bool expected = scene.group->intersect(pair.packets[p].rays[k], alone);
                const bool hit = (met[p] >> k) & 1u;
                ++tally.lanes;
                tally.hits += expected;
                tally.aimedHits += expected && aimed && p == 0 && k == 0;
                if (expected) ++tally.hitsOf[alone.material];
                if (hit) ++tally.foundOf[found[p][k].material];
                if (hit != expected || (hit && !sameHit(alone, found[p][k]))) {
                    if (tally.mismatches++ < kPrintLimit)
                        check::fail(__FILE__, __LINE__,
                                    "a region's lane differs from brute force: ray " +
                                        str(pair.packets[p].rays[k].origin) + " " +
                                        str(pair.packets[p].rays[k].direction));
                }
            }
    }
}

}  // namespace

TEST(bvh_pair_regions_cull_no_hit_of_their_rays) {
    Rng rng(0x5eed0003);
    const Real scales[] = {Real(1e-6), 1, Real(1e6)};
    const Real offsets[] = {0, Real(1e3), Real(1e6)};
    const Real angles[] = {Real(0.5), 30, 120};
    RegionTally tally;
    int config = 0;
    for (const Real scale : scales)
        for (const Real offset : offsets) {
            const MeshData m = soup(rng, scaled(400), scale, offset);
            const Vec3 o{offset, offset, offset};
            Objects objects = triangles(m, 1);
            // The first faces again, later in the file: among equal t the
            // first object wins, whatever order the region's walk takes.
            MeshData again = m;
            again.faces.resize(std::min<std::size_t>(again.faces.size(), 60));
            for (auto& t : triangles(again, 7)) objects.push_back(std::move(t));
            // Rotations about o: a box carried through one (CarriedBox) is
            // no longer axis-aligned.
            const auto turned = [&]() {
                return Mat4::translation(o) * Mat4::rotation(randomUnit(rng), uniform(rng, 0.2, 3)) *
                       Mat4::scaling(Vec3{1, 1, 1} * uniform(rng, 0.5, 2)) * Mat4::translation(o * Real(-1));
            };
            objects.push_back(placed(Mat4::translation(Vec3{scale, 0, 0} * Real(0.3)) * turned(), mesh(m, 2)));
            // Spheres far smaller than a pixel, half of them under Transforms:
            // a box that a side of the region halves lies nearly all outside
            // the sides' lines.
            std::vector<Vec3> tiny;
            for (int k = 0; k < 40; ++k) {
                tiny.push_back(o + uniformVec(rng, -1, 1) * scale);
                const Real radius = scale * uniform(rng, 1e-7, 1e-5);
                if (k % 2 == 0) {
                    objects.push_back(std::make_unique<Sphere>(tiny.back(), radius, 3));
                    continue;
                }
                const Mat4 m = turned(), inverse = *m.inverse();
                auto sphere = std::make_unique<Sphere>(inverse.transformPoint(tiny.back()), radius, 3);
                objects.push_back(std::make_unique<Transform>(m, inverse, std::move(sphere)));
            }
            for (int k = 0; k < 10; ++k)
                objects.push_back(std::make_unique<Sphere>(o + uniformVec(rng, -1, 1) * scale,
                                                           scale * uniform(rng, 1e-4, 0.1), 4));
            // Planes (Plane::mayMeet): behind the soup at a tilt, seen in part
            // of the frame, and one through the camera's centre but for a
            // rounding's width.
            const Vec3 eye = o + Vec3{Real(0.2), Real(0.1), Real(2.5)} * scale;
            for (int k = 0; k < 2; ++k) {
                const Vec3 n = normalize(Vec3{0, 0, 1} + uniformVec(rng, -1.5, 1.5));
                objects.push_back(std::make_unique<Plane>(n, dot(n, o - Vec3{0, 0, scale * Real(1.5)}), 5));
            }
            // (It hides half the frame at a tiny t: in every other scene only.)
            const Vec3 grazing = normalize(Vec3{1, 0, 0} + uniformVec(rng, -0.2, 0.2));
            if (config++ % 2 == 1)
                objects.push_back(std::make_unique<Plane>(grazing, dot(grazing, eye) * (1 + 4 * gamma(1)), 6));
            // Spheres beside the camera, across the plane through its centre:
            // boxes with no window (PinholeFrame::windowOf), tested by the
            // region's sides.
            for (const Real side : {Real(-1), Real(1)})
                objects.push_back(std::make_unique<Sphere>(eye + Vec3{side * scale, 0, 0}, scale * Real(0.3), 4));
            // The top tree's boxes and the instances are tested by their
            // windows in the cameras' frame (which the angle and size leave
            // alone) in every other scene, by the sides in the others.
            const PinholeFrame view = PerspectiveCamera(eye, o - eye, {0, 1, 0}, 1, 1, 1).frame();
            const bool byWindow = config % 4 < 2;
            const Pair scene(std::move(objects), 1, std::nullopt, byWindow ? std::optional(view) : std::nullopt);
            CHECK(scene.bvh->usesRegion());
            for (const Real angle : angles) {
                const int width = 1 + pick(rng, 300), height = 1 + pick(rng, 300);
                const PerspectiveCamera camera(eye, o - eye, {0, 1, 0}, degreesToRadians(angle), width, height);
                // (In float the eye 1e-6 from 1e6 is o itself: no direction,
                // a frame of NaNs, equal to none, and no windows.)
                CHECK(camera.frame() == view || !(view == view));
                traceRegionPairs(scene, camera, width, height, tiny, scaled(400), rng, tally);
            }
        }
    const long tinyHits = tally.hitsOf[3], planeHits = tally.hitsOf[5] + tally.hitsOf[6];
    std::printf("      pair regions: %ld lanes, %ld hits (%ld on tiny spheres, %ld on planes), %ld mismatches\n",
                tally.lanes, tally.hits, tinyHits, planeHits, tally.mismatches);
    CHECK_EQ(tally.mismatches, 0);
    CHECK_EQ(tally.foundOf[7], 0);  // the later twins never win
    CHECK(tally.hits > tally.lanes / 20);
    // Most aimed rays hit their sphere (in float, spheres that small far
    // from the origin are below its resolution).
    if constexpr (std::is_same_v<Real, double>) CHECK(tinyHits > scaled(400) * 9 / 4);
    CHECK(planeHits > tally.lanes / 20 && planeHits < tally.lanes * 9 / 10);  // the soup shows in front of them
}

// A lone object (the only one the top tree holds, in a leaf of one) is
// tested by its window too, as each of several is: a triangle soup, a box,
// a sphere and a box under a Transform, each alone, at every scale of the
// test above, with pairs aimed at the soup's extreme vertices, the boxes'
// corners and the sphere's rim along the image's axes.
TEST(bvh_pair_regions_cull_no_hit_of_a_lone_object) {
    Rng rng(0x5eed000a);
    RegionTally tally;
    for (const Real scale : {Real(1e-6), Real(1), Real(1e6)})
        for (const Real offset : {Real(0), Real(1e3), Real(1e6)}) {
            const Vec3 o{offset, offset, offset};
            const Vec3 eye = o + Vec3{Real(0.2), Real(0.1), Real(2.5)} * scale;
            const PerspectiveCamera camera(eye, o - eye, {0, 1, 0}, degreesToRadians(40), 1 + pick(rng, 300),
                                           1 + pick(rng, 300));
            const MeshData m = soup(rng, scaled(200), scale, offset);
            std::vector<Vec3> extremes;
            for (int a = 0; a < 3; ++a) {
                const auto [low, high] = std::minmax_element(m.vertices.begin(), m.vertices.end(),
                                                             [a](const Vec3& p, const Vec3& q) { return p[a] < q[a]; });
                extremes.push_back(*low);
                extremes.push_back(*high);
            }
            const Real radius = scale * Real(0.4);
            std::vector<Vec3> rim;
            for (const Real side : {Real(-1), Real(1)}) {
                rim.push_back(o + camera.h() * (side * radius));
                rim.push_back(o + camera.u() * (side * radius));
            }
            // A box's corners are its window's extremes: there a window
            // drawn too tight drops the hits of the pairs beyond it.
            MeshData box = cube();
            for (Vec3& v : box.vertices) v = o + Vec3{v.x * Real(0.5), v.y * Real(0.4), v.z * Real(0.3)} * scale;
            const Mat4 turn = Mat4::translation(o) * Mat4::rotation(randomUnit(rng), uniform(rng, 0.2, 3)) *
                              Mat4::translation(o * Real(-1));
            const std::vector<Vec3> corners(box.vertices.begin(), box.vertices.end());
            std::vector<Vec3> turnedCorners;
            for (const Vec3& p : corners) turnedCorners.push_back(turn.transformPoint(p));
            struct Lone {
                std::unique_ptr<Object3D> object;
                std::vector<Vec3> aims;
            };
            Lone lone[4];
            lone[0] = {mesh(m, 1), extremes};
            lone[1] = {mesh(box, 2), corners};
            lone[2] = {std::make_unique<Sphere>(o, radius, 3), rim};
            lone[3] = {placed(turn, mesh(box, 4)), turnedCorners};
            for (Lone& one : lone) {
                Objects objects;
                objects.push_back(std::move(one.object));
                const Pair scene(std::move(objects), 1, std::nullopt, camera.frame());
                CHECK(scene.bvh->usesRegion());
                traceRegionPairs(scene, camera, camera.width(), camera.height(), one.aims, scaled(300), rng, tally);
            }
        }
    std::printf("      lone objects: %ld lanes, %ld hits (%ld of the aimed rays), %ld mismatches\n", tally.lanes,
                tally.hits, tally.aimedHits, tally.mismatches);
    CHECK_EQ(tally.mismatches, 0);
    CHECK(tally.hits > tally.lanes / 10);
    // A ray aimed at a silhouette point is a coin toss to hit: many do.
    if constexpr (std::is_same_v<Real, double>) CHECK(tally.aimedHits > 9 * 4 * scaled(300) / 2 / 10);
}

namespace {

// A camera for the window tests: `scale` from 1e-6 to 1e6, the eye up to 1e6
// from the origin, any direction, a field of view from 1 to 150 degrees.
struct RandomFrame {
    Real scale;
    Vec3 eye;
    PinholeFrame frame;
};
RandomFrame randomFrame(Rng& rng) {
    const Real scale = std::pow(Real(10), Real(pick(rng, 13) - 6));
    const Vec3 origin = uniformVec(rng, -1, 1) * (pick(rng, 2) ? Real(1e6) : scale);
    const Vec3 eye = origin + uniformVec(rng, -1, 1) * scale;
    return {scale, eye,
            PerspectiveCamera(eye, randomUnit(rng), randomUnit(rng), degreesToRadians(uniform(rng, 1, 150)), 2, 2)
                .frame()};
}

// A point in the frame's axes (h, u, w), from the apex, in long double: its
// image-plane point is (a / c, b / c) where c > 0.
struct Projected {
    long double a, b, c;
};
Projected projected(const PinholeFrame& f, const long double (&p)[3]) {
    using Long = long double;
    const Long d[3] = {p[0] - f.apex.x, p[1] - f.apex.y, p[2] - f.apex.z};
    const auto along = [&](const Vec3& v) { return Long(v.x) * d[0] + Long(v.y) * d[1] + Long(v.z) * d[2]; };
    return {along(f.h), along(f.u), along(f.w)};
}
Projected projected(const PinholeFrame& f, const Vec3& p) {
    return projected(f, {p.x, p.y, p.z});
}

}  // namespace

// PinholeFrame::windowOf against the projections of points of the box,
// computed in long double: boxes and boxes carried through rotations, from
// 1e-6 to 1e6 in size and up to 1e6 from the origin, seen from near and far
// and at grazing angles: every point of a box (its corners, points inside and
// on its faces; a carried box's corners' rounding boxes) projects into its
// window, and a box that reaches the plane through the apex gets none.
TEST(pinhole_windows_hold_every_point_of_their_boxes) {
    Rng rng(0x5eed0005);
    long windows = 0, none = 0, outside = 0, wrongNone = 0;
    for (int n = 0; n < scaled(4000); ++n) {
        const auto [scale, eye, frame] = randomFrame(rng);
        // A box ahead, to one side, or astride the plane through the apex.
        const Real ahead = scale * uniform(rng, -0.5, 4), across = scale * uniform(rng, -3, 3);
        const Vec3 centre = eye + frame.w * ahead + frame.h * across + frame.u * (scale * uniform(rng, -3, 3));
        const Vec3 half = Vec3{uniform(rng, 0, 1), uniform(rng, 0, 1), uniform(rng, 0, 1)} *
                          (scale * (pick(rng, 3) == 0 ? Real(1e-6) : Real(0.4)));
        const Bounds3 box{centre - half, centre + half};
        const bool carry = pick(rng, 2);
        const Vec3 pivot = centre;
        const Mat4 turn = Mat4::translation(pivot) * Mat4::rotation(randomUnit(rng), uniform(rng, 0, 3)) *
                          Mat4::translation(pivot * Real(-1));
        const CarriedBox carried = CarriedBox(box).carried(turn);
        const std::optional<ImageWindow> window = carry ? frame.windowOf(carried) : frame.windowOf(box);
        // Points of the solid: each of a corner's box of rounding, or mixes of corners.
        const auto pointOf = [&](int k) {
            if (carry) {
                const int corner = k % 8, sub = (k / 8) % 8;
                const Real t[3] = {sub & 1 ? Real(1) : Real(-1), sub & 2 ? Real(1) : Real(-1), sub & 4 ? Real(1) : Real(-1)};
                return Vec3{carried.x[corner] + t[0] * carried.sx[corner], carried.y[corner] + t[1] * carried.sy[corner],
                            carried.z[corner] + t[2] * carried.sz[corner]};
            }
            if (k < 8) return Vec3{k & 1 ? box.hi.x : box.lo.x, k & 2 ? box.hi.y : box.lo.y, k & 4 ? box.hi.z : box.lo.z};
            const Vec3 p{uniform(rng, box.lo.x, box.hi.x), uniform(rng, box.lo.y, box.hi.y), uniform(rng, box.lo.z, box.hi.z)};
            // On a face, half of the time.
            return k % 2 ? Vec3{k % 4 == 1 ? box.lo.x : box.hi.x, p.y, p.z} : p;
        };
        bool behind = false;
        for (int k = 0; k < 64; ++k) {
            const auto [a, b, c] = projected(frame, pointOf(k));
            behind |= c <= 0;
            if (!window || c <= 0) continue;
            if ((a / c < window->left || a / c > window->right || b / c < window->bottom || b / c > window->top) &&
                outside++ < kPrintLimit)
                check::fail(__FILE__, __LINE__, "a point projects outside its box's window: " + str(pointOf(k)));
        }
        windows += window.has_value();
        none += !window;
        if (window && behind && wrongNone++ < kPrintLimit)
            check::fail(__FILE__, __LINE__, "a box reaching behind the apex has a window");
    }
    std::printf("      windows: %ld, none: %ld, points outside: %ld\n", windows, none, outside);
    CHECK_EQ(outside, 0);
    CHECK_EQ(wrongNone, 0);
    CHECK(windows > scaled(4000) / 2 && none > scaled(4000) / 20);
}

// Plane::mayMeet against the plane's own test: planes nearly parallel to a
// region's corner ray (tilted by nothing to 1e-4), on either side of the
// camera; whenever the region is said not to meet one, neither its corner
// rays nor rays inside it do.
TEST(plane_region_test_never_rules_out_a_hit) {
    Rng rng(0x5eed0004);
    long culled = 0, kept = 0, wrong = 0;
    const Real tilts[] = {0,           Real(1e-15), Real(-1e-15), Real(1e-12), Real(-1e-12),
                          Real(1e-9),  Real(-1e-9), Real(1e-6),   Real(-1e-6), Real(1e-4), Real(-1e-4)};
    for (int n = 0; n < scaled(3000); ++n) {
        const Real scale = std::pow(Real(10), Real(pick(rng, 13) - 6));
        const Vec3 eye = uniformVec(rng, -1, 1) * scale * Real(pick(rng, 2) ? 1 : 1e6);
        const int width = 1 + pick(rng, 2000), height = 1 + pick(rng, 2000);
        const PerspectiveCamera camera(eye, randomUnit(rng), randomUnit(rng), degreesToRadians(uniform(rng, 1, 150)),
                                       width, height);
        const Real x0 = uniform(rng, -1, width), y0 = uniform(rng, -1, height);
        const Real x1 = x0 + pick(rng, 9), y1 = y0 + pick(rng, 5);
        const RayFrustum region = camera.frustum(x0, y0, x1, y1);
        const Vec3 corner = camera.generateRay(pick(rng, 2) ? x0 : x1, pick(rng, 2) ? y0 : y1).direction;
        const Vec3 across = normalize(cross(corner, randomUnit(rng)));
        const Vec3 normal = normalize(across + corner * tilts[pick(rng, 11)]);
        const Vec3 onPlane = eye + normal * (scale * uniform(rng, -2, 2));
        const Plane plane(normal, dot(normal, onPlane), 1);
        if (plane.mayMeet(region)) {
            ++kept;
            continue;
        }
        ++culled;
        for (int k = 0; k < 36; ++k) {
            const Real x = k < 4 ? (k & 1 ? x1 : x0) : uniform(rng, x0, x1);
            const Real y = k < 4 ? (k & 2 ? y1 : y0) : uniform(rng, y0, y1);
            Hit hit;
            if (plane.intersect(camera.generateRay(x, y), hit) && wrong++ < kPrintLimit)
                check::fail(__FILE__, __LINE__, "a plane the region rules out is hit at t " + std::to_string(hit.t));
        }
    }
    std::printf("      plane regions: %ld ruled out, %ld kept, %ld hits in ruled-out regions\n", culled, kept, wrong);
    CHECK_EQ(wrong, 0);
    CHECK(culled > scaled(3000) / 50 && kept > scaled(3000) / 5);
}

// ---------------------------------------------------------------- 2. grid

TEST(bvh_grid_is_watertight_from_a_camera_like_origin) {
    // Rays from a camera-like eye exactly through every vertex and every edge
    // midpoint (the midpoints of the diagonals are the quad centres): those
    // strictly inside the grid must hit, and both paths must agree on all.
    // A 64 x 64 grid seen from one eye, then 32 x 32 ones elsewhere from others
    // (overhead, and low over the grid's edge).
    Tally tally("grid, camera rays through vertices and edge midpoints");
    struct Setup {
        int n;
        Real x0, y0;
        std::vector<Vec3> eyes;  // relative to the grid's centre
    };
    const Setup setups[] = {{64, -32, 16, {{-11.3, -47.9, 38.1}}},
                            {32, 0, 0, {{0.25, 0.5, 20}}},
                            {32, 1000, -500, {{-3, -50, 0.5}}}};
    for (const Setup& s : setups) {
        Objects objects;
        objects.push_back(mesh(grid(s.n, s.x0, s.y0), 0));
        const Pair pair(std::move(objects));
        const Vec3 centre{s.x0 + Real(s.n) / 2, s.y0 + Real(s.n) / 2, 0};
        for (const Vec3& eyeOffset : s.eyes) {
            const Vec3 eye = centre + eyeOffset;
            int k = 0;
            for (const GridPoint& g : gridPoints(s.n, s.x0, s.y0)) {
                ++k;
                if (k % kDivisor != 0) continue;
                // Unnormalized and normalized directions, alternately.
                const Vec3 d = g.p - eye;
                const Ray r{eye, k % 2 == 0 ? d : normalize(d)};
                if (g.interior)
                    compareMustHit(*pair.group, *pair.bvh, r, tally, "interior point");
                else
                    compare(*pair.group, *pair.bvh, r, tally, "boundary point");
            }
        }
    }
}

TEST(bvh_grid_axis_aligned_rays) {
    // Directions with components exactly 0 (and -0): straight down and up,
    // and tilted in one axis only, through every vertex, edge midpoint and
    // quad centre. The grids are placed so that the coordinate 0 lies inside
    // (x0 = -12), on the low boundary (x0 = 0) and on the high boundary
    // (x0 = -24) of the grid, and nowhere (x0 = 7).
    const int n = 24;
    Tally tally("grid, axis-aligned rays");
    for (const Real x0 : {Real(0), Real(-12), Real(-24), Real(7)}) {
        Objects objects;
        objects.push_back(mesh(grid(n, x0, x0), 0));
        const Pair pair(std::move(objects));
        const Vec3 down{0, 0, -1}, up{0, 0, 1}, negZeroDown{-0.0, -0.0, -2}, tiltX{0.375, 0, -1}, tiltY{0, -0.625, -1};
        int k = 0;
        for (const GridPoint& g : gridPoints(n, x0, x0)) {
            if (++k % kDivisor != 0) continue;
            for (const Vec3& d : {down, up, negZeroDown, tiltX, tiltY}) {
                // The origin 5 above (or below) the point, back along d.
                const Ray ray{g.p - d * (5 / std::abs(d.z)), d};
                if (g.interior)
                    compareMustHit(*pair.group, *pair.bvh, ray, tally, "interior point");
                else
                    compare(*pair.group, *pair.bvh, ray, tally, "boundary point");
            }
        }
    }
}

TEST(bvh_grid_grazing_rays_in_its_plane) {
    // Rays with direction z = 0 lying in the grid's plane meet every triangle
    // edge-on (zero projected area): never a hit, in both paths. Rays just
    // above the plane, and almost grazing ones, must agree too.
    const int n = 32;
    Rng rng(0x5eed0003);
    Tally tally("grid, grazing rays");
    for (const Real x0 : {Real(0), Real(-16), Real(-32)}) {
        Objects objects;
        objects.push_back(mesh(grid(n, x0, x0), 0));
        const Pair pair(std::move(objects));
        for (int j = 0; j <= 2 * n; ++j) {
            const Real c = x0 + Real(j) / 2;
            const Ray inPlane[] = {{{x0 - 5, c, 0}, {1, 0, 0}},   {{x0 + n + 5, c, 0}, {-1, 0, 0}},
                                   {{c, x0 - 5, 0}, {0, 1, 0}},   {{c, x0 + n + 5, 0}, {0, -0.5, 0}},
                                   {{c, x0 - 3, 0}, {1, 1, 0}},   {{c, x0 + n + 3, 0}, {0.25, -1, 0}},
                                   {{c, c, 0}, {-1, 0.5, -0.0}}};
            for (const Ray& r : inPlane) {
                const Hit h = compare(*pair.group, *pair.bvh, r, tally, "in the plane");
                CHECK(!h.found());
            }
            compare(*pair.group, *pair.bvh, {{x0 - 5, c, Real(1e-9)}, {1, 0, 0}}, tally, "just above");
            compare(*pair.group, *pair.bvh, {{x0 - 5, c, Real(1e-3)}, {1, 0, Real(-1e-4)}}, tally, "almost grazing");
        }
        for (int i = 0; i < scaled(1000); ++i) {
            const Vec3 o{x0 + uniform(rng, -10, n + 10), x0 + uniform(rng, -10, n + 10), 0};
            const Vec3 target = pick(rng, 3) == 0 ? Vec3{x0 + pick(rng, n + 1), x0 + pick(rng, n + 1), 0}
                                                  : Vec3{x0 + uniform(rng, 0, n), x0 + uniform(rng, 0, n), 0};
            if (target == o) continue;
            const Hit h = compare(*pair.group, *pair.bvh, {o, target - o}, tally, "random in the plane");
            CHECK(!h.found());
            const Vec3 d{uniform(rng, -1, 1), uniform(rng, -1, 1), Real(uniform(rng, -1e-3, 1e-3))};
            compare(*pair.group, *pair.bvh, {Vec3{o.x, o.y, Real(uniform(rng, -0.1, 0.1))}, d}, tally,
                    "random nearly grazing");
        }
    }
}

TEST(bvh_zero_direction_component_on_a_box_face_at_zero) {
    // The smallest cases of the above: a direction component exactly 0 and a
    // box face at coordinate 0 (stored as +-2^-149 in float), the ray's origin
    // on that face. The brute force hits the triangle's edge (edge functions
    // of exactly 0 count as inside); the BVH must too.
    Tally tally("zero direction component, box face at 0");
    {
        // One triangle with its edge on x = 0, its box's high x face at 0.
        Objects objects;
        objects.push_back(mesh(MeshData{{{0, 0, 0}, {-1, 0, 0}, {0, -1, 0}}, {{0, 1, 2}}}, 0));
        const Pair pair(std::move(objects));
        compareMustHit(*pair.group, *pair.bvh, {{0, -0.25, 1}, {0, 0, -1}}, tally, "down the edge x = 0");
        compareMustHit(*pair.group, *pair.bvh, {{0, 0, 1}, {0, 0, -1}}, tally, "down onto the vertex (0,0,0)");
        compareMustHit(*pair.group, *pair.bvh, {{-0.5, 0, 1}, {0, 0, -1}}, tally, "down the edge y = 0");
        compareMustHit(*pair.group, *pair.bvh, {{-0.25, -0.25, 1}, {0, 0, -1}}, tally, "down the interior");
    }
    {
        // A roof: eight triangles on each side of a ridge at x = 0. Down the
        // ridge both sides meet at t = 4; the left one has the lower face index.
        MeshData m;
        for (int side = 0; side < 2; ++side)
            for (int k = 0; k < 8; ++k) {
                const int v = static_cast<int>(m.vertices.size());
                m.vertices.push_back({0, Real(k - 4), 1});
                m.vertices.push_back({0, Real(k - 3), 1});
                m.vertices.push_back({side == 0 ? Real(-1) : Real(1), Real(k - 4), 0});
                m.faces.push_back(side == 0 ? std::array<int, 3>{v + 2, v, v + 1} : std::array<int, 3>{v + 2, v + 1, v});
            }
        Objects objects;
        objects.push_back(mesh(std::move(m), 0));
        const Pair pair(std::move(objects));
        for (int k = 0; k < 16; ++k)
            compareMustHit(*pair.group, *pair.bvh, {{0, Real(k) / 2 - 4, 5}, {0, 0, -1}}, tally, "down the ridge");
    }
}

// ---------------------------------------------------------------- 3. ties

TEST(bvh_duplicate_triangles_first_in_file_order_wins) {
    // Copies of the same triangles with different materials, in rounds: a ray
    // that meets triangle i gets the material of its first copy (round 0).
    Rng rng(0x5eed0004);
    const int base = 40, rounds = 5;
    std::vector<std::array<Vec3, 3>> tris;
    for (int i = 0; i < base; ++i)
        tris.push_back({uniformVec(rng, -1, 1), uniformVec(rng, -1, 1), uniformVec(rng, -1, 1)});
    Objects objects;
    for (int r = 0; r < rounds; ++r)
        for (int i = 0; i < base; ++i)
            objects.push_back(std::make_unique<Triangle>(tris[i][0], tris[i][1], tris[i][2], r * base + i));
    // The same triangles once more as one mesh, last in the file.
    MeshData m;
    for (const auto& t : tris) {
        const int v = static_cast<int>(m.vertices.size());
        m.vertices.insert(m.vertices.end(), t.begin(), t.end());
        m.faces.push_back({v, v + 1, v + 2});
    }
    objects.push_back(mesh(m, 999));
    const Pair pair(std::move(objects));
    Tally tally("duplicate triangles");
    long firstRound = 0;
    for (int i = 0; i < scaled(20000); ++i) {
        Ray r = randomRay(rng, {0, 0, 0}, 1);
        if (i % 2 == 0) {
            const auto& t = tris[pick(rng, base)];
            r.direction = (i % 4 == 0 ? t[pick(rng, 3)] : (t[0] + t[1] + t[2]) / 3) - r.origin;
        }
        const Hit h = compare(*pair.group, *pair.bvh, r, tally, "duplicates");
        if (h.found()) {
            firstRound += h.material < base;
            CHECK(h.material < base);
        }
    }
    CHECK(firstRound > 0);
}

TEST(bvh_duplicate_faces_in_one_mesh_lowest_face_wins) {
    // Every face twice, once reversed (the normal tells which one won), in a
    // random order: among equal t the lowest face index wins.
    Rng rng(0x5eed0005);
    MeshData m = soup(rng, scaled(1000), 1, 0);
    LargeVector<std::array<int, 3>> faces;
    for (const auto& f : m.faces) {
        const std::array<int, 3> reversed{f[0], f[2], f[1]};
        if (pick(rng, 2) == 0) {
            faces.push_back(f);
            faces.push_back(reversed);
        } else {
            faces.push_back(reversed);
            faces.push_back(f);
        }
        if (pick(rng, 4) == 0) faces.push_back(f);  // and a third copy now and then
    }
    std::shuffle(faces.begin(), faces.end(), rng);
    m.faces = faces;
    Tally tally("duplicate faces in one mesh");
    {
        Objects objects;
        objects.push_back(mesh(m, 0));
        const Pair pair(std::move(objects));
        checkSoup(rng, m, *pair.group, *pair.bvh, 1, 0, scaled(1500), scaled(400), tally);
    }
    {
        // With a sphere in the Group, so that the top-level tree is used too.
        Objects objects;
        objects.push_back(std::make_unique<Sphere>(Vec3{0.5, 0.5, 0.5}, Real(0.3), 1));
        objects.push_back(mesh(m, 0));
        const Pair pair(std::move(objects));
        checkSoup(rng, m, *pair.group, *pair.bvh, 1, 0, scaled(1500), scaled(400), tally);
    }
}

TEST(bvh_same_mesh_loaded_twice_first_wins) {
    // One mesh as three objects (one behind an identity Transform, which gives
    // the same ray): every hit is a tie won by the first (material 1).
    Rng rng(0x5eed0006);
    const MeshData m = soup(rng, scaled(1500), 1, 0);
    Objects objects;
    objects.push_back(mesh(m, 1));
    objects.push_back(placed(Mat4::identity(), mesh(m, 2)));
    objects.push_back(mesh(m, 3));
    objects.push_back(std::make_unique<Plane>(Vec3{0, 0, 1}, -5, 4));
    objects.push_back(std::make_unique<Plane>(Vec3{0, 0, 1}, -5, 5));
    objects.push_back(std::make_unique<Sphere>(Vec3{0, 0, 3}, Real(0.5), 6));
    objects.push_back(std::make_unique<Sphere>(Vec3{0, 0, 3}, Real(0.5), 7));
    const Pair pair(std::move(objects));
    Tally tally("same mesh three times");
    for (int i = 0; i < scaled(2500); ++i) {
        const Ray r = randomRay(rng, {0, 0, 0}, 2);
        const Hit h = compare(*pair.group, *pair.bvh, r, tally, "random");
        CHECK(!h.found() || h.material == 1 || h.material == 4 || h.material == 6);
    }
    std::vector<Ray> rays;
    for (int i = 0; i < scaled(600); ++i) {
        const auto& f = m.faces[pick(rng, static_cast<int>(m.faces.size()))];
        aimedRays(rng, m.vertices[f[pick(rng, 3)]], {0, 0, 0}, 1, rays);
    }
    for (const Ray& r : rays) {
        const Hit h = compare(*pair.group, *pair.bvh, r, tally, "aimed at a vertex");
        CHECK(!h.found() || h.material == 1 || h.material == 4 || h.material == 6);
    }
}

TEST(bvh_shared_geometry_one_tree_each_instance_its_material) {
    // One MeshData shared by four Meshes (as SceneParser makes of one file
    // named four times): SceneBvh builds one tree for them, each instance
    // keeps its own Transforms and material, ties go to the first in the file.
    Rng rng(0x5eed000a);
    const MeshData m = soup(rng, scaled(1500), 1, 0);
    const auto shared = std::make_shared<const MeshData>(m);
    const auto build = [&](bool share) {
        const auto meshOf = [&](int material) {
            return share ? std::make_unique<Mesh>(shared, material) : std::make_unique<Mesh>(m, material);
        };
        Objects objects;
        objects.push_back(meshOf(1));
        objects.push_back(placed(Mat4::identity(), meshOf(2)));
        objects.push_back(placed(Mat4::translation({3, 0, 0}), meshOf(3)));
        objects.push_back(placed(Mat4::translation({0, 3, 0}) * Mat4::rotationZ(1), meshOf(4)));
        return Pair(std::move(objects));
    };
    const Pair sharing = build(true), separate = build(false);
    const std::size_t treeNodes = MeshBvh(m, 1).nodeCount();
    CHECK_EQ(separate.bvh->nodeCount() - sharing.bvh->nodeCount(), 3 * treeNodes);
    CHECK_EQ(sharing.bvh->triangleCount(), 4 * m.faces.size());
    Tally tally("one geometry, four instances");
    std::vector<Ray> rays;
    for (int i = 0; i < scaled(400); ++i) {
        const auto& f = m.faces[pick(rng, static_cast<int>(m.faces.size()))];
        const Vec3 at = m.vertices[f[pick(rng, 3)]];
        aimedRays(rng, at, {0, 0, 0}, 1, rays);
        aimedRays(rng, at + Vec3{3, 0, 0}, {3, 0, 0}, 1, rays);
    }
    int materials[5] = {};
    for (const Ray& r : rays) {
        const Hit h = compare(*sharing.group, *sharing.bvh, r, tally, "shared");
        Hit copies;
        separate.bvh->intersect(r, copies);
        CHECK_EQ(h.found(), copies.found());
        if (!h.found()) continue;
        CHECK_EQ(h.material, copies.material);
        CHECK(h.material != 2);  // a tie with the first instance, which wins
        if (h.material >= 0 && h.material < 5) ++materials[h.material];
    }
    CHECK(materials[1] > 0);
    CHECK(materials[3] > 0);
}

TEST(bvh_coplanar_overlapping_triangles) {
    // Overlapping triangles in one axis-aligned plane (ties in t) and in an
    // oblique plane (t equal up to rounding), each with its own material.
    Rng rng(0x5eed0007);
    Tally tally("coplanar overlapping triangles");
    const Vec3 e1 = normalize(Vec3{1, 2, 3}), e2 = normalize(cross(e1, Vec3{0.3, -1, 0.2}));
    for (int plane = 0; plane < 2; ++plane) {
        auto at = [&](Real a, Real b) {
            return plane == 0 ? Vec3{a, b, Real(0.5)} : Vec3{0.1, 0.2, 0.3} + e1 * a + e2 * b;
        };
        Objects objects;
        MeshData m;
        for (int i = 0; i < 300; ++i) {
            const Vec3 c{uniform(rng, -1, 1), uniform(rng, -1, 1), 0};
            const Real s = uniform(rng, 0.2, 1);
            std::array<Vec3, 3> v;
            for (Vec3& p : v) p = at(c.x + uniform(rng, -s, s), c.y + uniform(rng, -s, s));
            if (i % 3 == 0) {
                const int base = static_cast<int>(m.vertices.size());
                m.vertices.insert(m.vertices.end(), v.begin(), v.end());
                m.faces.push_back({base, base + 1, base + 2});
            } else {
                objects.push_back(std::make_unique<Triangle>(v[0], v[1], v[2], i));
            }
        }
        objects.insert(objects.begin() + 50, mesh(m, 1000));
        const Pair pair(std::move(objects));
        for (int i = 0; i < scaled(6000); ++i) {
            const Vec3 target = at(uniform(rng, -1.5, 1.5), uniform(rng, -1.5, 1.5));
            const Vec3 origin = target + randomUnit(rng) * uniform(rng, 0.1, 10);
            compare(*pair.group, *pair.bvh, {origin, target - origin}, tally, "through the plane");
        }
        // Straight down onto the axis-aligned plane: t exactly equal for all.
        for (int i = 0; i < scaled(2000); ++i) {
            const Vec3 o{uniform(rng, -1.5, 1.5), uniform(rng, -1.5, 1.5), 3};
            compare(*pair.group, *pair.bvh, {o, {0, 0, -1}}, tally, "straight down");
        }
    }
    CHECK(tally.hits > tally.rays / 4);
}

// ---------------------------------------------------------------- 4. parsed scenes

namespace {

void writeObj(const std::filesystem::path& file, const MeshData& m) {
    std::ofstream out(file, std::ios::binary);
    char buf[128];
    for (const Vec3& v : m.vertices) {
        std::snprintf(buf, sizeof buf, "v %.17g %.17g %.17g\n", double(v.x), double(v.y), double(v.z));
        out << buf;
    }
    for (const auto& f : m.faces) out << "f " << f[0] + 1 << ' ' << f[1] + 1 << ' ' << f[2] + 1 << '\n';
}

// A lumpy UV sphere of radius about 1.
MeshData blob(Rng& rng, int rings, int segments) {
    MeshData m;
    for (int r = 0; r <= rings; ++r)
        for (int s = 0; s < segments; ++s) {
            const double theta = 3.14159265358979 * r / rings, phi = 2 * 3.14159265358979 * s / segments;
            const double radius = (r == 0 || r == rings) ? 1 : 1 + 0.1 * std::uniform_real_distribution<double>(-1, 1)(rng);
            m.vertices.push_back({Real(radius * std::sin(theta) * std::cos(phi)),
                                  Real(radius * std::sin(theta) * std::sin(phi)), Real(radius * std::cos(theta))});
        }
    auto at = [&](int r, int s) { return r * segments + (s % segments); };
    for (int r = 0; r < rings; ++r)
        for (int s = 0; s < segments; ++s) {
            if (r > 0) m.faces.push_back({at(r, s), at(r + 1, s), at(r, s + 1)});
            if (r + 1 < rings) m.faces.push_back({at(r, s + 1), at(r + 1, s), at(r + 1, s + 1)});
        }
    return m;
}

// World-space points worth aiming at: mesh vertices and edge midpoints, and
// the centres (and a corner, for triangles) of the other primitives' boxes,
// carried through the Transforms above them.
class WorldTargets final : public PrimitiveSink {
public:
    std::vector<Vec3> points;

    void bounded(const Object3D&, const Bounds3& box, std::size_t triangles) override {
        points.push_back(toWorld_.back().transformPoint(box.center()));
        if (triangles > 0) points.push_back(toWorld_.back().transformPoint(box.lo));
    }
    void unbounded(const Object3D&) override {}
    void mesh(const Object3D&, const MeshData& data, int) override {
        const auto& v = data.vertices;
        for (const auto& f : data.faces) {
            points.push_back(toWorld_.back().transformPoint(v[f[0]]));
            points.push_back(toWorld_.back().transformPoint((v[f[0]] + v[f[1]]) * Real(0.5)));
        }
    }
    void enterTransform(const Transform& t) override { toWorld_.push_back(toWorld_.back() * t.objectToWorld()); }
    void leaveTransform() override { toWorld_.pop_back(); }
    void enterGroup(const Object3D&) override {}
    void leaveGroup() override {}

private:
    std::vector<Mat4> toWorld_{Mat4::identity()};
};

std::vector<Vec3> worldTargets(const Object3D& root) {
    WorldTargets targets;
    root.handOver(targets);
    return std::move(targets.points);
}

// Parses a scene text whose meshes are in `dir`; a parse error is a failed check.
std::optional<Scene> parseScene(const std::string& text, const std::filesystem::path& dir) {
    try {
        return SceneParser(text, "bvh.txt", dir).parse();
    } catch (const Error& e) {
        check::fail(__FILE__, __LINE__, std::string("the test scene does not parse: ") + e.what());
        return std::nullopt;
    }
}

struct TempDir {
    std::filesystem::path path;
    TempDir() {
        const auto stamp = std::chrono::steady_clock::now().time_since_epoch().count();
        path = std::filesystem::temp_directory_path() / ("raycast_bvh_" + std::to_string(stamp));
        std::filesystem::create_directories(path);
    }
    ~TempDir() {
        std::error_code ec;
        std::filesystem::remove_all(path, ec);
    }
};

const char* kMixedScene = R"(
PerspectiveCamera {
    center 0 2 30
    direction 0 -0.05 -1
    up 0 1 0
    angle 45
    width 64
    height 48
}
Lights { numLights 1 DirectionalLight { direction -1 -1 -1 color 1 1 1 } }
Background { color 0 0 0 }
Materials {
    numMaterials 8
    Material { diffuseColor 1 0 0 }
    Material { diffuseColor 0 1 0 }
    Material { diffuseColor 0 0 1 }
    Material { diffuseColor 1 1 0 }
    Material { diffuseColor 1 0 1 }
    Material { diffuseColor 0 1 1 }
    Material { diffuseColor 1 1 1 }
    Material { diffuseColor 0.5 0.5 0.5 }
}
Group {
    numObjects 15
    MaterialIndex 0
    Plane { normal 0 1 0 offset -8 }
    Sphere { center 0 0 0 radius 2 }
    MaterialIndex 1
    Triangle { vertex0 -6 -3 -2 vertex1 -2 -3 -2 vertex2 -4 1 -3 }
    TriangleMesh { obj_file blob.obj }
    Group {
        numObjects 3
        MaterialIndex 2
        Sphere { center 5 4 -3 radius 1.5 }
        Transform {
            Translate -5 4 1
            ZRotate 30
            Scale 2 0.5 1
            TriangleMesh { obj_file cube.obj }
        }
        Group {
            numObjects 2
            MaterialIndex 3
            Transform { Translate 0 -4 2 Rotate { 1 1 0 40 } Scale 3 1 0.5 TriangleMesh { obj_file blob.obj } }
            Triangle { vertex0 2 -6 0 vertex1 8 -6 0 vertex2 5 -1 -1 }
        }
    }
    MaterialIndex 4
    Transform {
        Translate 4 -3 3
        YRotate 45
        Transform {
            XRotate -20
            Scale 0.5 2 1
            Group {
                numObjects 3
                Sphere { center 0 0 0 radius 1 }
                Transform { Translate 0 0 -2 UniformScale 0.4 TriangleMesh { obj_file cube.obj } }
                Plane { normal 0 0 1 offset -30 }
            }
        }
    }
    MaterialIndex 5
    Transform { Translate -8 6 -4 UniformScale 1e5 Sphere { center 0 0 0 radius 1e-5 } }
    Transform { Translate 8 -6 -4 Scale 1e5 1 1 TriangleMesh { obj_file tinycube.obj } }
    Transform { Translate 0 7 -6 UniformScale 1e-4 TriangleMesh { obj_file big.obj } }
    Transform { Translate -10 -1 0 Scale 1 1e-4 1 TriangleMesh { obj_file big.obj } }
    MaterialIndex 6
    TriangleMesh { obj_file far.obj }
    Transform { Translate -1e6 -1e6 -1e6 Translate 0 0 5 TriangleMesh { obj_file far.obj } }
    MaterialIndex 7
    TriangleMesh { obj_file cube.obj }
    Transform { Matrix4f { 0.8 0.1 0 0   -0.2 1.5 0.3 0   0 0.1 0.7 0   -3 -5 6 1 } TriangleMesh { obj_file blob.obj } }
    Transform { Translate 12 0 0 Sphere { center 0 0 0 radius 3 } }
}
)";

}  // namespace

TEST(bvh_parsed_mixed_scene_matches_brute_force) {
    // Double build only. A finding of the float build (RAYCAST_REAL=float): a
    // float ray between the scene near the origin and the mesh at 1e6 (either
    // way) carries too little precision in its sheared coordinates, and the
    // brute-force watertight test reports hits up to 9e5 units away from the
    // triangle, which the BVH, rightly, culls: ~500 of 25,000 rays differ.
    if (sizeof(Real) != sizeof(double)) return;
    Rng rng(0x5eed0008);
    const TempDir dir;
    writeObj(dir.path / "cube.obj", cube());
    writeObj(dir.path / "blob.obj", blob(rng, 12, 24));
    MeshData tiny = cube();
    for (Vec3& v : tiny.vertices) v = Vec3{v.x * Real(1e-5), v.y, v.z};
    writeObj(dir.path / "tinycube.obj", tiny);
    MeshData big = soup(rng, 400, Real(2e4), 0);
    writeObj(dir.path / "big.obj", big);
    const MeshData far = soup(rng, 500, 3, Real(1e6));
    writeObj(dir.path / "far.obj", far);

    const std::optional<Scene> parsed = parseScene(kMixedScene, dir.path);
    if (!parsed) return;
    const Scene& scene = *parsed;
    const Group& group = *scene.group;
    Tally tally("parsed mixed scene");
    for (const int threads : {1, 3}) {
        const SceneBvh bvh(group, threads);
        const int share = threads == 1 ? 1 : 4;  // the second build gets a quarter of the rays
        CHECK_EQ(bvh.objectCount(), countPrimitives(group).objects);
        for (int j = 0; j < scene.camera.height(); ++j)
            for (int i = 0; i < scene.camera.width(); ++i)
                if ((i + j) % kDivisor == 0) compare(group, bvh, scene.camera.generateRay(i, j), tally, "camera");
        for (int i = 0; i < scaled(3000) / share; ++i)
            compare(group, bvh, randomRay(rng, {0, 0, 0}, 15), tally, "random");
        // Near the far mesh, and toward it from the scene.
        for (int i = 0; i < scaled(1000) / share; ++i) {
            compare(group, bvh, randomRay(rng, {Real(1e6), Real(1e6), Real(1e6)}, 3), tally, "random near 1e6");
            const auto& f = far.faces[pick(rng, static_cast<int>(far.faces.size()))];
            const Vec3 o = uniformVec(rng, -10, 10);
            compare(group, bvh, {o, far.vertices[f[0]] - o}, tally, "from the scene to the far mesh");
        }
        const std::vector<Vec3> targets = worldTargets(group);
        for (int i = 0; i < scaled(3000) / share; ++i) {
            const Vec3& target = targets[pick(rng, static_cast<int>(targets.size()))];
            std::vector<Ray> rays;
            const bool nearFar = target.x > 1e5;
            aimedRays(rng, target, nearFar ? target : Vec3{0, 0, 0}, nearFar ? 5 : 15, rays);
            for (const Ray& r : rays) compare(group, bvh, r, tally, "aimed at a world-space vertex");
        }
    }
    CHECK(tally.hits > tally.rays / 4);
}

TEST(bvh_parsed_same_obj_twice_with_different_materials) {
    Rng rng(0x5eed0009);
    const TempDir dir;
    const MeshData m = blob(rng, 10, 20);
    writeObj(dir.path / "blob.obj", m);
    const std::string text = R"(
PerspectiveCamera { center 0 0 6 direction 0 0 -1 up 0 1 0 angle 30 width 40 height 40 }
Materials { numMaterials 3 Material { diffuseColor 1 0 0 } Material { diffuseColor 0 1 0 } Material { diffuseColor 0 0 1 } }
Group {
    numObjects 4
    MaterialIndex 2
    Transform { Translate 0 0 0 TriangleMesh { obj_file blob.obj } }
    MaterialIndex 1
    TriangleMesh { obj_file blob.obj }
    MaterialIndex 0
    TriangleMesh { obj_file blob.obj }
    Group { numObjects 1 TriangleMesh { obj_file blob.obj } }
}
)";
    const std::optional<Scene> parsed = parseScene(text, dir.path);
    if (!parsed) return;
    const Scene& scene = *parsed;
    const SceneBvh bvh(*scene.group, 2);
    Tally tally("same OBJ four times");
    for (int j = 0; j < scene.camera.height(); ++j)
        for (int i = 0; i < scene.camera.width(); ++i) {
            const Hit h = compare(*scene.group, bvh, scene.camera.generateRay(i, j), tally, "camera");
            CHECK(!h.found() || h.material == 2);
        }
    for (int i = 0; i < scaled(3000); ++i) {
        const Hit h = compare(*scene.group, bvh, randomRay(rng, {0, 0, 0}, 1.2), tally, "random");
        CHECK(!h.found() || h.material == 2);
    }
}

// ---------------------------------------------------------------- 5. threads

TEST(bvh_layout_does_not_depend_on_threads) {
    // Large enough (> 2 x 16384 primitives per half) for the parallel build.
    Rng rng(0x5eed000a);
    const MeshData m = soup(rng, 70000, 1, 0);
    auto boundsOf = [&](std::size_t i) {
        Bounds3 b;
        for (const int v : m.faces[i]) b.extend(m.vertices[v]);
        return b;
    };
    const Bvh one(m.faces.size(), boundsOf, 1);
    for (const int threads : {2, 3, 4, 7}) {
        const Bvh many(m.faces.size(), boundsOf, threads);
        CHECK(std::ranges::equal(one.order(), many.order()));
        CHECK_EQ(one.nodes().size(), many.nodes().size());
        if (one.nodes().size() == many.nodes().size())
            CHECK(std::memcmp(one.nodes().data(), many.nodes().data(), one.nodes().size() * sizeof(BvhNode)) == 0);
    }
}

// A mesh large enough for its slots' triangles to be written in chunks on
// four threads (MeshBvh): every face must land in its slot, so the ray down
// through each face's centroid hits the grid at t = 1, by either build.
TEST(bvh_every_face_of_a_mesh_built_on_threads_is_in_its_slot) {
    const MeshData m = grid(190, 0, 0);  // 72,200 faces: four chunks of at least kParallelMin
    for (const BvhBuild build : {BvhBuild::kSah, BvhBuild::kMorton})
        for (const int threads : {1, 4}) {
            const MeshBvh tree(m, threads, nullptr, build);
            int missed = 0;
            for (const auto& f : m.faces) {
                const Vec3 centroid = (m.vertices[f[0]] + m.vertices[f[1]] + m.vertices[f[2]]) * (Real(1) / 3);
                Hit hit;
                const bool found = tree.intersect(Ray{centroid + Vec3{0, 0, 1}, {0, 0, -1}}, hit, 0);
                if (!found || std::abs(hit.t - 1) > Real(1e-6)) ++missed;
            }
            CHECK_EQ(missed, 0);
        }
}

TEST(bvh_scene_with_1_and_4_threads_gives_identical_hits) {
    Rng rng(0x5eed000b);
    const MeshData big = soup(rng, 70000, 1, 0);
    const MeshData loose = soup(rng, 36000, 2, 0);
    Objects objects;
    objects.push_back(mesh(big, 0));
    for (auto& t : triangles(loose, 1)) objects.push_back(std::move(t));
    objects.push_back(placed(Mat4::translation({0, 0, 3}) * Mat4::scaling({2, 1, 1}), mesh(big, 2)));
    const Group group(std::move(objects));
    const SceneBvh one(group, 1), four(group, 4);
    CHECK_EQ(one.nodeCount(), four.nodeCount());
    CHECK_EQ(one.triangleCount(), four.triangleCount());
    CHECK_EQ(one.objectCount(), four.objectCount());
    Tally tally("1 vs 4 threads");
    for (int i = 0; i < scaled(3000); ++i) compare(one, four, randomRay(rng, {0, 0, 0}, 2), tally, "1 vs 4 threads");
    Tally brute("1 / 4 threads vs brute force");
    for (int i = 0; i < scaled(40); ++i) {
        const Ray r = randomRay(rng, {0, 0, 0}, 2);
        compare(group, one, r, brute, "1 thread");
        compare(group, four, r, brute, "4 threads");
    }
}

// ---------------------------------------------------------------- 6. degenerate builds

TEST(bvh_identical_centroids) {
    // 2000 different triangles whose boxes are symmetric about one point, so
    // every centroid is the same (exactly, at the origin; nearly, elsewhere):
    // no SAH split exists and the build must fall back to median splits.
    Rng rng(0x5eed000c);
    Tally tally("identical centroids");
    for (const Vec3 centre : {Vec3{0, 0, 0}, Vec3{0.3, 0.7, -0.2}, Vec3{1e6, -1e6, 3}}) {
        MeshData m;
        for (int i = 0; i < 2000; ++i) {
            const Vec3 a{uniform(rng, 0.1, 1), uniform(rng, 0.1, 1), uniform(rng, 0.1, 1)};
            const Vec3 b{uniform(rng, -1, 1) * a.x, uniform(rng, -1, 1) * a.y, uniform(rng, -1, 1) * a.z};
            const int v = static_cast<int>(m.vertices.size());
            m.vertices.push_back(centre + a);
            m.vertices.push_back(centre - a);
            m.vertices.push_back(centre + b);
            m.faces.push_back({v, v + 1, v + 2});
        }
        {
            Objects objects;
            objects.push_back(mesh(m, 0));
            const Pair pair(std::move(objects));
            for (int i = 0; i < scaled(1000); ++i) {
                const Ray r = randomRay(rng, centre, 1);
                compare(*pair.group, *pair.bvh, r, tally, "random");
            }
            std::vector<Ray> rays;
            for (int i = 0; i < scaled(400); ++i) aimedRays(rng, m.vertices[pick(rng, 6000)], centre, 1, rays);
            for (const Ray& r : rays) compare(*pair.group, *pair.bvh, r, tally, "aimed at a vertex");
        }
        {
            const Pair pair(triangles(m, 1));
            for (int i = 0; i < scaled(800); ++i) compare(*pair.group, *pair.bvh, randomRay(rng, centre, 1), tally, "random");
        }
    }
}

TEST(bvh_centroids_a_denormal_or_all_of_float_apart) {
    // Parallel triangles whose centroids differ only in x, by denormal floats
    // (1e-44) or by nearly the whole float range (+-3e38): binning by
    // extent would divide by a denormal (an infinite scale, 0 * inf bins) or
    // by infinity; the build halves such ranges at the median instead (a
    // fuzz_obj finding under UBSan).
    Rng rng(0x5eed0011);
    Tally tally("centroids a denormal or all of float apart");
    for (const Real step : {Real(1e-44), Real(3e38)}) {
        MeshData m;
        for (int i = 0; i < 12; ++i) {
            const Real x = (i - 6) * step / 6;
            const int v = static_cast<int>(m.vertices.size());
            m.vertices.push_back({x, -1, -1});
            m.vertices.push_back({x, 1, -1});
            m.vertices.push_back({x, 0, 1});
            m.faces.push_back({v, v + 1, v + 2});
        }
        Objects objects;
        objects.push_back(mesh(m, 0));
        const Pair pair(std::move(objects));
        for (int i = 0; i < scaled(400); ++i) compare(*pair.group, *pair.bvh, randomRay(rng, {0, 0, 0}, 1), tally, "random");
        for (int i = 0; i < 12; ++i)
            compare(*pair.group, *pair.bvh, {{m.vertices[3 * i].x + 1, 0.1, 0}, {-1, 0, 0}}, tally, "along x");
    }
}

TEST(bvh_exponentially_spaced_triangles_on_a_line) {
    // Triangles across a line (x = +-2^(k/2), from 2^-60 to 2^100) and along a
    // diagonal: the binned SAH peels a few off per level, the depth limit then
    // forces median splits.
    Rng rng(0x5eed000d);
    Tally tally("exponential line");
    for (int variant = 0; variant < 2; ++variant) {
        MeshData m;
        const Vec3 axis = variant == 0 ? Vec3{1, 0, 0} : normalize(Vec3{1, 1, 1});
        const Vec3 side1 = variant == 0 ? Vec3{0, 1, 0} : normalize(Vec3{1, -1, 0});
        const Vec3 side2 = cross(axis, side1);
        std::vector<Real> positions;
        for (int k = -120; k <= 200; ++k) {
            positions.push_back(static_cast<Real>(std::pow(2.0, k / 2.0)));
            positions.push_back(-positions.back());
        }
        for (const Real x : positions) {
            const Real s = std::max<Real>(1, std::abs(x) * Real(1e-3));
            const int v = static_cast<int>(m.vertices.size());
            m.vertices.push_back(axis * x + side1 * (-s) + side2 * (-s));
            m.vertices.push_back(axis * x + side1 * s + side2 * Real(uniform(rng, -1, 1)) * s);
            m.vertices.push_back(axis * x + side1 * Real(uniform(rng, -1, 1)) * s + side2 * s);
            m.faces.push_back({v, v + 1, v + 2});
        }
        {
            Objects objects;
            objects.push_back(mesh(m, 0));
            const Pair pair(std::move(objects));
            for (const Real x : positions) {
                // Along the line from beyond its ends, from just beside it, and
                // aimed at vertices from near the origin.
                const Real big = static_cast<Real>(std::pow(2.0, 101));
                compare(*pair.group, *pair.bvh, {axis * x + side1 * Real(0.25), axis}, tally, "along +axis");
                compare(*pair.group, *pair.bvh, {axis * x + side1 * Real(0.25), -axis}, tally, "along -axis");
                compare(*pair.group, *pair.bvh, {axis * (-big) + side2 * Real(0.5), axis}, tally, "from the far end");
                const int v = pick(rng, static_cast<int>(m.vertices.size()));
                const Vec3 o = uniformVec(rng, -3, 3);
                compare(*pair.group, *pair.bvh, {o, m.vertices[v] - o}, tally, "aimed at a vertex");
            }
            for (int i = 0; i < scaled(3000); ++i)
                compare(*pair.group, *pair.bvh, randomRay(rng, {0, 0, 0}, 2), tally, "random");
        }
        {
            const Pair pair(triangles(m, 1));
            for (int i = 0; i < scaled(3000); ++i)
                compare(*pair.group, *pair.bvh, randomRay(rng, {0, 0, 0}, 2), tally, "random (Triangles)");
            for (const Real x : positions)
                compare(*pair.group, *pair.bvh, {axis * x + side1 * Real(0.25), axis}, tally, "along +axis (Triangles)");
        }
    }
}

TEST(bvh_empty_and_plane_only_scenes) {
    Rng rng(0x5eed000e);
    Tally tally("empty and plane-only scenes");
    {
        const Pair pair(Objects{});
        CHECK_EQ(pair.bvh->objectCount(), std::size_t(0));
        for (int i = 0; i < 100; ++i) {
            const Hit h = compare(*pair.group, *pair.bvh, randomRay(rng, {0, 0, 0}, 1), tally, "empty");
            CHECK(!h.found());
        }
    }
    {
        Objects objects;
        objects.push_back(std::make_unique<Plane>(Vec3{0, 1, 0}, -1, 0));
        objects.push_back(placed(Mat4::rotationX(Real(0.3)), std::make_unique<Plane>(Vec3{0, 1, 0}, 1, 1)));
        objects.push_back(std::make_unique<Group>(Objects{}));
        const Pair pair(std::move(objects));
        for (int i = 0; i < 1000; ++i) compare(*pair.group, *pair.bvh, randomRay(rng, {0, 0, 0}, 3), tally, "planes");
    }
}

// ---------------------------------------------------------------- 7. extreme scales

TEST(bvh_extreme_scales_and_distances) {
    // A Transform by s carries the ray into object space with its direction
    // divided by s, and the object's coordinates are 1/s. By 1e+-30 and 1e36
    // all stays in float's normal range; by 1e40 the coordinates and the
    // carried direction (1e-40) are float denormals, whose inverse overflows;
    // by 1e-50 the carried direction (1e50) has a float inverse of 0. Then hit
    // distances beyond float's range. All must give the brute-force hits.
    // This test runs last, output flushed first: when it was written, the
    // 1e-50 case overflowed the traversal stack (an all-NaN slab test "met" a
    // node's empty lanes, whose child index 0 is the root).
    std::cout.flush();
    Rng rng(0x5eed000f);
    Tally tally("extreme scales and distances");
    for (const double s : {1e-30, 1e30, 1e36, 1e40, 1e-50}) {
        MeshData m = cube();
        for (Vec3& v : m.vertices) v = v / static_cast<Real>(s);
        MeshData lumpy = blob(rng, 6, 10);
        for (Vec3& v : lumpy.vertices) v = v / static_cast<Real>(s);
        const Real scale = static_cast<Real>(s);
        if (!std::isfinite(scale) || scale == 0) continue;  // out of range for a float Real build
        Objects objects;
        objects.push_back(placed(Mat4::scaling({scale, scale, scale}), mesh(m, 0)));
        objects.push_back(placed(Mat4::translation({3, 0, 0}) * Mat4::scaling({scale, scale, scale}), mesh(lumpy, 1)));
        objects.push_back(std::make_unique<Sphere>(Vec3{-3, 0, 0}, 1, 2));
        const Pair pair(std::move(objects));
        std::fflush(stdout);
        for (int i = 0; i < scaled(1000); ++i) compare(*pair.group, *pair.bvh, randomRay(rng, {0, 0, 0}, 4), tally, "random");
    }
    if constexpr (std::is_same_v<Real, double>) {
        // Hit distances beyond float's range: rays of length down to 1e-39,
        // and a sphere 1e38 away (t = 1e38 for a unit ray).
        Objects objects;
        objects.push_back(mesh(MeshData{{{-1, -1, 0}, {1, -1, 0}, {0, 1, 0}}, {{0, 1, 2}}}, 0));
        objects.push_back(std::make_unique<Sphere>(Vec3{5, 5, 5}, 1, 1));
        objects.push_back(std::make_unique<Sphere>(Vec3{0, 3, -2e38}, 1e38, 2));
        const Pair pair(std::move(objects));
        for (const double l : {1.0, 1e-30, 1e-37, 1e-38, 1e-39, 1e-300}) {
            const Real length = static_cast<Real>(l);
            compare(*pair.group, *pair.bvh, {{0.1, 0.1, 1}, {0, 0, -length}}, tally, "short ray onto the triangle");
            compare(*pair.group, *pair.bvh, {{0.1, 0.1, 1}, Vec3{0.01, 0.02, -1} * length}, tally,
                    "short oblique ray onto the triangle");
            compare(*pair.group, *pair.bvh, {{0, 3, 1e37}, {0, 0, -length}}, tally, "ray onto the far sphere");
        }
    }
    CHECK(tally.hits > 0);
}

// PinholeFrame::windowsOf, a register of triangles at once, gives each lane
// the bits windowOf gives its triangle alone, and every point of a triangle
// (its corners, points inside and on its edges, in long double) projects
// into its window: triangles from 1e-6 to 1e6 in size, up to 1e6 from the
// origin, ahead, aside and astride the plane through the apex.
TEST(pinhole_windows_of_triangles_in_lanes_as_alone) {
    using Long = long double;
    Rng rng(0x5eed000b);
    long windows = 0, none = 0, outside = 0, differ = 0;
    for (int n = 0; n < scaled(1000); ++n) {
        const auto [scale, eye, frame] = randomFrame(rng);
        VertexLanes lanes[3];
        Vec3 corners[kRealLanes][3];
        for (int j = 0; j < kRealLanes; ++j) {
            const Real ahead = scale * uniform(rng, -0.5, 4), across = scale * uniform(rng, -3, 3);
            const Vec3 centre = eye + frame.w * ahead + frame.h * across + frame.u * (scale * uniform(rng, -3, 3));
            const Real size = scale * (pick(rng, 3) == 0 ? Real(1e-6) : Real(0.5));
            for (int k = 0; k < 3; ++k) {
                corners[j][k] = centre + uniformVec(rng, -1, 1) * size;
                for (int a = 0; a < 3; ++a) lanes[k].axis[a][j] = corners[j][k][a];
            }
        }
        const TriangleWindows together = frame.windowsOf(lanes[0], lanes[1], lanes[2]);
        for (int j = 0; j < kRealLanes; ++j) {
            const Vec3* c = corners[j];
            const std::optional<ImageWindow> alone = frame.windowOf(c[0], c[1], c[2]);
            const bool held = (together.held >> j) & 1u;
            if (held != alone.has_value() ||
                (held && !(sameBits(alone->left, together.left[j]) && sameBits(alone->right, together.right[j]) &&
                           sameBits(alone->bottom, together.bottom[j]) && sameBits(alone->top, together.top[j])))) {
                if (differ++ < kPrintLimit) check::fail(__FILE__, __LINE__, "a lane's window differs from its triangle's alone");
            }
            windows += held, none += !held;
            if (!alone) continue;
            for (int k = 0; k < 32; ++k) {
                // Barycentric mixes: corners, edges (one weight 0) and insides.
                Long u = k < 3 ? (k == 0) : uniform(rng, 0, 1), v = k < 3 ? (k == 1) : uniform(rng, 0, 1);
                if (k >= 3 && k % 3 == 0) v = 1 - u;
                if (u + v > 1) u = 1 - u, v = 1 - v;
                const Long w = 1 - u - v, p[3] = {u * c[0].x + v * c[1].x + w * c[2].x, u * c[0].y + v * c[1].y + w * c[2].y,
                                                  u * c[0].z + v * c[1].z + w * c[2].z};
                const Projected q = projected(frame, p);
                const Long a = q.a / q.c, b = q.b / q.c;
                if ((a < alone->left || a > alone->right || b < alone->bottom || b > alone->top) && outside++ < kPrintLimit)
                    check::fail(__FILE__, __LINE__, "a point of a triangle projects outside its window");
            }
        }
    }
    // Triangles carried through rotations (CarriedBox of three corners):
    // every mix of the carried corners, each moved to a corner of its box of
    // rounding, projects into the window.
    long carried = 0;
    for (int n = 0; n < scaled(2000); ++n) {
        const auto [scale, eye, frame] = randomFrame(rng);
        const Vec3 centre = eye + frame.w * (scale * uniform(rng, -0.5, 4)) + frame.h * (scale * uniform(rng, -3, 3));
        Vec3 c[3];
        for (Vec3& v : c) v = centre + uniformVec(rng, -1, 1) * (scale * Real(0.5));
        const Mat4 turn = Mat4::translation(centre) * Mat4::rotation(randomUnit(rng), uniform(rng, 0, 3)) *
                          Mat4::translation(centre * Real(-1));
        const CarriedBox box = CarriedBox(c[0], c[1], c[2]).carried(turn);
        const std::optional<ImageWindow> window = frame.windowOf(box);
        if (!window) continue;
        ++carried;
        for (int k = 0; k < 32; ++k) {
            Long u = uniform(rng, 0, 1), v = uniform(rng, 0, 1);
            if (u + v > 1) u = 1 - u, v = 1 - v;
            const Long w[3] = {u, v, 1 - u - v};
            Long p[3] = {0, 0, 0};
            for (int j = 0; j < 3; ++j) {
                const Real side = (k >> j) & 1 ? Real(1) : Real(-1);
                p[0] += w[j] * (Long(box.x[j]) + side * box.sx[j]);
                p[1] += w[j] * (Long(box.y[j]) + side * box.sy[j]);
                p[2] += w[j] * (Long(box.z[j]) + side * box.sz[j]);
            }
            const Projected q = projected(frame, p);
            const Long a = q.a / q.c, b = q.b / q.c;
            if ((a < window->left || a > window->right || b < window->bottom || b > window->top) &&
                outside++ < kPrintLimit)
                check::fail(__FILE__, __LINE__, "a point of a carried triangle projects outside its window");
        }
    }
    std::printf("      triangle windows: %ld, none: %ld, carried: %ld, points outside: %ld, lanes differing: %ld\n",
                windows, none, carried, outside, differ);
    CHECK(carried > scaled(2000) / 3);
    CHECK_EQ(outside, 0);
    CHECK_EQ(differ, 0);
    CHECK(windows > scaled(1000) * kRealLanes / 3 && none > scaled(1000) * kRealLanes / 20);
}

namespace {

// Every block of `camera`'s image through the screen bins of `objects`
// (SceneBvh::intersectBlock, `reach` 0: the pixels' own points, else jittered
// within it), each pixel's ray against the objects by brute force too.
// Returns whether the scene was binned (in float, a frame of NaNs, from an
// eye 1e-6 from 1e6, has no windows: the meshes get trees); `entries`, if
// given, gets the bins' entries.
bool compareBlocks(Objects objects, const PerspectiveCamera& camera, Real reach, Rng& rng, Tally& tally,
                   std::size_t* entries = nullptr) {
    const Group group(std::move(objects));
    const PixelRect rect{0, 0, camera.width(), camera.height()};
    const ScreenView view{&camera, rect, reach, kMostBinTestsPerPixel};
    const SceneBvh bvh(group, 2, nullptr, std::nullopt, camera.frame(), &view);
    const auto rays = std::make_unique<BlockRays>();
    const auto hits = std::make_unique<BlockHits>();
    for (int y0 = 0; y0 < rect.y1; y0 += kBlockSize)
        for (int x0 = 0; x0 < rect.x1; x0 += kBlockSize) {
            rays->rect = {x0, y0, std::min(x0 + kBlockSize, rect.x1), std::min(y0 + kBlockSize, rect.y1)};
            for (int py = 0; py < kBlockPacketsY; ++py)
                for (int q = 0; q < kBlockPacketsX / 2; ++q) {
                    Real xs[2][kPacketSize], ys[2][kPacketSize];
                    const Real most = std::numeric_limits<Real>::max();
                    Real lo[2] = {most, most}, hi[2] = {-most, -most};
                    for (int p = 0; p < 2; ++p) {
                        for (int k = 0; k < kPacketSize; ++k) {
                            xs[p][k] = x0 + (2 * q + p) * kPacketWidth + k % kPacketWidth + uniform(rng, -reach, reach);
                            ys[p][k] = y0 + py * kPacketHeight + k / kPacketWidth + uniform(rng, -reach, reach);
                            lo[0] = std::min(lo[0], xs[p][k]), hi[0] = std::max(hi[0], xs[p][k]);
                            lo[1] = std::min(lo[1], ys[p][k]), hi[1] = std::max(hi[1], ys[p][k]);
                        }
                        camera.generatePacket(xs[p], ys[p], rays->pairs[py][q].packets[p]);
                    }
                    rays->pairs[py][q].region = camera.frustum(lo[0], lo[1], hi[0], hi[1]);
                }
            bvh.intersectBlock(*rays, *hits);
            for (int py = 0; py < kBlockPacketsY; ++py)
                for (int px = 0; px < kBlockPacketsX; ++px)
                    for (LaneMask rest = rays->lanesOf(px, py); rest != 0; rest &= rest - 1) {
                        const int k = std::countr_zero(rest);
                        const Ray& ray = rays->packet(px, py).rays[k];
                        Hit alone;
                        const bool expected = group.intersect(ray, alone);
                        const Hit& found = hits->packet(px, py)[k];
                        ++tally.rays;
                        tally.hits += expected;
                        if (expected != found.found() || (expected && !sameHit(alone, found)))
                            reportMismatch(tally, "a block's pixel differs from brute force: ray " + str(ray.origin) +
                                                      " " + str(ray.direction) + ": " + str(alone) + " against " +
                                                      str(found));
                    }
        }
    if (entries) *entries = bvh.binEntryCount();
    return bvh.answersBlocks();
}

}  // namespace

// Screen bins against brute force, pixel by pixel: soups from 1e-6 to 1e6 and
// up to 1e6 from the origin, with vertices placed on pixels' rays (each a
// fan of faces: rays through shared vertices and edges), seen from outside
// and from a camera among the faces (some astride or behind its plane);
// directly, twice (the second never seen), under a rotation, beside a
// sphere and a plane; at the pixels' points and jittered half a pixel.
TEST(screen_bins_match_brute_force_pixel_by_pixel) {
    Rng rng(0x5eed000c);
    Tally tally("screen bins");
    int runs = 0, binned = 0;
    for (const Real scale : {Real(1e-6), Real(1), Real(1e6)})
        for (const Real offset : {Real(0), Real(1e3), Real(1e6)})
            for (const bool inside : {false, true}) {
                const Vec3 o{offset, offset, offset};
                const Vec3 eye = inside ? o : o + Vec3{Real(0.2), Real(0.1), Real(2.5)} * scale;
                const PerspectiveCamera camera(eye, inside ? Vec3{0.1, 0.05, -1} : o - eye, {0, 1, 0},
                                               degreesToRadians(inside ? 100 : 40), 40 + pick(rng, 60),
                                               30 + pick(rng, 60));
                MeshData m = soup(rng, scaled(300), scale, offset);
                // Fans around points on pixels' rays.
                for (int n = 0; n < scaled(40); ++n) {
                    const Ray ray = camera.generateRay(pick(rng, camera.width()), pick(rng, camera.height()));
                    const Vec3 centre = ray.at(scale * uniform(rng, 0.5, 2.5));
                    const int first = static_cast<int>(m.vertices.size());
                    m.vertices.push_back(centre);
                    for (int k = 0; k < 5; ++k) m.vertices.push_back(centre + uniformVec(rng, -1, 1) * (scale * 0.05));
                    for (int k = 0; k < 5; ++k) m.faces.push_back({first, first + 1 + k, first + 1 + (k + 1) % 5});
                }
                const Mat4 turn = Mat4::translation(o) * Mat4::rotation(randomUnit(rng), uniform(rng, 0.2, 3)) *
                                  Mat4::translation(o * Real(-1));
                for (const Real reach : {Real(0), Real(0.5)}) {
                    Objects objects;
                    objects.push_back(mesh(m, 0));
                    binned += compareBlocks(std::move(objects), camera, reach, rng, tally);
                    Objects more;
                    more.push_back(std::make_unique<Sphere>(o, scale * Real(0.3), 2));
                    more.push_back(mesh(m, 1));
                    more.push_back(mesh(m, 2));
                    more.push_back(placed(turn, mesh(m, 3)));
                    more.push_back(std::make_unique<Plane>(Vec3{0, 1, 0}, offset - scale, 4));
                    binned += compareBlocks(std::move(more), camera, reach, rng, tally);
                    runs += 2;
                }
            }
    std::printf("      %d of %d scenes binned\n", binned, runs);
    CHECK_EQ(tally.mismatches, 0);
    CHECK(tally.hits > tally.rays / 5);
    if constexpr (std::is_same_v<Real, double>)
        CHECK_EQ(binned, runs);
    else
        CHECK(binned > runs / 2);
}

// Faces astride the camera plane have no window: they are listed for the
// blocks whose rays may reach them, found by the blocks' regions. Wedges
// whose part in front of the camera covers a strip of the image just across
// a block's edge, seen only by a neighbouring pixel's samples jittered half
// a pixel (the strips x in (31.1, 31.4), reached only from column 31, and
// (31.6, 31.9), only from column 32; the same across rows), directly and
// under a rotation, from 1e-6 to 1e6 in size and up to 1e6 from the origin.
// A wedge: two corners in front at the strip's ends, one behind the camera
// whose image (through the apex) lies far (1e3 focal units) down the strip's
// middle, so that the front part's image runs down the strip and off the
// screen.
TEST(screen_bins_reach_faces_astride_the_camera_plane_across_block_edges) {
    Rng rng(0x5eed000d);
    Tally tally("astride faces");
    int runs = 0, binned = 0, wrongBlocks = 0;
    for (const Real scale : {Real(1e-6), Real(1), Real(1e6)})
        for (const Real offset : {Real(0), Real(1e3), Real(1e6)})
            for (const bool turned : {false, true}) {
                const Vec3 eye = Vec3{offset, offset, offset} + uniformVec(rng, -1, 1) * scale;
                const PerspectiveCamera camera(eye, randomUnit(rng), randomUnit(rng),
                                               degreesToRadians(uniform(rng, 20, 120)), 64, 64);
                const PinholeFrame frame = camera.frame();
                // The world point of camera coordinates (a, b, c), c along w.
                const auto at = [&](Real a, Real b, Real c) { return eye + (frame.h * a + frame.u * b + frame.w * c) * scale; };
                const Real far = 1e3;
                MeshData m;
                for (const Real from : {Real(31.1), Real(31.6)}) {
                    const Real x1 = camera.focalX(from), x2 = camera.focalX(from + Real(0.3)), xm = (x1 + x2) / 2;
                    const Real y1 = camera.focalY(from), y2 = camera.focalY(from + Real(0.3)), ym = (y1 + y2) / 2;
                    const Real top = camera.focalY(-4), left = camera.focalX(-4);
                    const int v = static_cast<int>(m.vertices.size());
                    // Down a column strip (its image's far corner at (xm, top - far)), then along a row strip.
                    for (const Vec3& p : {at(x1, top, 1), at(x2, top, 1), at(-xm, far - top, -1), at(left, y1, 1),
                                          at(left, y2, 1), at(far - left, -ym, -1)})
                        m.vertices.push_back(p);
                    m.faces.push_back({v, v + 1, v + 2});
                    m.faces.push_back({v + 3, v + 4, v + 5});
                }
                Objects objects;
                if (turned) {
                    const Mat4 turn = Mat4::translation(eye) * Mat4::rotation(randomUnit(rng), uniform(rng, 0.2, 3)) *
                                      Mat4::translation(eye * Real(-1));
                    const Mat4 back = *turn.inverse();
                    for (Vec3& p : m.vertices) p = back.transformPoint(p);
                    objects.push_back(placed(turn, mesh(std::move(m), 0)));
                } else {
                    objects.push_back(mesh(std::move(m), 0));
                }
                std::size_t entries = 0;
                binned += compareBlocks(std::move(objects), camera, Real(0.5), rng, tally, &entries);
                // Each strip lies in one column (row) of the 2 x 2 blocks: its
                // wedge is listed for those two blocks (the sides of a block
                // alone do not part the others from it, the edges' planes do).
                // Not where rounding is as large as the strips' distance to a
                // block's edge: in float, or a turn about a point 1e6 away
                // (its rounding, 1e6 epsilon) of wedges 1e-6 in size.
                const bool fine = std::is_same_v<Real, double> && (!turned || offset * Real(1e-12) < scale);
                if (fine && entries != 8 && wrongBlocks++ < kPrintLimit)
                    check::fail(__FILE__, __LINE__, "the wedges are listed " + std::to_string(entries) + " times, not 8 (scale " + std::to_string(scale) + ", offset " + std::to_string(offset) + (turned ? ", turned)" : ")"));
                ++runs;
            }
    std::printf("      %d of %d scenes binned, %ld of %ld rays hit\n", binned, runs, tally.hits, tally.rays);
    CHECK_EQ(tally.mismatches, 0);
    CHECK_EQ(wrongBlocks, 0);
    // Each strip takes some 30% of its neighbouring column's (row's) samples
    // (in float, only where the scale is well above the offset's rounding).
    if constexpr (std::is_same_v<Real, double>) {
        CHECK(tally.hits > runs * 4 * 64 / 5);
        CHECK_EQ(binned, runs);
    } else {
        CHECK(tally.hits > 0);
    }
}

CHECK_MAIN()
