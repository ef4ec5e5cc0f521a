// Ray/primitive intersection: Sphere, Plane, Triangle, Mesh, Group, Transform.
// Every expected t, point and normal is derived by hand in the comments.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <memory>
#include <vector>

#include "raycast/scene/group.h"
#include "raycast/core/mat4.h"
#include "raycast/scene/mesh.h"
#include "raycast/scene/plane.h"
#include "raycast/scene/sphere.h"
#include "raycast/scene/transform.h"
#include "raycast/scene/triangle.h"
#include "unit_helpers.h"

using namespace raycast;
using unit::kTiny;
using unit::kTol;

namespace {

Ray ray(const Vec3& o, const Vec3& d) { return {o, d}; }

// An object placed by the matrix M (object to world), as the parser builds it.
std::unique_ptr<Object3D> placed(const Mat4& objectToWorld, std::unique_ptr<Object3D> child) {
    return std::make_unique<Transform>(objectToWorld, *objectToWorld.inverse(), std::move(child));
}

std::unique_ptr<Object3D> unitSphere(int material = 0) { return std::make_unique<Sphere>(Vec3{0, 0, 0}, 1, material); }

}  // namespace

// ---------------------------------------------------------------- Sphere

TEST(sphere_hit_from_outside) {
    const Sphere s({0, 0, 0}, 1, 3);
    Hit h;
    CHECK(s.intersect(ray({0, 0, 5}, {0, 0, -1}), h));
    // Enters at z = 1: t = 5 - 1.
    CHECK_NEAR(h.t, 4, kTol);
    CHECK_VEC_NEAR(h.normal, Vec3(0, 0, 1), kTol);
    CHECK_EQ(h.material, 3);
    CHECK(h.found());
}

TEST(sphere_hit_off_centre_with_radius_two) {
    // Centre (1,2,3), radius 2; the ray x = 2.2, y = 2 runs down z.
    // (1.2)^2 + dz^2 = 4 -> dz = 1.6, so it enters at z = 4.6: t = 10 - 4.6 = 5.4,
    // outward normal (1.2, 0, 1.6) / 2 = (0.6, 0, 0.8).
    const Sphere s({1, 2, 3}, 2, 0);
    Hit h;
    CHECK(s.intersect(ray({2.2, 2, 10}, {0, 0, -1}), h));
    CHECK_NEAR(h.t, 5.4, kTol);
    CHECK_VEC_NEAR(h.normal, Vec3(0.6, 0, 0.8), kTol);
    CHECK_NEAR(length(h.normal), 1, kTol);
}

TEST(sphere_t_is_in_units_of_a_non_unit_direction) {
    // Same geometry with a direction of length 2: t halves to 2.7.
    const Sphere s({1, 2, 3}, 2, 0);
    Hit h;
    CHECK(s.intersect(ray({2.2, 2, 10}, {0, 0, -2}), h));
    CHECK_NEAR(h.t, 2.7, kTol);
    CHECK_VEC_NEAR(h.normal, Vec3(0.6, 0, 0.8), kTol);
}

TEST(sphere_ray_from_inside_hits_the_far_side_with_outward_normal) {
    const Sphere s({0, 0, 0}, 1, 0);
    Hit h;
    // From (0.5,0,0) going -x: the roots are t = -0.5 and t = 1.5; the hit is (-1,0,0).
    CHECK(s.intersect(ray({0.5, 0, 0}, {-1, 0, 0}), h));
    CHECK_NEAR(h.t, 1.5, kTol);
    CHECK_VEC_NEAR(h.normal, Vec3(-1, 0, 0), kTol);
    // From the centre going +y: t = 1 at (0,1,0), normal still outward.
    Hit g;
    CHECK(s.intersect(ray({0, 0, 0}, {0, 1, 0}), g));
    CHECK_NEAR(g.t, 1, kTol);
    CHECK_VEC_NEAR(g.normal, Vec3(0, 1, 0), kTol);
}

TEST(sphere_tangent_ray_counts_as_a_hit) {
    // Radius 2 at the origin; the line y = 2, z = 0 touches it at (0,2,0):
    // the distance from the centre to the line is exactly the radius.
    const Sphere s({0, 0, 0}, 2, 1);
    Hit h;
    CHECK(s.intersect(ray({-5, 2, 0}, {1, 0, 0}), h));
    CHECK_NEAR(h.t, 5, kTol);
    CHECK_VEC_NEAR(h.normal, Vec3(0, 1, 0), kTol);
    // Unit sphere, the line x = 1, y = 0 touches at (1,0,0): t = 5.
    const Sphere u({0, 0, 0}, 1, 0);
    Hit g;
    CHECK(u.intersect(ray({1, 0, 5}, {0, 0, -1}), g));
    CHECK_NEAR(g.t, 5, kTol);
    CHECK_VEC_NEAR(g.normal, Vec3(1, 0, 0), kTol);
}

