// The course's Phong sum, lights, traceRay and render, against hand-computed colours:
// sum over lights of lightColor * (kd max(0, N.L) + ks max(0, R.V)^shininess),
// R = 2 (N.L) N - L, V = -unit ray direction, pow(0, 0) = 1.
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <iterator>
#include <limits>
#include <string>

#include "raycast/core/power.h"
#include "raycast/scene/light.h"
#include "raycast/scene/material.h"
#include "raycast/render/renderer.h"
#include "raycast/io/scene_parser.h"
#include "render/tracing.h"
#include "unit_helpers.h"

using namespace raycast;
using unit::kTol;

namespace {

PhongMaterial material(const Vec3& kd, const Vec3& ks, Real shininess) {
    PhongMaterial m;
    m.diffuseColor = kd;
    m.specularColor = ks;
    m.shininess = shininess;
    return m;
}

Scene parseText(const std::string& text) { return SceneParser(text, "shade.txt", ".").parse(); }

}  // namespace

TEST(shade_diffuse_only) {
    // N = +z, L = (0, 0.6, 0.8): N.L = 0.8, kd * 0.8.
    const PhongMaterial m = material({0.5, 0.6, 0.7}, {0, 0, 0}, 1);
    CHECK_VEC_NEAR(m.shade({0, 0, 1}, {0, 0.6, 0.8}, {0, 0, 1}, {1, 1, 1}), Vec3(0.4, 0.48, 0.56), kTol);
    // Light colour multiplies componentwise.
    CHECK_VEC_NEAR(m.shade({0, 0, 1}, {0, 0.6, 0.8}, {0, 0, 1}, {0.5, 1, 2}), Vec3(0.2, 0.48, 1.12), kTol);
    // Light below the surface: no diffuse.
    CHECK_VEC_NEAR(m.shade({0, 0, 1}, {0, 0.6, -0.8}, {0, 0, 1}, {1, 1, 1}), Vec3(0, 0, 0), kTol);
}

TEST(shade_specular_lobe) {
    // N = +z, L = (0, 0.6, 0.8): R = 1.6 N - L = (0, -0.6, 0.8); V = +z: R.V = 0.8.
    const PhongMaterial m = material({0, 0, 0}, {1, 1, 1}, 2);
    CHECK_VEC_NEAR(m.shade({0, 0, 1}, {0, 0.6, 0.8}, {0, 0, 1}, {0.5, 1, 2}), Vec3(0.32, 0.64, 1.28), kTol);
    // Viewer exactly along R: R.V = 1.
    const Vec3 onR{0, -0.6, 0.8};
    CHECK_VEC_NEAR(m.shade({0, 0, 1}, {0, 0.6, 0.8}, onR, {1, 1, 1}), Vec3(1, 1, 1), kTol);
    // Shininess 10: 0.8^10 = 0.1073741824.
    const PhongMaterial s10 = material({0, 0, 0}, {0.5, 0.5, 0.5}, 10);
    CHECK_VEC_NEAR(s10.shade({0, 0, 1}, {0, 0.6, 0.8}, {0, 0, 1}, {1, 1, 1}),
                   Vec3(0.0536870912, 0.0536870912, 0.0536870912), kTol);
    // R.V < 0 contributes nothing (shininess > 0).
    CHECK_VEC_NEAR(m.shade({0, 0, 1}, {0, 0.6, 0.8}, {0, 0.6, -0.8}, {1, 1, 1}), Vec3(0, 0, 0), kTol);
}

TEST(shade_specular_not_gated_by_n_dot_l) {
    // N = +z, L = (0, 0.6, -0.8) (behind): N.L = -0.8, no diffuse;
    // R = -1.6 N - L = (0, -0.6, -0.8); a viewer along R sees R.V = 1.
    const PhongMaterial m = material({1, 1, 1}, {0.25, 0.5, 1}, 3);
    CHECK_VEC_NEAR(m.shade({0, 0, 1}, {0, 0.6, -0.8}, {0, -0.6, -0.8}, {1, 1, 1}), Vec3(0.25, 0.5, 1), kTol);
}

