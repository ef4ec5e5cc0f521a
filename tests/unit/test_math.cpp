// Vec3 and Mat4: every expected value below is worked out by hand.
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

#include "raycast/core/bounds.h"
#include "raycast/core/hash.h"
#include "raycast/core/mat4.h"
#include "raycast/core/robust.h"
#include "raycast/core/vec3.h"
#include "raycast/core/vec3_lanes.h"
#include "unit_helpers.h"

using namespace raycast;
using unit::kTol;

namespace {

Real deg(Real d) { return d * kPi / 180; }

Mat4 mat(std::array<std::array<Real, 4>, 4> rows) {
    Mat4 r;
    r.m = rows;
    return r;
}

void checkMatNear(const Mat4& a, const Mat4& b, double tol) {
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) CHECK_NEAR(a.m[i][j], b.m[i][j], tol);
}

}  // namespace

TEST(vec3_dot_cross_length_normalize) {
    CHECK_EQ(dot(Vec3(1, 2, 3), Vec3(4, 5, 6)), Real(32));
    // (2*6 - 3*5, 3*4 - 1*6, 1*5 - 2*4)
    CHECK(cross(Vec3(1, 2, 3), Vec3(4, 5, 6)) == Vec3(-3, 6, -3));
    CHECK(cross(Vec3(1, 0, 0), Vec3(0, 1, 0)) == Vec3(0, 0, 1));
    CHECK(cross(Vec3(0, 1, 0), Vec3(1, 0, 0)) == Vec3(0, 0, -1));
    CHECK_NEAR(length(Vec3(2, 3, 6)), 7, kTol);
    CHECK_VEC_NEAR(normalize(Vec3(3, 0, 4)), Vec3(0.6, 0, 0.8), kTol);
    CHECK(Vec3(1, 2, 3) * Vec3(2, 3, 4) == Vec3(2, 6, 12));
    CHECK(Vec3(1, 2, 3) - Vec3(3, 2, 1) == Vec3(-2, 0, 2));
    CHECK_EQ(Vec3(7, 8, 9)[0], Real(7));
    CHECK_EQ(Vec3(7, 8, 9)[1], Real(8));
    CHECK_EQ(Vec3(7, 8, 9)[2], Real(9));
}

TEST(mat4_identity_leaves_points_alone) {
    const Mat4 id = Mat4::identity();
    CHECK(id.transformPoint({1.5, -2, 3}) == Vec3(1.5, -2, 3));
    CHECK(id.isAffine());
    CHECK(Mat4{}.isAffine() == false);  // all zeros: last row 0 0 0 0
}

TEST(mat4_scaling) {
    const Mat4 s = Mat4::scaling({2, 3, 4});
    CHECK(s.transformPoint({1, -1, 0.5}) == Vec3(2, -3, 2));
    CHECK(s.transformDirection({1, 1, 1}) == Vec3(2, 3, 4));
    CHECK_EQ(s.m[0][0], Real(2));
    CHECK_EQ(s.m[1][1], Real(3));
    CHECK_EQ(s.m[2][2], Real(4));
    CHECK_EQ(s.m[3][3], Real(1));
    CHECK_EQ(s.m[0][1], Real(0));
}

TEST(mat4_uniform_scaling_as_the_parser_builds_it) {
    const Mat4 s = Mat4::scaling({3, 3, 3});
    CHECK(s.transformPoint({1, 2, -1}) == Vec3(3, 6, -3));
}

TEST(mat4_translation_moves_points_not_directions) {
    const Mat4 t = Mat4::translation({1, 2, 3});
    CHECK(t.transformPoint({1, 1, 1}) == Vec3(2, 3, 4));
    CHECK(t.transformDirection({1, 1, 1}) == Vec3(1, 1, 1));
    CHECK_EQ(t.m[0][3], Real(1));
    CHECK_EQ(t.m[1][3], Real(2));
    CHECK_EQ(t.m[2][3], Real(3));
    CHECK(t.isAffine());
}

TEST(mat4_rotation_x_90_maps_y_to_z) {
    const Mat4 r = Mat4::rotationX(deg(90));
    CHECK_VEC_NEAR(r.transformDirection({0, 1, 0}), Vec3(0, 0, 1), kTol);
    CHECK_VEC_NEAR(r.transformDirection({0, 0, 1}), Vec3(0, -1, 0), kTol);
    CHECK_VEC_NEAR(r.transformDirection({1, 0, 0}), Vec3(1, 0, 0), kTol);
    // 30 degrees: +y goes to (0, cos 30, sin 30).
    CHECK_VEC_NEAR(Mat4::rotationX(deg(30)).transformDirection({0, 1, 0}), Vec3(0, std::sqrt(3.0) / 2, 0.5), kTol);
}