TEST(sphere_ray_just_missing) {
    const Sphere s({0, 0, 0}, 2, 0);
    Hit h;
    CHECK(!s.intersect(ray({-5, 2 + 4 * kTiny, 0}, {1, 0, 0}), h));
    CHECK(!h.found());
    const Sphere u({0, 0, 0}, 1, 0);
    CHECK(!u.intersect(ray({1 + 2 * kTiny, 0, 5}, {0, 0, -1}), h));
    CHECK(!h.found());
    // Far off.
    CHECK(!u.intersect(ray({3, 3, 5}, {0, 0, -1}), h));
}

TEST(sphere_behind_the_ray_is_not_hit) {
    const Sphere s({0, 0, 0}, 1, 0);
    Hit h;
    CHECK(!s.intersect(ray({0, 0, 5}, {0, 0, 1}), h));
    CHECK(!h.found());
    CHECK(std::isinf(h.t));
}

TEST(sphere_needs_t_strictly_positive) {
    const Sphere s({0, 0, 0}, 1, 0);
    Hit h;
    // Starting on the surface and leaving: roots t = 0 and t = -2, no hit.
    CHECK(!s.intersect(ray({1, 0, 0}, {1, 0, 0}), h));
    // Starting on the surface and going in: roots 0 and 2, the hit is at t = 2.
    CHECK(s.intersect(ray({1, 0, 0}, {-1, 0, 0}), h));
    CHECK_NEAR(h.t, 2, kTol);
    CHECK_VEC_NEAR(h.normal, Vec3(-1, 0, 0), kTol);
}

TEST(sphere_respects_the_hit_bound) {
    const Sphere s({0, 0, 0}, 1, 5);  // hit at t = 4 from (0,0,5)
    Hit h;
    h.t = 3.5;
    h.normal = {1, 0, 0};
    h.material = 2;
    CHECK(!s.intersect(ray({0, 0, 5}, {0, 0, -1}), h));
    CHECK_EQ(h.t, Real(3.5));
    CHECK(h.normal == Vec3(1, 0, 0));
    CHECK_EQ(h.material, 2);
    // A bound equal to the hit's t is not beaten: only strictly nearer hits count.
    h.t = 4;
    CHECK(!s.intersect(ray({0, 0, 5}, {0, 0, -1}), h));
    CHECK_EQ(h.material, 2);
    // A farther bound is beaten.
    h.t = 4.5;
    CHECK(s.intersect(ray({0, 0, 5}, {0, 0, -1}), h));
    CHECK_NEAR(h.t, 4, kTol);
    CHECK_EQ(h.material, 5);
}

TEST(sphere_normal_is_unit_length_seen_from_afar) {
    // From 1e12 radii away the hit point carries an error of about 1e-4 radii,
    // so (p - c) / r is off unit length by as much; the normal is normalized.
    for (const Real distance : {Real(1e6), Real(1e9), Real(1e12)}) {
        const Sphere s({0, 0, 0}, 1, 0);
        Hit h;
        CHECK(s.intersect(ray({0.3, 0.2, distance}, {0, 0, -1}), h));
        const Real length = std::sqrt(dot(h.normal, h.normal));
        CHECK_NEAR(length, 1, 4 * std::numeric_limits<Real>::epsilon());
    }
}