TEST(shade_pow_zero_zero_is_one) {
    // Shininess 0: the specular term is ks whatever R.V, even when max(0, R.V) = 0.
    const PhongMaterial m = material({0.1, 0.2, 0.3}, {0.4, 0.4, 0.4}, 0);
    // N = L = +z, V = +x: R = +z, R.V = 0: pow(0, 0) = 1. Diffuse N.L = 1.
    CHECK_VEC_NEAR(m.shade({0, 0, 1}, {0, 0, 1}, {1, 0, 0}, {1, 1, 1}), Vec3(0.5, 0.6, 0.7), kTol);
    // V = -z: R.V = -1, clamped to 0, and still pow(0, 0) = 1.
    CHECK_VEC_NEAR(m.shade({0, 0, 1}, {0, 0, 1}, {0, 0, -1}, {1, 1, 1}), Vec3(0.5, 0.6, 0.7), kTol);
}

namespace {

// The full formula, as terms() gives its factors, summed from +0 as a pixel's
// lights are (where +0 and -0 agree).
Vec3 fullFormula(const PhongMaterial& m, const Vec3& n, const Vec3& l, const Vec3& v, const Vec3& light) {
    const PhongTerms t = m.terms(n, l, v);
    return Vec3{} + light * (m.diffuseColor * t.diffuse + m.specularColor * t.specular);
}

bool sameValue(Real a, Real b) { return a == b || (std::isnan(a) && std::isnan(b)); }
// The same bits, or both NaN.
bool samePower(Real a, Real b) { return std::memcmp(&a, &b, sizeof a) == 0 || (std::isnan(a) && std::isnan(b)); }

}  // namespace

TEST(shade_leaves_out_only_specular_terms_that_are_zero) {
    // shade() skips the pow where the term is 0 for certain; every other case
    // (a cosine above 1 under a huge shininess gives pow = inf, and 0 * inf a
    // NaN) must come out as the full formula's, bit for bit.
    const Vec3 n{0, 0, 1}, l{0, 0.6, 0.8}, light{0.9, 1, 1.1};
    const Vec3 viewers[] = {{0, 0, 1}, {0, -0.6, 0.8}, Vec3(0, -0.6, 0.8) * Real(1.001), {0, 0.6, -0.8}, {1, 0, 0},
                            {0.3, -0.5, 0.81}};
    const Vec3 speculars[] = {{0, 0, 0}, {-0.0, 0, 0}, {0.5, 0, 0}, {-1, 1, 0.25}};
    const Real shininesses[] = {0, 0.5, 1, 20, 1e12, -2};
    const Vec3 diffuses[] = {{0.2, 0.4, 0.6}, {-0.5, 0, 1}};
    int cases = 0, nans = 0;
    for (const Vec3& kd : diffuses)
        for (const Vec3& ks : speculars)
            for (const Real s : shininesses)
                for (const Vec3& v : viewers) {
                    const PhongMaterial m = material(kd, ks, s);
                    const Vec3 want = fullFormula(m, n, l, v, light), got = Vec3{} + m.shade(n, l, v, light);
                    CHECK(sameValue(got.x, want.x) && sameValue(got.y, want.y) && sameValue(got.z, want.z));
                    nans += std::isnan(want.x);
                    ++cases;
                }
    CHECK(cases == 288);
    CHECK(nans > 0);  // the case that must not be skipped is among them
}

