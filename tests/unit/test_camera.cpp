// PerspectiveCamera::generateRay against hand-computed directions.
// w = normalize(direction), h = normalize(cross(w, up)), u = cross(h, w),
// f = height / (2 tan(angle / 2)); pixel (i, j), j = 0 the bottom row:
// direction normalize(((i - width/2)/f) h + ((j - height/2)/f) u + w).
#include <cmath>
#include <cstring>
#include <string>

#include "raycast/scene/camera.h"
#include "raycast/core/error.h"
#include "raycast/io/scene_parser.h"
#include "unit_helpers.h"

using namespace raycast;
using unit::kTol;

namespace {

Real deg(Real d) { return d * kPi / 180; }

}  // namespace

TEST(camera_centre_pixel_looks_along_w) {
    const PerspectiveCamera cam({1, 2, 3}, {0, 0, -1}, {0, 1, 0}, deg(90), 4, 4);
    const Ray r = cam.generateRay(2, 2);
    CHECK(r.origin == Vec3(1, 2, 3));
    CHECK_VEC_NEAR(r.direction, Vec3(0, 0, -1), kTol);
    // Non-unit direction: w is its normalization.
    const PerspectiveCamera c2({0, 0, 0}, {0, -3, 4}, {0, 1, 0}, deg(40), 10, 6);
    CHECK_VEC_NEAR(c2.generateRay(5, 3).direction, Vec3(0, -0.6, 0.8), kTol);
}

TEST(camera_corner_pixel) {
    // 90 degrees, 4x4: f = 4 / (2 tan 45) = 2; h = (1,0,0), u = (0,1,0), w = (0,0,-1).
    // Pixel (0,0): ((0-2)/2, (0-2)/2) = (-1, -1): direction (-1,-1,-1)/sqrt 3.
    const PerspectiveCamera cam({0, 0, 0}, {0, 0, -1}, {0, 1, 0}, deg(90), 4, 4);
    const Real k = Real(1 / std::sqrt(3.0));
    CHECK_VEC_NEAR(cam.generateRay(0, 0).direction, Vec3(-k, -k, -k), kTol);
    // Pixel (4, 4) (one past the last, on the image-plane corner): (1,1,-1)/sqrt 3.
    CHECK_VEC_NEAR(cam.generateRay(4, 4).direction, Vec3(k, k, -k), kTol);
    // Pixel (3, 1): ((3-2)/2, (1-2)/2) = (0.5, -0.5): (0.5, -0.5, -1)/sqrt 1.5.
    const Real l = Real(std::sqrt(1.5));
    CHECK_VEC_NEAR(cam.generateRay(3, 1).direction, Vec3(0.5 / l, -0.5 / l, -1 / l), kTol);
    CHECK_NEAR(length(cam.generateRay(3, 1).direction), 1, kTol);
}

TEST(camera_focal_length_uses_the_height) {
    // 90 degrees, 6 wide and 4 high: f = 4 / 2 = 2 (not 6 / 2).
    // Pixel (0,0): ((0-3)/2, (0-2)/2) = (-1.5, -1): (-1.5, -1, -1)/sqrt 4.25.
    const PerspectiveCamera cam({0, 0, 0}, {0, 0, -1}, {0, 1, 0}, deg(90), 6, 4);
    const Real l = Real(std::sqrt(4.25));
    CHECK_VEC_NEAR(cam.generateRay(0, 0).direction, Vec3(-1.5 / l, -1 / l, -1 / l), kTol);
    // 60 degrees, 4x4: f = 4 / (2 tan 30) = 2 sqrt 3; pixel (4, 2) is 30 degrees
    // to the right: (1/sqrt 3, 0, -1) normalized is (0.5, 0, -sqrt 3 / 2).
    const PerspectiveCamera c60({0, 0, 0}, {0, 0, -1}, {0, 1, 0}, deg(60), 4, 4);
    CHECK_VEC_NEAR(c60.generateRay(4, 2).direction, Vec3(0.5, 0, -std::sqrt(3.0) / 2), kTol);
    CHECK_VEC_NEAR(c60.generateRay(2, 0).direction, Vec3(0, -0.5, -std::sqrt(3.0) / 2), kTol);
}

TEST(camera_orientation_bottom_row_and_right_side) {
    const PerspectiveCamera cam({0, 0, 0}, {0, 0, -1}, {0, 1, 0}, deg(45), 20, 10);
    // j = 0 is the bottom row: with up = +y the ray points down.
    CHECK(cam.generateRay(10, 0).direction.y < 0);
    CHECK(cam.generateRay(10, 9).direction.y > 0);
    // i = 0 is the left: h = cross(w, up) = (1,0,0) is the right.
    CHECK(cam.generateRay(0, 5).direction.x < 0);
    CHECK(cam.generateRay(19, 5).direction.x > 0);
}