TEST(sphere_lanes_give_the_bits_of_single_rays) {
    // Sphere::intersectPacket tests a register of rays at once; each lane must
    // get exactly the Hit (t and normal, bit for bit) that intersect() gives
    // its ray alone: tangent rays, origins on the surface and inside, b = +0
    // and -0 (the root's sign comes from b's), zero and tiny directions, huge
    // distances, a bound that cuts between the two roots.
    const Sphere s({0.25, -0.5, 1}, Real(0.75), 3);
    const Vec3 c{0.25, -0.5, 1};
    const std::vector<Ray> rays = {
        ray({0.25, -0.5, 5}, {0, 0, -1}),          ray({1, -0.5, 5}, {0, 0, -1}),  // through, tangent
        ray(c + Vec3{0.75, 0, 0}, {-1, 0, 0}),     ray(c + Vec3{0.75, 0, 0}, {1, 0, 0}),  // on the surface
        ray(c, {0.3, 0.4, 0.5}),                   ray(c + Vec3{0, 2, 0}, {1, 0, 0}),  // inside; b = +0
        ray(c + Vec3{0, -0.5, 0}, {-1, 0, -0.0}),  ray(c + Vec3{0, 0.5, 0}, {-0.0, -0.0, 1}),  // b = -0
        ray({0.25, -0.5, 5}, {0, 0, 0}),           ray({0.25, -0.5, 5}, {0, 1e-300 * kTiny, -1e-300 * kTiny}),
        ray({1e15, 3e14, -2e15}, {-1e15, -3e14, 2e15}), ray({0.2, -0.4, -4}, {0.01, -0.02, 1}),
        ray({-3, -2, -1}, {1, 0.5, 0.7}),          ray({0.25, -0.5, 5}, {0, 1e-9, -1}),
        ray({0.9, 0.1, 1.2}, {-0.6, -0.5, -0.1}),  ray({0.25, 0.25, 1}, {0, -1, 0}),
    };
    std::vector<Ray> all = rays;  // and rays through the sphere's neighbourhood
    std::uint64_t state = 7;
    const auto next = [&state] {  // a fixed stream of values in [-1, 1)
        state = state * 6364136223846793005ull + 1442695040888963407ull;
        return Real(double(state >> 11) * 0x1p-52 - 1);
    };
    while (all.size() < 4 * kPacketSize) all.push_back(ray(c + Vec3{next(), next(), next()} * 2, {next(), next(), next()}));
    const Real bounds[] = {std::numeric_limits<Real>::infinity(), Real(4.5), Real(0.5)};
    int hits = 0;
    // Pairs of packets over `all`, a ray per lane; lanes past the end unused.
    for (const Real bound : bounds)
        for (std::size_t from = 0; from < all.size(); from += 2 * kPacketSize) {
            PacketPair pair{};
            PacketPairHits packetHits;
            PairLanes lanes{};
            const std::size_t to = std::min(all.size(), from + 2 * kPacketSize);
            const auto laneOf = [from](std::size_t k, int& p, int& l) {
                p = int((k - from) / kPacketSize);
                l = int((k - from) % kPacketSize);
            };
            for (std::size_t k = from; k < to; ++k) {
                int p, l;
                laneOf(k, p, l);
                pair.packets[p].rays[l] = all[k];
                packetHits[p][l].t = bound;
                lanes[p] |= 1u << l;
            }
            const PairLanes found = s.intersectPacket(pair, lanes, packetHits);
            for (std::size_t k = from; k < to; ++k) {
                int p, l;
                laneOf(k, p, l);
                Hit alone;
                alone.t = bound;
                const bool expected = s.intersect(all[k], alone);
                CHECK_EQ(bool((found[p] >> l) & 1u), expected);
                if (!expected) continue;
                ++hits;
                const Hit& got = packetHits[p][l];
                CHECK(std::memcmp(&got.t, &alone.t, sizeof(Real)) == 0);
                CHECK(std::memcmp(&got.normal, &alone.normal, sizeof(Vec3)) == 0);
                CHECK_EQ(got.material, 3);
            }
        }
    CHECK(hits >= 20);
}

// ---------------------------------------------------------------- Group

TEST(group_keeps_the_nearest_hit_whatever_the_order) {
    // Along -z from (0,0,10): the sphere at z = 0 is entered at t = 9, the
    // one at z = -5 at t = 14.
    for (int order = 0; order < 2; ++order) {
        std::vector<std::unique_ptr<Object3D>> objects;
        auto nearS = std::make_unique<Sphere>(Vec3{0, 0, 0}, 1, 1);
        auto farS = std::make_unique<Sphere>(Vec3{0, 0, -5}, 1, 2);
        if (order == 0) {
            objects.push_back(std::move(nearS));
            objects.push_back(std::move(farS));
        } else {
            objects.push_back(std::move(farS));
            objects.push_back(std::move(nearS));
        }
        const Group g(std::move(objects));
        Hit h;
        CHECK(g.intersect(ray({0, 0, 10}, {0, 0, -1}), h));
        CHECK_NEAR(h.t, 9, kTol);
        CHECK_EQ(h.material, 1);
    }
}

TEST(group_empty_and_missed) {
    const Group empty({});
    Hit h;
    CHECK(!empty.intersect(ray({0, 0, 0}, {0, 0, -1}), h));
    CHECK(!h.found());
    std::vector<std::unique_ptr<Object3D>> objects;
    objects.push_back(std::make_unique<Sphere>(Vec3{0, 0, 0}, 1, 0));
    const Group g(std::move(objects));
    CHECK(!g.intersect(ray({0, 5, 10}, {0, 0, -1}), h));
    CHECK(!h.found());
}

// ---------------------------------------------------------------- Plane