TEST(specular_power_is_pow_bit_for_bit) {
    // powerIn squares whole exponents in double-double and calls pow only
    // near a tie; every lane, and the one-ray overload, must still give
    // pow's bits: random cosines near 0, near 1 and in between under
    // exponents up to 4096, and the edges of the squared path (powers of
    // two, 1 and just above, bases whose power underflows, exponents not
    // whole, out of range, NaN and inf).
    std::uint64_t state = 12345;
    const auto next = [&state] {
        state = state * 6364136223846793005ull + 1442695040888963407ull;
        return state >> 11;
    };
    const auto uniform = [&next] { return Real(next()) * Real(0x1p-53); };
    const Real edges[] = {0, -0.0, 1, Real(0.5), Real(0.25), std::nextafter(Real(1), Real(2)),
                          Real(1) + Real(0x1p-20), Real(1) + Real(0x1p-19), Real(1e-10), Real(1e-300),
                          Real(0x1p-100), -Real(0.5), 2, std::numeric_limits<Real>::infinity(),
                          std::numeric_limits<Real>::quiet_NaN(), std::numeric_limits<Real>::denorm_min()};
    const Real edgeExponents[] = {0, Real(0.5), 1, 2, Real(2.5), 9, 20, Real(20.125), 4096, 4097, Real(1e12), -2,
                                  -Real(0x1p52) - 1, -Real(1e300),
                                  std::numeric_limits<Real>::infinity(), std::numeric_limits<Real>::quiet_NaN()};
    int differ = 0;
    for (int round = 0; round < 40000; ++round) {
        RealLanes base, exponent;
        for (int l = 0; l < kRealLanes; ++l) {
            const int kind = int(next() % 4);
            const Real u = uniform();
            base[l] = kind == 0 ? u : kind == 1 ? 1 - u * Real(1e-3) : kind == 2 ? 1 - u * Real(1e-7) : std::sqrt(u);
            exponent[l] = Real(1 + next() % (next() % 8 == 0 ? 4096 : 200));
            if (round % 16 == 0) {
                base[l] = edges[next() % std::size(edges)];
                exponent[l] = edgeExponents[next() % std::size(edgeExponents)];
            }
        }
        const unsigned used = round % 5 == 0 ? unsigned(next()) & ((1u << kRealLanes) - 1) : (1u << kRealLanes) - 1;
        const RealLanes power = powerIn(used, base, exponent);
        for (int l = 0; l < kRealLanes; ++l) {
            const Real pow = std::pow(base[l], exponent[l]);
            differ += !samePower(power[l], (used >> l) & 1u ? pow : 0) ||
                      !samePower(powerIn(1u, base[l], exponent[l]), pow);
        }
    }
    CHECK_EQ(differ, 0);
}

namespace {

// Hits made up from a ray's bits alone, the same for it in a packet and
// alone: a quarter missed, the rest at some t with some normal (unit, tiny,
// huge, zero or backwards) and one of `materials` materials.
class MadeUpHits final : public Object3D {
public:
    explicit MadeUpHits(int materials) : materials_(materials) {}
    bool intersect(const Ray& ray, Hit& hit) const override {
        std::uint64_t h = std::bit_cast<std::uint64_t>(double(ray.direction.x)) * 0x9E3779B97F4A7C15ull ^
                          std::bit_cast<std::uint64_t>(double(ray.direction.y));
        h ^= h >> 29;
        const auto take = [&h](int n) { const int v = int(h % unsigned(n)); h /= unsigned(n); return v; };
        if (take(4) == 0) return false;
        const Real ts[] = {0, Real(1e-3), 1, 7, Real(1e6)};
        const Vec3 normals[] = {{0, 0, 1}, {0.6, 0, 0.8}, {0, -1, 0}, {Real(1e-30), 0, 0}, {0, 0, 0},
                                normalize(ray.direction), -normalize(ray.direction), {3, 4, 12}};
        hit.t = ts[take(5)];
        hit.normal = normals[take(8)];
        hit.material = take(materials_);
        return true;
    }
    void handOver(PrimitiveSink&) const override {}
    const char* kind() const override { return "MadeUpHits"; }

private:
    int materials_;
};

bool sameBits(const Vec3& a, const Vec3& b) { return std::memcmp(&a, &b, sizeof a) == 0; }

}  // namespace