TEST(mat4_rotation_y_90_maps_z_to_x) {
    const Mat4 r = Mat4::rotationY(deg(90));
    CHECK_VEC_NEAR(r.transformDirection({0, 0, 1}), Vec3(1, 0, 0), kTol);
    CHECK_VEC_NEAR(r.transformDirection({1, 0, 0}), Vec3(0, 0, -1), kTol);
    CHECK_VEC_NEAR(r.transformDirection({0, 1, 0}), Vec3(0, 1, 0), kTol);
}

TEST(mat4_rotation_z_90_maps_x_to_y) {
    const Mat4 r = Mat4::rotationZ(deg(90));
    CHECK_VEC_NEAR(r.transformDirection({1, 0, 0}), Vec3(0, 1, 0), kTol);
    CHECK_VEC_NEAR(r.transformDirection({0, 1, 0}), Vec3(-1, 0, 0), kTol);
    CHECK_VEC_NEAR(r.transformDirection({0, 0, 1}), Vec3(0, 0, 1), kTol);
    // A rotation keeps the translation column zero: points about the origin.
    CHECK_VEC_NEAR(r.transformPoint({2, 0, 5}), Vec3(0, 2, 5), kTol);
}

TEST(mat4_rotation_about_an_axis) {
    // A non-unit axis along +z is ZRotate.
    CHECK_VEC_NEAR(Mat4::rotation({0, 0, 5}, deg(90)).transformDirection({1, 0, 0}), Vec3(0, 1, 0), kTol);
    // About -y by 90 degrees: +z goes to -x (the opposite of YRotate 90).
    CHECK_VEC_NEAR(Mat4::rotation({0, -1, 0}, deg(90)).transformDirection({0, 0, 1}), Vec3(-1, 0, 0), kTol);
    // 120 degrees about (1,1,1) permutes the axes cyclically: x->y, y->z, z->x.
    const Mat4 r = Mat4::rotation({1, 1, 1}, deg(120));
    CHECK_VEC_NEAR(r.transformDirection({1, 0, 0}), Vec3(0, 1, 0), kTol);
    CHECK_VEC_NEAR(r.transformDirection({0, 1, 0}), Vec3(0, 0, 1), kTol);
    CHECK_VEC_NEAR(r.transformDirection({0, 0, 1}), Vec3(1, 0, 0), kTol);
    // About +x by 90: like XRotate 90.
    CHECK_VEC_NEAR(Mat4::rotation({2, 0, 0}, deg(90)).transformDirection({0, 1, 0}), Vec3(0, 0, 1), kTol);
    CHECK(r.isAffine());
}

TEST(vectors_of_any_finite_size_normalize_and_compare_by_direction) {
    constexpr Real big = std::numeric_limits<Real>::max() / 2, tiny = std::numeric_limits<Real>::denorm_min() * 8;
    // Beyond the range of |a|^2 either way: the direction of the plain vector, to the bit.
    CHECK(normalize(Vec3(big, big, -big)) == normalize(Vec3(1, 1, -1)));
    CHECK(normalize(Vec3(tiny, 0, -tiny)) == normalize(Vec3(1, 0, -1)));
    CHECK(normalize(Vec3(0, tiny, 0)) == Vec3(0, 1, 0));
    CHECK(Mat4::rotation({big, big, big}, deg(120)).m == Mat4::rotation({1, 1, 1}, deg(120)).m);
    CHECK(Mat4::rotation({0, 0, tiny}, deg(90)).m == Mat4::rotation({0, 0, 1}, deg(90)).m);
    // parallelWithinRounding judges directions at any scale.
    CHECK(!parallelWithinRounding({big, big, -big}, {0, 1, 0}));
    CHECK(!parallelWithinRounding({tiny, 0, 0}, {0, 1, 0}));
    CHECK(!parallelWithinRounding({tiny, 0, 0}, {0, big, 0}));
    CHECK(parallelWithinRounding({big, big, -big}, {-1, -1, 1}));
    CHECK(parallelWithinRounding({tiny, 0, 0}, {big, 0, 0}));
    CHECK(parallelWithinRounding({0, 0, 0}, {0, 1, 0}));
}