TEST(plane_regular_hit) {
    const Plane p({0, 1, 0}, 0, 4);  // y = 0
    Hit h;
    CHECK(p.intersect(ray({0, 5, 0}, {0, -1, 0}), h));
    CHECK_NEAR(h.t, 5, kTol);
    CHECK_VEC_NEAR(h.normal, Vec3(0, 1, 0), kTol);
    CHECK_EQ(h.material, 4);
    // Oblique, non-unit direction: y = 4 - 2t = 0 at t = 2, at the point (6,0,0).
    Hit g;
    const Ray r = ray({0, 4, 0}, {3, -2, 0});
    CHECK(p.intersect(r, g));
    CHECK_NEAR(g.t, 2, kTol);
    CHECK_VEC_NEAR(r.at(g.t), Vec3(6, 0, 0), kTol);
}

TEST(plane_parallel_ray_misses) {
    const Plane p({0, 1, 0}, 0, 0);
    Hit h;
    CHECK(!p.intersect(ray({0, 5, 0}, {1, 0, 0}), h));
    CHECK(!p.intersect(ray({0, 5, 0}, {0, 0, -3}), h));
    // A ray lying in the plane is parallel too.
    CHECK(!p.intersect(ray({0, 0, 0}, {1, 0, 1}), h));
    CHECK(!h.found());
}

TEST(plane_behind_the_ray_is_not_hit) {
    const Plane p({0, 1, 0}, 0, 0);
    Hit h;
    CHECK(!p.intersect(ray({0, 5, 0}, {0, 1, 0}), h));  // t = -5
    CHECK(!p.intersect(ray({0, 0, 0}, {0, -1, 0}), h));  // t = 0: not strictly positive
    CHECK(!h.found());
}

TEST(plane_non_unit_normal_is_taken_as_written) {
    // normal 0 2 0 offset 4: 2y = 4, the plane y = 2 (not y = 4).
    const Plane p({0, 2, 0}, 4, 0);
    Hit h;
    CHECK(p.intersect(ray({0, 10, 0}, {0, -1, 0}), h));
    CHECK_NEAR(h.t, 8, kTol);
    CHECK_VEC_NEAR(h.normal, Vec3(0, 1, 0), kTol);
    // normal 1 1 0 offset 2: x + y = 2; along +x from the origin, t = 2
    // (not 2 sqrt 2), unit normal (1,1,0)/sqrt 2.
    const Plane q({1, 1, 0}, 2, 0);
    Hit g;
    CHECK(q.intersect(ray({0, 0, 0}, {1, 0, 0}), g));
    CHECK_NEAR(g.t, 2, kTol);
    CHECK_VEC_NEAR(g.normal, Vec3(1 / std::sqrt(2.0), 1 / std::sqrt(2.0), 0), kTol);
}

TEST(plane_normal_not_flipped_from_behind) {
    const Plane p({0, 1, 0}, 0, 0);
    Hit h;
    CHECK(p.intersect(ray({0, -3, 0}, {0, 1, 0}), h));
    CHECK_NEAR(h.t, 3, kTol);
    CHECK_VEC_NEAR(h.normal, Vec3(0, 1, 0), kTol);
    // Negative offset with a scaled normal: 0 0 -3 offset 6 is z = -2, normal (0,0,-1),
    // hit from the +z side (the side it does not face).
    const Plane q({0, 0, -3}, 6, 0);
    Hit g;
    CHECK(q.intersect(ray({0, 0, 5}, {0, 0, -1}), g));
    CHECK_NEAR(g.t, 7, kTol);
    CHECK_VEC_NEAR(g.normal, Vec3(0, 0, -1), kTol);
}

TEST(plane_respects_the_hit_bound) {
    const Plane p({0, 1, 0}, 0, 1);
    Hit h;
    h.t = 2;
    h.material = 9;
    CHECK(!p.intersect(ray({0, 5, 0}, {0, -1, 0}), h));
    CHECK_EQ(h.material, 9);
    CHECK_EQ(h.t, Real(2));
}

// ---------------------------------------------------------------- Triangle

TEST(triangle_ray_in_its_plane_outside_it_misses) {
    // The ray lies in the triangle's plane (-2x + y = 3) but never meets the
    // triangle (x stays above -1): u, v, w and det are rounding noise, and a
    // t from them (0.75, a point far outside the triangle) must not count.
    // A fuzz_obj finding: the BVH culled the box, brute force reported the hit.
    const Triangle tri({-2, -1, -1}, {-1, 1, 1}, {-1, 1, 0}, 0);
    const Vec3 origin{-0.5, 2, -6};
    const Vec3 target{-0.33333333333333331, 2.3333333333333335, 0.66666666666666663};
    Hit h;
    CHECK(!tri.intersect(ray(origin, target - origin), h));
}