TEST(packet_shading_gives_every_lane_the_bits_of_one_ray) {
    // The renderer shades a register of lanes at once; each lane must get
    // what shade() gives its ray alone: materials that skip the pow and that
    // need it (a NaN among them), a point light at the camera (t = 0 puts
    // the point on it), misses, lanes out of use.
    const std::string text =
        "PerspectiveCamera { center 0.5 1 3 direction 0 -0.2 -1 up 0 1 0 angle 60 width 64 height 48 }\n"
        "Lights { numLights 3\n"
        "  DirectionalLight { direction -0.5 -0.5 -1 color 0.6 0.6 0.6 }\n"
        "  PointLight { position 0.5 1 3 color 0.7 0.7 0.5 }\n"
        "  PointLight { position -2 5 1 color 0.3 0.2 0.1 }\n"
        "}\n"
        "Background { color 0.1 0.2 0.3 }\n"
        "Materials { numMaterials 6\n"
        "  PhongMaterial { diffuseColor 0.6 0.6 0.6 specularColor 0.4 0.4 0.4 shininess 20 }\n"
        "  PhongMaterial { diffuseColor 0.3 0.4 0.5 }\n"
        "  PhongMaterial { diffuseColor 0.1 0.2 0.3 specularColor 0.4 0.4 0.4 shininess 0 }\n"
        "  PhongMaterial { diffuseColor -0.5 0 1 specularColor -1 0 0.25 shininess 1e12 }\n"
        "  PhongMaterial { diffuseColor 0.2 0.4 0.6 specularColor 0.5 0 0 shininess 3 }\n"
        "  PhongMaterial { diffuseColor 0.9 0.1 0.1 specularColor 0 0 0 shininess 0.5 }\n"
        "}\n"
        "Group { numObjects 1 MaterialIndex 0 Sphere { center 0 0 0 radius 1 } }\n";
    const Scene scene = parseText(text);
    const MadeUpHits objects(static_cast<int>(scene.materials.size()));
    const PairShader shader(scene, objects);
    int lanesChecked = 0, hitsChecked = 0, nans = 0;
    for (int round = 0; round < 64; ++round) {
        PairPoints points;
        for (int p = 0; p < 2; ++p)
            for (int k = 0; k < kPacketSize; ++k)
                points.x[p][k] = Real(0.37) * (round * 31 + p * 17 + k * 5) - 3, points.y[p][k] = Real(0.59) * k;
        const LaneMask all = kPacketSize >= 32 ? ~0u : (1u << kPacketSize) - 1;
        const PairLanes lanes = {all & ~(1u << (round % kPacketSize)), round % 3 == 0 ? 0u : all};
        PacketPairHits hits{};
        PairColours colours{};
        shader.trace<2>(points, lanes, hits, colours);
        for (int p = 0; p < 2; ++p)
            for (LaneMask rest = lanes[p]; rest != 0; rest &= rest - 1) {
                const int k = std::countr_zero(rest);
                const Ray ray = scene.camera.generateRay(points.x[p][k], points.y[p][k]);
                Hit hit;
                const Vec3 alone = objects.intersect(ray, hit) ? shader.shade(ray, hit) : scene.background;
                CHECK(sameBits(colours[p][k], alone));
                ++lanesChecked;
                hitsChecked += hit.found();
                nans += std::isnan(alone.x) || std::isnan(alone.y) || std::isnan(alone.z);
            }
    }
    CHECK(lanesChecked > 64 * kPacketSize);
    CHECK(hitsChecked > lanesChecked / 2 && hitsChecked < lanesChecked);
    CHECK(nans > 0);
}