// The power of two a mesh's or triangle's coordinates are held at: none
// within 2^-limit .. 2^limit, beyond it the one that brings the largest into
// [0.5, 1); spansNoArea sees the area of edges whose products underflow.
TEST(range_exponent_and_area_at_any_scale) {
    constexpr int limit = kCoordinateExponentLimit;
    CHECK_EQ(limit, std::numeric_limits<Real>::max_exponent / 4);
    for (const Real inside : {Real(1), Real(-0.75), std::ldexp(Real(1), limit - 1), std::ldexp(Real(1), -limit),
                              Real(0), std::numeric_limits<Real>::infinity()})
        CHECK_EQ(rangeExponentOf(std::abs(inside)), 0);
    for (const int exponent : {limit + 1, limit + 7, -limit - 1, -limit - 9}) {
        const Real largest = std::ldexp(Real(0.625), exponent);
        CHECK_EQ(rangeExponentOf(largest), exponent);
        CHECK_EQ(std::ldexp(largest, -rangeExponentOf(largest)), Real(0.625));
    }
    // At the ends of the range both 2^e and 2^-e stay finite and non-zero.
    for (const Real end : {std::numeric_limits<Real>::max(), std::numeric_limits<Real>::denorm_min()}) {
        const int e = rangeExponentOf(end);
        CHECK(e != 0);
        CHECK(std::isfinite(std::ldexp(Real(1), e)) && std::isfinite(std::ldexp(Real(1), -e)));
        CHECK(std::ldexp(Real(1), e) > 0 && std::ldexp(Real(1), -e) > 0);
    }
    const Real side = std::sqrt(std::numeric_limits<Real>::denorm_min()) / 4;
    CHECK(cross(Vec3{side, 0, 0}, Vec3{0, side, 0}) == Vec3{});
    CHECK(!spansNoArea({side, 0, 0}, {0, side, 0}));
    CHECK(!spansNoArea({side, 0, 0}, {side, side, 0}));
    CHECK(spansNoArea({side, 0, 0}, {2 * side, 0, 0}));
    CHECK(spansNoArea({0, 0, 0}, {0, 1, 0}));
    CHECK(!spansNoArea({1, 0, 0}, {0, 1, 0}));
    CHECK(scaledByPowerOfTwo({3, -0.5, 0}, 4) == Vec3(48, -8, 0));
}

TEST(normalize_of_lanes_gives_each_lane_the_bits_of_one_vector) {
    // Lanes of every kind side by side: ordinary, beyond |a|^2's range either
    // way, subnormal, zero, infinite, NaN; each lane as normalize() alone.
    constexpr Real big = std::numeric_limits<Real>::max() / 2, tiny = std::numeric_limits<Real>::denorm_min() * 8;
    const Real inf = std::numeric_limits<Real>::infinity(), nan = std::numeric_limits<Real>::quiet_NaN();
    // Just beyond the range of |a|^2: its square root times 2, or over 2.
    const Real over = std::sqrt(std::numeric_limits<Real>::max()) * 2;
    const Real under = std::sqrt(std::numeric_limits<Real>::min()) / 2;
    const Vec3 kinds[] = {{3, 0, 4},   {big, big, -big}, {tiny, 0, -tiny}, {0, tiny, 0},  {0, 0, 0},    {-0.0, 0, 0},
                          {inf, 1, 0}, {nan, 0, 1},      {under, 0, 0},    {over, 1, 0}, {under, 1, 0}, {0.1, -7, 2e3}};
    constexpr int kKinds = sizeof kinds / sizeof kinds[0];
    int lanes = 0, scaled = 0;
    for (int first = 0; first < kKinds; ++first) {
        Vec3Lanes a;
        for (int l = 0; l < kRealLanes; ++l) a.setLane(l, kinds[(first + l) % kKinds]);
        const Vec3Lanes unit = normalize(a);
        for (int l = 0; l < kRealLanes; ++l) {
            const Vec3 want = normalize(a.lane(l)), got = unit.lane(l);
            CHECK(std::memcmp(&want, &got, sizeof want) == 0);
            ++lanes;
            scaled += isFinite(want) && !(want == a.lane(l) / std::sqrt(dot(a.lane(l), a.lane(l))));
        }
    }
    CHECK_EQ(lanes, kKinds * kRealLanes);
    CHECK(scaled > 0);  // lanes that the plain formula gets wrong are among them
}