TEST(triangle_interior_hit) {
    // normal = cross((1,0,0), (0,1,0)) = (0,0,1)
    const Triangle tri({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 6);
    Hit h;
    CHECK(tri.intersect(ray({0.25, 0.25, 5}, {0, 0, -1}), h));
    CHECK_NEAR(h.t, 5, kTol);
    CHECK_VEC_NEAR(h.normal, Vec3(0, 0, 1), kTol);
    CHECK_EQ(h.material, 6);
    // Non-unit direction: t = 2 / 2 = 1.
    Hit g;
    CHECK(tri.intersect(ray({0.2, 0.3, 2}, {0, 0, -2}), g));
    CHECK_NEAR(g.t, 1, kTol);
}

TEST(triangle_tilted_hit_front_and_back) {
    // The triangle (1,0,0), (0,1,0), (0,0,1) lies in x + y + z = 1;
    // cross((-1,1,0), (-1,0,1)) = (1,1,1), so the unit normal is (1,1,1)/sqrt 3.
    const Triangle tri({1, 0, 0}, {0, 1, 0}, {0, 0, 1}, 0);
    const Real k = Real(1 / std::sqrt(3.0));
    // From the origin along (1,1,1): 3t = 1, t = 1/3; the ray comes from the
    // back (it travels along the normal), and the normal is not flipped.
    Hit back;
    const Ray rb = ray({0, 0, 0}, {1, 1, 1});
    CHECK(tri.intersect(rb, back));
    CHECK_NEAR(back.t, 1.0 / 3, kTol);
    CHECK_VEC_NEAR(rb.at(back.t), Vec3(1.0 / 3, 1.0 / 3, 1.0 / 3), kTol);
    CHECK_VEC_NEAR(back.normal, Vec3(k, k, k), kTol);
    // From (1,1,1) along (-1,-1,-1): 3(1 - t) = 1, t = 2/3, front face.
    Hit front;
    CHECK(tri.intersect(ray({1, 1, 1}, {-1, -1, -1}), front));
    CHECK_NEAR(front.t, 2.0 / 3, kTol);
    CHECK_VEC_NEAR(front.normal, Vec3(k, k, k), kTol);
}

TEST(triangle_back_face_hit_keeps_the_winding_normal) {
    const Triangle tri({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 0);
    Hit h;
    CHECK(tri.intersect(ray({0.25, 0.25, -5}, {0, 0, 1}), h));
    CHECK_NEAR(h.t, 5, kTol);
    CHECK_VEC_NEAR(h.normal, Vec3(0, 0, 1), kTol);
    // Clockwise as seen from +z: normal (0,0,-1) however it is hit.
    const Triangle cw({0, 0, 0}, {0, 1, 0}, {1, 0, 0}, 0);
    Hit g;
    CHECK(cw.intersect(ray({0.25, 0.25, 5}, {0, 0, -1}), g));
    CHECK_VEC_NEAR(g.normal, Vec3(0, 0, -1), kTol);
}

TEST(triangle_edges_and_vertices_are_inside) {
    const Triangle tri({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 0);
    const Vec3 down{0, 0, -1};
    struct Probe {
        Real x, y;
    };
    // Midpoints of the three edges, then the three vertices.
    const Probe probes[] = {{0.5, 0.5}, {0.5, 0}, {0, 0.5}, {0, 0}, {1, 0}, {0, 1}};
    for (const Probe& p : probes) {
        Hit h;
        CHECK(tri.intersect(ray({p.x, p.y, 3}, down), h));
        CHECK_NEAR(h.t, 3, kTol);
    }
    // Oblique rays with exactly representable numbers: from (0.25,0.5,1)
    // toward the vertex (1,0,0) and toward the hypotenuse midpoint (0.5,0.5,0): t = 1.
    Hit hv, he;
    CHECK(tri.intersect(ray({0.25, 0.5, 1}, {0.75, -0.5, -1}), hv));
    CHECK_NEAR(hv.t, 1, kTol);
    CHECK(tri.intersect(ray({0.25, 0.5, 1}, {0.25, 0, -1}), he));
    CHECK_NEAR(he.t, 1, kTol);
}

TEST(triangle_just_outside_misses) {
    const Triangle tri({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 0);
    const Vec3 down{0, 0, -1};
    Hit h;
    CHECK(!tri.intersect(ray({0.5 + kTiny, 0.5 + kTiny, 3}, down), h));  // past the hypotenuse
    CHECK(!tri.intersect(ray({-kTiny, 0.5, 3}, down), h));                // left of x = 0
    CHECK(!tri.intersect(ray({0.5, -kTiny, 3}, down), h));                // below y = 0
    CHECK(!tri.intersect(ray({1 + kTiny, 0, 3}, down), h));               // beyond a vertex
    CHECK(!tri.intersect(ray({2, 2, 3}, down), h));
    // Behind the ray and parallel to the plane.
    CHECK(!tri.intersect(ray({0.25, 0.25, 3}, {0, 0, 1}), h));
    CHECK(!tri.intersect(ray({-1, 0.25, 0}, {1, 0, 0}), h));
    CHECK(!h.found());
}

TEST(triangle_respects_the_hit_bound) {
    const Triangle tri({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 1);
    Hit h;
    h.t = 4;
    h.material = 7;
    CHECK(!tri.intersect(ray({0.25, 0.25, 5}, {0, 0, -1}), h));  // t would be 5
    CHECK_EQ(h.material, 7);
    h.t = 6;
    CHECK(tri.intersect(ray({0.25, 0.25, 5}, {0, 0, -1}), h));
    CHECK_NEAR(h.t, 5, kTol);
    CHECK_EQ(h.material, 1);
}

TEST(triangles_sharing_an_edge_are_watertight_on_it) {
    // The unit square split along its diagonal (0,0)-(1,1).
    const Triangle a({0, 0, 0}, {1, 0, 0}, {1, 1, 0}, 1);
    const Triangle b({0, 0, 0}, {1, 1, 0}, {0, 1, 0}, 2);
    for (int k = 1; k < 8; ++k) {
        const Real s = Real(k) / 8;
        Hit ha, hb;
        const bool hitA = a.intersect(ray({s, s, 2}, {0, 0, -1}), ha);
        const bool hitB = b.intersect(ray({s, s, 2}, {0, 0, -1}), hb);
        CHECK(hitA || hitB);
        if (hitA) CHECK_NEAR(ha.t, 2, kTol);
        if (hitB) CHECK_NEAR(hb.t, 2, kTol);
    }
}

TEST(quad_with_awkward_coordinates_has_no_crack_on_its_diagonal) {
    // A non-planar quad p0 p1 p2 p3 cut along p0-p2 into two triangles.
    const Vec3 p0{0.1, 0.2, -0.3}, p1{1.7, 0.1, 0.3}, p2{1.9, 1.3, 0.7}, p3{0.3, 1.1, 0.1};
    const Triangle a(p0, p1, p2, 1);
    const Triangle b(p0, p2, p3, 2);
    MeshData data;
    data.vertices = {p0, p1, p2, p3};
    data.faces = {{0, 1, 2}, {0, 2, 3}};
    const Mesh mesh(data, 0);
    // A direction in the quad, across the diagonal (computed in Real, so the
    // aim points land within rounding on both sides of the edge).
    const Vec3 across = normalize(cross(p2 - p0, cross(p1 - p0, p3 - p0)));
    int rays = 0, cracks = 0, meshCracks = 0, badT = 0;
    const Vec3 origins[] = {{0.913, 0.417, 3.77}, {-2.31, 1.9, 2.13}, {3.3, -1.7, 1.05}, {1.01, 0.73, -4.4}};
    for (const Vec3& o : origins)
        for (int k = 1; k < 400; ++k)
            for (int e = -2; e <= 2; ++e) {
                const Real s = Real(k) / 400;
                const Vec3 target = p0 + (p2 - p0) * s + across * (Real(e) * Real(1e-7) * (unit::kFloat ? 0 : 1));
                const Ray r{o, target - o};  // t = 1 at the target
                Hit ha, hb, hm;
                const bool hitA = a.intersect(r, ha), hitB = b.intersect(r, hb);
                ++rays;
                if (!hitA && !hitB) ++cracks;
                if (!mesh.intersect(r, hm)) ++meshCracks;
                if ((hitA && std::abs(ha.t - 1) > 1e-5) || (hitB && std::abs(hb.t - 1) > 1e-5)) ++badT;
            }
    CHECK_EQ(rays, 4 * 399 * 5);
    CHECK_EQ(cracks, 0);
    CHECK_EQ(meshCracks, 0);
    CHECK_EQ(badT, 0);
}

// ---------------------------------------------------------------- Mesh

TEST(mesh_chooses_the_nearest_face) {
    // Two parallel triangles: z = 0 wound counter-clockwise (normal +z) and
    // z = -2 wound clockwise (normal -z), listed far first, then near first.
    MeshData data;
    data.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, -2}, {1, 0, -2}, {0, 1, -2}};
    for (int order = 0; order < 2; ++order) {
        MeshData d = data;
        if (order == 0)
            d.faces = {{3, 5, 4}, {0, 1, 2}};
        else
            d.faces = {{0, 1, 2}, {3, 5, 4}};
        const Mesh mesh(d, 8);
        Hit h;
        CHECK(mesh.intersect(ray({0.25, 0.25, 5}, {0, 0, -1}), h));
        CHECK_NEAR(h.t, 5, kTol);
        CHECK_VEC_NEAR(h.normal, Vec3(0, 0, 1), kTol);
        CHECK_EQ(h.material, 8);
        // From below the far face comes first: t = 3, normal (0,0,-1).
        Hit g;
        CHECK(mesh.intersect(ray({0.25, 0.25, -5}, {0, 0, 1}), g));
        CHECK_NEAR(g.t, 3, kTol);
        CHECK_VEC_NEAR(g.normal, Vec3(0, 0, -1), kTol);
    }
}

TEST(mesh_normal_is_normalized_and_bound_respected) {
    MeshData d;
    d.vertices = {{0, 0, 0}, {4, 0, 0}, {0, 0, -4}};  // cross((4,0,0),(0,0,-4)) = (0,16,0)
    d.faces = {{0, 1, 2}};
    const Mesh mesh(d, 2);
    Hit h;
    CHECK(mesh.intersect(ray({1, 3, -1}, {0, -1, 0}), h));
    CHECK_NEAR(h.t, 3, kTol);
    CHECK_VEC_NEAR(h.normal, Vec3(0, 1, 0), kTol);
    Hit bounded;
    bounded.t = 2;
    bounded.material = 5;
    CHECK(!mesh.intersect(ray({1, 3, -1}, {0, -1, 0}), bounded));
    CHECK_EQ(bounded.material, 5);
    Hit miss;
    CHECK(!mesh.intersect(ray({3, 3, -3}, {0, -1, 0}), miss));  // x + |z| > 4: outside
}

// ---------------------------------------------------------------- Transform

TEST(transform_t_equals_world_t) {
    // Unit sphere under Translate(0,0,-10) Scale(2,2,2): centre (0,0,-10), radius 2.
    const auto obj = placed(Mat4::translation({0, 0, -10}) * Mat4::scaling({2, 2, 2}), unitSphere(3));
    Hit h;
    CHECK(obj->intersect(ray({0, 0, 0}, {0, 0, -1}), h));
    CHECK_NEAR(h.t, 8, kTol);  // enters at z = -8
    CHECK_VEC_NEAR(h.normal, Vec3(0, 0, 1), kTol);
    CHECK_EQ(h.material, 3);
    // A direction of length 0.5: t doubles to 16.
    Hit g;
    CHECK(obj->intersect(ray({0, 0, 0}, {0, 0, -0.5}), g));
    CHECK_NEAR(g.t, 16, kTol);
    // Aimed at the surface point (1.2, 0, -8.4) = centre + 2 (0.6, 0, 0.8),
    // which faces the origin: t = 1, normal (0.6, 0, 0.8).
    Hit o;
    const Ray r = ray({0, 0, 0}, {1.2, 0, -8.4});
    CHECK(obj->intersect(r, o));
    CHECK_NEAR(o.t, 1, kTol);
    CHECK_VEC_NEAR(o.normal, Vec3(0.6, 0, 0.8), kTol);
}

TEST(transform_normal_under_non_uniform_scale) {
    // Scale(1, 0.2, 1) of the unit sphere: the ellipsoid x^2 + 25 y^2 + z^2 = 1.
    // The object point (0, 0.6, 0.8) goes to (0, 0.12, 0.8); the normal is
    // (M^-1)^T (0, 0.6, 0.8) = (0, 3, 0.8), i.e. the gradient (0, 50 y, 2 z) / 2.
    const auto obj = placed(Mat4::scaling({1, 0.2, 1}), unitSphere());
    Hit h;
    CHECK(obj->intersect(ray({0, 0.12, 5}, {0, 0, -1}), h));
    CHECK_NEAR(h.t, 4.2, kTol);
    const double len = std::sqrt(9.64);
    CHECK_VEC_NEAR(h.normal, Vec3(0, 3 / len, 0.8 / len), kTol);
    CHECK_NEAR(length(h.normal), 1, kTol);
    // The top: (0, 0.2, 0), normal (0, 1, 0), t = 5 - 0.2.
    Hit top;
    CHECK(obj->intersect(ray({0, 5, 0}, {0, -1, 0}), top));
    CHECK_NEAR(top.t, 4.8, kTol);
    CHECK_VEC_NEAR(top.normal, Vec3(0, 1, 0), kTol);
}

TEST(transform_of_a_plane) {
    // x + y = 0 under Scale(1, 2, 1): world points satisfy x + y / 2 = 0, whose
    // normal is (1, 0.5, 0) -> (2, 1, 0) / sqrt 5. Along -x from (5,0,0): t = 5.
    const auto obj = placed(Mat4::scaling({1, 2, 1}), std::make_unique<Plane>(Vec3{1, 1, 0}, 0, 0));
    Hit h;
    CHECK(obj->intersect(ray({5, 0, 0}, {-1, 0, 0}), h));
    CHECK_NEAR(h.t, 5, kTol);
    CHECK_VEC_NEAR(h.normal, Vec3(2 / std::sqrt(5.0), 1 / std::sqrt(5.0), 0), kTol);
    // y = 1 translated by (0, 2, 0) is y = 3: from (0,10,0) downward t = 7.
    const auto moved = placed(Mat4::translation({0, 2, 0}), std::make_unique<Plane>(Vec3{0, 1, 0}, 1, 0));
    Hit g;
    CHECK(moved->intersect(ray({0, 10, 0}, {0, -1, 0}), g));
    CHECK_NEAR(g.t, 7, kTol);
    CHECK_VEC_NEAR(g.normal, Vec3(0, 1, 0), kTol);
}

TEST(transform_rotation_of_a_triangle_normal) {
    // The triangle with normal +z rotated by XRotate 90 gets the normal -y
    // (XRotate 90 maps +z to -y); it now lies in y = 0 with x in [0,1], z in [0,1].
    const auto obj = placed(Mat4::rotationX(kPi / 2),
                            std::make_unique<Triangle>(Vec3{0, 0, 0}, Vec3{1, 0, 0}, Vec3{0, 1, 0}, 0));
    Hit h;
    CHECK(obj->intersect(ray({0.25, -3, 0.25}, {0, 1, 0}), h));
    CHECK_NEAR(h.t, 3, kTol);
    CHECK_VEC_NEAR(h.normal, Vec3(0, -1, 0), kTol);
}

TEST(nested_transforms_compose_outer_after_inner) {
    // Outer Scale(2,1,1) of inner Translate(3,0,0) of the unit sphere: the
    // ellipsoid centred (6,0,0) with semi-axes (2,1,1).
    const auto obj = placed(Mat4::scaling({2, 1, 1}), placed(Mat4::translation({3, 0, 0}), unitSphere()));
    Hit h;
    CHECK(obj->intersect(ray({6, 10, 0}, {0, -1, 0}), h));
    CHECK_NEAR(h.t, 9, kTol);
    CHECK_VEC_NEAR(h.normal, Vec3(0, 1, 0), kTol);
    // x = 7.2: ((7.2 - 6)/2)^2 + y^2 = 1 -> y = 0.8, t = 9.2; normal along the
    // gradient ((x - 6)/4, y, 0) = (0.3, 0.8, 0).
    Hit g;
    CHECK(obj->intersect(ray({7.2, 10, 0}, {0, -1, 0}), g));
    CHECK_NEAR(g.t, 9.2, kTol);
    const double len = std::sqrt(0.73);
    CHECK_VEC_NEAR(g.normal, Vec3(0.3 / len, 0.8 / len, 0), kTol);
    // x = 3 lies outside [4, 8]: a miss (the other nesting would put the centre there).
    Hit m;
    CHECK(!obj->intersect(ray({3, 10, 0}, {0, -1, 0}), m));
}

TEST(transform_miss_leaves_the_hit_alone) {
    // A nearer plain sphere (t = 9, normal +z) and a farther squashed one:
    // the transform must not touch the hit it does not replace.
    std::vector<std::unique_ptr<Object3D>> objects;
    objects.push_back(std::make_unique<Sphere>(Vec3{0, 0, 0}, 1, 1));
    objects.push_back(placed(Mat4::translation({0, 0, -5}) * Mat4::scaling({3, 0.2, 1}), unitSphere(2)));
    const Group g(std::move(objects));
    Hit h;
    CHECK(g.intersect(ray({0, 0, 10}, {0, 0, -1}), h));
    CHECK_NEAR(h.t, 9, kTol);
    CHECK_EQ(h.material, 1);
    CHECK_VEC_NEAR(h.normal, Vec3(0, 0, 1), kTol);
    // With a bound the transformed child would beat: it does (t = 14, from z = -4).
    Hit k;
    k.t = 100;
    CHECK(g.objects()[1]->intersect(ray({0, 0, 10}, {0, 0, -1}), k));
    CHECK_NEAR(k.t, 14, kTol);
    CHECK_EQ(k.material, 2);
}

CHECK_MAIN()