TEST(lights_point_toward_the_light) {
    const DirectionalLight d({0, -2, 0}, {1, 1, 1});  // travels down
    CHECK_VEC_NEAR(d.directionFrom({3, 4, 5}), Vec3(0, 1, 0), kTol);
    const DirectionalLight oblique({-3, 0, -4}, {1, 1, 1});
    CHECK_VEC_NEAR(oblique.directionFrom({0, 0, 0}), Vec3(0.6, 0, 0.8), kTol);
    const PointLight p({0, 3, 4}, {0.5, 0.5, 0.5});
    CHECK_VEC_NEAR(p.directionFrom({0, 0, 0}), Vec3(0, 0.6, 0.8), kTol);
    CHECK_VEC_NEAR(p.directionFrom({3, 3, 0}), Vec3(-0.6, 0, 0.8), kTol);
    // A point at the light has no direction to it, and gets no light.
    CHECK(p.directionFrom({0, 3, 4}) == Vec3(0, 0, 0));
    CHECK(p.directionFrom(Vec3Lanes(Vec3{0, 3, 4})).lane(kRealLanes - 1) == Vec3(0, 0, 0));
    CHECK(p.color() == Vec3(0.5, 0.5, 0.5));
    // A light whose d . d leaves the normal range, far or near: the same unit
    // direction, for one point and for lanes of them.
    for (const Real scale : {Real(1e-30), Real(1e30)}) {
        const Real far = scale * scale * scale * scale * scale;  // 1e-150, 1e150 (0 and inf in float)
        if (!(far > 0) || !std::isfinite(far)) continue;
        for (const Real k : {far, far * Real(1e8), far * Real(1e-8)}) {
            const PointLight distant({0, 3 * k, 4 * k}, {1, 1, 1});
            CHECK_VEC_NEAR(distant.directionFrom({0, 0, 0}), Vec3(0, 0.6, 0.8), kTol);
            CHECK_VEC_NEAR(distant.directionFrom(Vec3Lanes(Vec3{0, 0, 0})).lane(0), Vec3(0, 0.6, 0.8), kTol);
        }
    }
}

TEST(trace_ray_sums_lights) {
    // Camera ray from (0,0,10) along -z meets the unit sphere at (0,0,1): N = V = +z.
    // Directional (0,0,-1), colour 0.8: L = +z, N.L = 1, R = +z, R.V = 1:
    //   0.8 * (kd + ks) = 0.8 * ((0.5,0.25,0.125) + 0.25) = (0.6, 0.4, 0.3).
    // Point light at (0,3,5): L = (0,3,4)/5, N.L = 0.8, R = (0,-0.6,0.8), R.V = 0.8:
    //   kd * 0.8 + ks * 0.8^10 = (0.4, 0.2, 0.1) + 0.25 * 0.1073741824.
    const std::string text =
        "PerspectiveCamera { center 0 0 10 direction 0 0 -1 up 0 1 0 angle 30 width 8 height 8 }\n"
        "Lights { numLights 2\n"
        "  DirectionalLight { direction 0 0 -1 color 0.8 0.8 0.8 }\n"
        "  PointLight { position 0 3 5 color 1 1 1 }\n"
        "}\n"
        "Background { color 0.1 0.2 0.3 }\n"
        "Materials { numMaterials 1\n"
        "  PhongMaterial { diffuseColor 0.5 0.25 0.125 specularColor 0.25 0.25 0.25 shininess 10 }\n"
        "}\n"
        "Group { numObjects 1 MaterialIndex 0 Sphere { center 0 0 0 radius 1 } }\n";
    const Scene s = parseText(text);
    const Real spec = Real(0.25 * 0.1073741824);
    const Vec3 expected{1.0 + spec, 0.6 + spec, 0.4 + spec};
    CHECK_VEC_NEAR(traceRay(s, *s.group, {{0, 0, 10}, {0, 0, -1}}), expected, kTol);
    // The viewer direction is the unit ray direction even for a long ray.
    CHECK_VEC_NEAR(traceRay(s, *s.group, {{0, 0, 10}, {0, 0, -7}}), expected, kTol);
    // A miss returns the background.
    CHECK_VEC_NEAR(traceRay(s, *s.group, {{0, 0, 10}, {0, 1, 0}}), Vec3(0.1, 0.2, 0.3), kTol);
}