TEST(mat4_from_column_major_reads_columns) {
    std::array<Real, 16> values{};
    for (int i = 0; i < 16; ++i) values[i] = Real(i + 1);
    const Mat4 a = Mat4::fromColumnMajor(values);
    // Column 0 is 1 2 3 4, column 1 is 5 6 7 8, ...
    CHECK_EQ(a.m[0][0], Real(1));
    CHECK_EQ(a.m[1][0], Real(2));
    CHECK_EQ(a.m[3][0], Real(4));
    CHECK_EQ(a.m[0][1], Real(5));
    CHECK_EQ(a.m[2][1], Real(7));
    CHECK_EQ(a.m[0][3], Real(13));
    CHECK_EQ(a.m[3][3], Real(16));
    // The fourth column holds the translation.
    const Mat4 t = Mat4::fromColumnMajor({1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 3, 4, 5, 1});
    CHECK(t.isAffine());
    CHECK(t.transformPoint({0, 0, 0}) == Vec3(3, 4, 5));
    CHECK(t == Mat4::translation({3, 4, 5}));
}

TEST(mat4_product_applies_the_right_factor_first) {
    const Mat4 t = Mat4::translation({1, 0, 0});
    const Mat4 s = Mat4::scaling({2, 2, 2});
    // (T S) p = T (S p): (1,0,0) -> (2,0,0) -> (3,0,0).
    CHECK(( t * s ).transformPoint({1, 0, 0}) == Vec3(3, 0, 0));
    // (S T) p = S (T p): (1,0,0) -> (2,0,0) -> (4,0,0).
    CHECK((s * t).transformPoint({1, 0, 0}) == Vec3(4, 0, 0));
    // An explicit product: rows times columns.
    const Mat4 a = mat({{{1, 2, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}}});
    const Mat4 b = mat({{{1, 0, 0, 0}, {3, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}}});
    checkMatNear(a * b, mat({{{7, 2, 0, 0}, {3, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}}}), 0);
    checkMatNear(b * a, mat({{{1, 2, 0, 0}, {3, 7, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}}}), 0);
}

TEST(mat4_transposed) {
    const Mat4 a = mat({{{1, 2, 3, 4}, {5, 6, 7, 8}, {9, 10, 11, 12}, {13, 14, 15, 16}}});
    const Mat4 t = a.transposed();
    CHECK_EQ(t.m[0][1], Real(5));
    CHECK_EQ(t.m[1][0], Real(2));
    CHECK_EQ(t.m[3][0], Real(4));
    CHECK_EQ(t.m[2][3], Real(15));
    CHECK_EQ(t.m[2][2], Real(11));
}

TEST(mat4_inverse_of_simple_matrices) {
    const auto ti = Mat4::translation({1, 2, 3}).inverse();
    CHECK(ti.has_value());
    if (ti) checkMatNear(*ti, Mat4::translation({-1, -2, -3}), kTol);
    const auto si = Mat4::scaling({2, 4, 0.5}).inverse();
    CHECK(si.has_value());
    if (si) checkMatNear(*si, Mat4::scaling({0.5, 0.25, 2}), kTol);
    // The inverse of a rotation is the rotation by minus the angle.
    const auto ri = Mat4::rotationZ(deg(30)).inverse();
    CHECK(ri.has_value());
    if (ri) checkMatNear(*ri, Mat4::rotationZ(deg(-30)), kTol);
}

TEST(mat4_inverse_of_a_product) {
    const Mat4 a = Mat4::translation({1, 2, 3});
    const Mat4 b = Mat4::scaling({2, 4, 8});
    const auto inv = (a * b).inverse();
    CHECK(inv.has_value());
    if (!inv) return;
    // (A B) p = (2x + 1, 4y + 2, 8z + 3); so (A B)^-1 (5, 6, 11) = (2, 1, 1).
    CHECK_VEC_NEAR(inv->transformPoint({5, 6, 11}), Vec3(2, 1, 1), kTol);
    // (A B)^-1 = B^-1 A^-1 = S(1/2, 1/4, 1/8) T(-1, -2, -3).
    checkMatNear(*inv, Mat4::scaling({0.5, 0.25, 0.125}) * Mat4::translation({-1, -2, -3}), kTol);
    // And it undoes the product.
    checkMatNear(*inv * (a * b), Mat4::identity(), kTol);
    // A rotated, translated, scaled composite: the inverse maps the image back.
    const Mat4 m = Mat4::translation({4, 3, 1}) * Mat4::rotationX(deg(10)) * Mat4::rotationY(deg(20)) *
                   Mat4::rotationZ(deg(30)) * Mat4::scaling({2, 0.5, 3});
    const auto mi = m.inverse();
    CHECK(mi.has_value());
    if (mi) checkMatNear(*mi * m, Mat4::identity(), kTol);
}