TEST(camera_basis_for_other_directions) {
    // Looking along +x with up +y: h = cross((1,0,0), (0,1,0)) = (0,0,1), u = (0,1,0).
    // 90 degrees, 2x2, f = 1; pixel (0,1): (-1, 0): direction (1, 0, -1)/sqrt 2.
    const PerspectiveCamera cam({0, 0, 0}, {2, 0, 0}, {0, 1, 0}, deg(90), 2, 2);
    const Real k = Real(1 / std::sqrt(2.0));
    CHECK_VEC_NEAR(cam.generateRay(0, 1).direction, Vec3(k, 0, -k), kTol);
    CHECK_VEC_NEAR(cam.generateRay(1, 0).direction, Vec3(k, -k, 0), kTol);
    // An up that is not perpendicular to the direction (0,2,1): h = normalize(cross(w, up))
    // = normalize((2,0,0)) and u = cross(h, w) = (0,1,0), as for up = +y.
    const PerspectiveCamera tilted({0, 0, 0}, {0, 0, -5}, {0, 2, 1}, deg(90), 4, 4);
    const Real s = Real(1 / std::sqrt(3.0));
    CHECK_VEC_NEAR(tilted.generateRay(0, 0).direction, Vec3(-s, -s, -s), kTol);
    // Up = -y flips the picture: h = (-1,0,0), u = (0,-1,0).
    const PerspectiveCamera flipped({0, 0, 0}, {0, 0, -1}, {0, -1, 0}, deg(90), 4, 4);
    CHECK_VEC_NEAR(flipped.generateRay(0, 0).direction, Vec3(s, s, -s), kTol);
}

TEST(camera_from_a_scene_takes_degrees) {
    const std::string text =
        "PerspectiveCamera { center 0 0 10 direction 0 0 -1 up 0 1 0 angle 90 width 4 height 4 }\n"
        "Group { numObjects 0 }\n";
    const Scene s = SceneParser(text, "cam.txt", ".").parse();
    CHECK_EQ(s.camera.width(), 4);
    CHECK_EQ(s.camera.height(), 4);
    const Real k = Real(1 / std::sqrt(3.0));
    const Ray r = s.camera.generateRay(0, 0);
    CHECK(r.origin == Vec3(0, 0, 10));
    CHECK_VEC_NEAR(r.direction, Vec3(-k, -k, -k), kTol);
}

namespace {

// The largest and the smallest (denormal) magnitudes that Real reads.
const std::string kHuge = unit::kFloat ? "3e38" : "1e308";
const std::string kDenormal = unit::kFloat ? "1e-44" : "1e-320";

Scene sceneWithCamera(const std::string& direction, const std::string& up) {
    return SceneParser("PerspectiveCamera { center 0 0 10\ndirection " + direction + "\nup " + up +
                           "\nangle 40 width 5 height 4 }\nGroup { numObjects 0 }\n",
                       "cam.txt", ".")
        .parse();
}

// Every pixel's ray, bit for bit.
bool sameRays(const PerspectiveCamera& a, const PerspectiveCamera& b) {
    for (int y = 0; y < a.height(); ++y)
        for (int x = 0; x < a.width(); ++x) {
            const Ray ra = a.generateRay(x, y), rb = b.generateRay(x, y);
            if (std::memcmp(&ra, &rb, sizeof(Ray)) != 0) return false;
        }
    return true;
}

std::string errorOf(const std::string& direction, const std::string& up) {
    try {
        sceneWithCamera(direction, up);
    } catch (const InputError& e) {
        return e.what();
    }
    return "(accepted)";
}

}  // namespace

TEST(camera_vectors_of_any_finite_size_are_their_directions) {
    const std::string h = kHuge, d = kDenormal;
    // Direction and up each scaled to the ends of the range: the rays of the plain camera.
    CHECK(sameRays(sceneWithCamera(h + " " + h + " -" + h, "0 1 0").camera, sceneWithCamera("1 1 -1", "0 1 0").camera));
    CHECK(sameRays(sceneWithCamera(d + " 0 0", "0 1 0").camera, sceneWithCamera("1 0 0", "0 1 0").camera));
    CHECK(sameRays(sceneWithCamera("0 0 -1", "0 " + h + " 0").camera, sceneWithCamera("0 0 -1", "0 1 0").camera));
    CHECK(sameRays(sceneWithCamera("0 0 -1", d + " " + d + " 0").camera, sceneWithCamera("0 0 -1", "1 1 0").camera));
    // Both at once: cross(w, up) rounds differently at 1e308 than at 1, so the
    // rays agree to rounding, not to the bit.
    const PerspectiveCamera both = sceneWithCamera(d + " 0 -" + d, h + " " + h + " 0").camera;
    const PerspectiveCamera plain = sceneWithCamera("1 0 -1", "1 1 0").camera;
    for (int x = 0; x < 5; ++x) CHECK_VEC_NEAR(both.generateRay(x, 1).direction, plain.generateRay(x, 1).direction, kTol);
}

TEST(camera_refusals_name_the_wrong_field) {
    // Line 2 holds the direction, line 3 the up.
    CHECK_EQ(errorOf("0 0 0", "0 1 0"), std::string("cam.txt:2:11: error: camera direction is zero"));
    CHECK_EQ(errorOf("0 0 -1", "0 0 0"), std::string("cam.txt:3:4: error: camera up is zero or parallel to the direction"));
    CHECK_EQ(errorOf(kHuge + " 0 0", "-" + kHuge + " 0 0"),
             std::string("cam.txt:3:4: error: camera up is zero or parallel to the direction"));
    CHECK_EQ(errorOf("0 " + kDenormal + " 0", "0 1 0"),
             std::string("cam.txt:3:4: error: camera up is zero or parallel to the direction"));
}

CHECK_MAIN()