TEST(trace_ray_without_lights_is_black_and_default_background_grey) {
    const std::string text =
        "PerspectiveCamera { center 0 0 10 direction 0 0 -1 up 0 1 0 angle 30 width 8 height 8 }\n"
        "Materials { numMaterials 1 Material { diffuseColor 1 1 1 } }\n"
        "Group { numObjects 1 MaterialIndex 0 Sphere { center 0 0 0 radius 1 } }\n";
    const Scene s = parseText(text);
    CHECK_VEC_NEAR(traceRay(s, *s.group, {{0, 0, 10}, {0, 0, -1}}), Vec3(0, 0, 0), kTol);
    CHECK_VEC_NEAR(traceRay(s, *s.group, {{0, 0, 10}, {0, 0, 1}}), Vec3(0.5, 0.5, 0.5), kTol);
}

TEST(trace_ray_no_shadows) {
    // The light travels along -x; the sphere at (3,0,0) lies between it and the
    // point (1,0,0) of the sphere at the origin, yet (no shadows) that point is lit.
    const std::string text =
        "PerspectiveCamera { center 0 0 10 direction 0 0 -1 up 0 1 0 angle 30 width 8 height 8 }\n"
        "Lights { numLights 1 DirectionalLight { direction -1 0 0 color 1 1 1 } }\n"
        "Materials { numMaterials 1 Material { diffuseColor 0.5 0.5 0.5 } }\n"
        "Group { numObjects 2 MaterialIndex 0\n"
        "  Sphere { center 0 0 0 radius 1 }\n"
        "  Sphere { center 3 0 0 radius 1 }\n"
        "}\n";
    const Scene s = parseText(text);
    // From (1.5,0,5) along (-0.5,0,-5): x^2 + z^2 = 1 first at t = 1 (roots 1 and
    // 52.5/50.5), the point (1,0,0) with N = +x = L: colour kd = 0.5. On the way
    // x stays in [1, 1.5], more than 1 from (3,0,0): the other sphere is not hit.
    const Ray r{{1.5, 0, 5}, {-0.5, 0, -5}};
    CHECK_VEC_NEAR(traceRay(s, *s.group, r), Vec3(0.5, 0.5, 0.5), kTol);
}

TEST(render_puts_the_bottom_row_first) {
    // 4x4, 90 degrees, camera at the origin looking -z: pixel (2,0) looks along
    // (0,-1,-1)/sqrt 2 and meets the sphere at (0,-5,-5), radius 0.5, head on:
    // N = V = L = (0,1,1)/sqrt 2, colour kd + ks = (0.2, 0.4, 0.6).
    // The neighbours (1,0), (3,0), (2,1) pass at a distance over 2 from its centre.
    const std::string text =
        "PerspectiveCamera { center 0 0 0 direction 0 0 -1 up 0 1 0 angle 90 width 4 height 4 }\n"
        "Lights { numLights 1 DirectionalLight { direction 0 -1 -1 color 1 1 1 } }\n"
        "Background { color 0 0 0 }\n"
        "Materials { numMaterials 1 PhongMaterial { diffuseColor 0.2 0.3 0.4 specularColor 0 0.1 0.2 "
        "shininess 5 } }\n"
        "Group { numObjects 1 MaterialIndex 0 Sphere { center 0 -5 -5 radius 0.5 } }\n";
    const Scene s = parseText(text);
    const Image img = render(s, *s.group, RenderOptions{});
    CHECK_EQ(img.width, 4);
    CHECK_EQ(img.height, 4);
    CHECK_VEC_NEAR(img.at(2, 0), Vec3(0.2, 0.4, 0.6), kTol);
    int lit = 0;
    for (int j = 0; j < 4; ++j)
        for (int i = 0; i < 4; ++i)
            if (!(img.at(i, j) == Vec3(0, 0, 0))) ++lit;
    CHECK_EQ(lit, 1);
}

CHECK_MAIN()