TEST(mat4_singular_matrix_has_no_inverse) {
    CHECK(!Mat4::scaling({1, 0, 1}).inverse().has_value());
    CHECK(!Mat4{}.inverse().has_value());
    // Two equal rows.
    CHECK(!mat({{{1, 2, 3, 0}, {1, 2, 3, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}}}).inverse().has_value());
}

// floatBelow/floatAbove (branch-free) against the definition by std::nextafter:
// the float nearest x, stepped past x if rounding went the wrong way, then one
// float further out.
// A transformed box holds the exact images of its corners (computed in long
// double, 64-bit mantissa), not only their rounded ones: boxes cull rays, and
// the rays reach the object through arithmetic rounded the other way.
TEST(transformed_box_holds_the_exact_images_of_its_corners) {
    std::uint64_t state = 7;
    const auto next = [&state](double scale) {
        state = splitMix64(state + 0x9e3779b97f4a7c15ULL);
        return scale * (static_cast<double>(state >> 11) / 9007199254740992.0 - 0.5);
    };
    int outside = 0;
    for (int trial = 0; trial < 2000; ++trial) {
        const Mat4 m = Mat4::translation({Real(next(1e4)), Real(next(1e4)), Real(next(1e4))}) *
                       Mat4::rotation({Real(next(1)), Real(next(1)), Real(0.3)}, Real(next(7))) *
                       Mat4::scaling({Real(next(10) + 6), Real(next(10) + 6), Real(next(10) + 6)});
        Bounds3 box;
        box.extend(Vec3{Real(next(100)), Real(next(100)), Real(next(100))});
        box.extend(Vec3{Real(next(100)), Real(next(100)), Real(next(100))});
        const Bounds3 out = box.transformed(m);
        for (int corner = 0; corner < 8; ++corner) {
            const Real p[3] = {corner & 1 ? box.hi.x : box.lo.x, corner & 2 ? box.hi.y : box.lo.y,
                               corner & 4 ? box.hi.z : box.lo.z};
            const Real lo[3] = {out.lo.x, out.lo.y, out.lo.z}, hi[3] = {out.hi.x, out.hi.y, out.hi.z};
            for (int i = 0; i < 3; ++i) {
                const long double exact = static_cast<long double>(m.m[i][0]) * p[0] +
                                          static_cast<long double>(m.m[i][1]) * p[1] +
                                          static_cast<long double>(m.m[i][2]) * p[2] + m.m[i][3];
                outside += exact < lo[i] || exact > hi[i];
            }
        }
    }
    CHECK_EQ(outside, 0);
}

TEST(float_below_and_above_match_their_definition) {
    const auto below = [](Real x) {
        float f = static_cast<float>(x);
        if (f > x) f = std::nextafter(f, -INFINITY);
        return std::nextafter(f, -INFINITY);
    };
    const auto above = [](Real x) {
        float f = static_cast<float>(x);
        if (f < x) f = std::nextafter(f, INFINITY);
        return std::nextafter(f, INFINITY);
    };
    std::vector<Real> values = {0, -Real(0), 1, -1, Real(0.1), -Real(0.1), Real(1e-45), -Real(1e-45), Real(1e-39),
                                Real(3.4028234e38), -Real(3.4028234e38), Real(1e30), -Real(1e30)};
#ifndef RAYCAST_REAL_FLOAT
    for (const double x : {1e39, -1e39, 1e300, -1e300, 1e-300, -1e-300, 3.4028235677973366e38, 0.1 + 1e-17})
        values.push_back(x);
#endif
    std::uint64_t state = 0x9e3779b97f4a7c15ull;
    for (int i = 0; i < 20000; ++i) {
        state = state * 6364136223846793005ull + 1442695040888963407ull;
        const double mantissa = double(state >> 11) / double(1ull << 53);
        const int exponent = int((state >> 3) % 90) - 45;
        values.push_back(Real(((state & 1) ? -1 : 1) * mantissa * std::pow(10.0, exponent)));
    }
    for (const Real x : values) {
        CHECK_EQ(std::bit_cast<std::uint32_t>(floatBelow(x)), std::bit_cast<std::uint32_t>(below(x)));
        CHECK_EQ(std::bit_cast<std::uint32_t>(floatAbove(x)), std::bit_cast<std::uint32_t>(above(x)));
        if (std::isfinite(x)) CHECK(floatBelow(x) < x && floatAbove(x) > x);  // (infinities stay)
    }
}

CHECK_MAIN()
