// The scene parser: transform composition, MaterialIndex scoping, defaults and
// the lexical details of the format. Geometry is checked through ray hits whose
// t and point are derived by hand.
#include <charconv>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include "raycast/core/error.h"
#include "raycast/core/robust.h"
#include "raycast/render/renderer.h"
#include "raycast/accel/scene_bvh.h"
#include "raycast/io/scene_parser.h"
#include "unit_helpers.h"

using namespace raycast;
using unit::kTol;

namespace {

const std::string kCamera =
    "PerspectiveCamera {\n"
    "    center 0 0 10\n"
    "    direction 0 0 -1\n"
    "    up 0 1 0\n"
    "    angle 30\n"
    "    width 8\n"
    "    height 8\n"
    "}\n";

const std::string kOneMaterial = "Materials {\n    numMaterials 1\n    Material { diffuseColor 1 1 1 }\n}\n";

Scene parseText(const std::string& text) { return SceneParser(text, "test.txt", ".").parse(); }

// A scene whose top Group holds `count` objects, all of material 0.
std::string sceneWith(const std::string& objects, int count) {
    return kCamera + kOneMaterial + "Group {\n    numObjects " + std::to_string(count) + "\n    MaterialIndex 0\n" +
           objects + "\n}\n";
}

Hit cast(const Scene& scene, const Vec3& origin, const Vec3& direction) {
    Hit h;
    scene.group->intersect({origin, direction}, h);
    return h;
}

// The point where the ray from `origin` along -z first meets the scene.
Vec3 hitPointDown(const Scene& scene, const Vec3& origin) {
    const Hit h = cast(scene, origin, {0, 0, -1});
    return origin + Vec3{0, 0, -1} * h.t;
}

const Vec3 kDownZ{0, 0, -1};

}  // namespace

// ---------------------------------------------------------------- transforms

TEST(parser_translate_then_scale_scales_first) {
    // M = T(0,0,-10) S(2): the unit sphere becomes centre (0,0,-10), radius 2.
    const Scene s = parseText(sceneWith(
        "Transform { Translate 0 0 -10 Scale 2 2 2 Sphere { center 0 0 0 radius 1 } }", 1));
    const Hit h = cast(s, {0, 0, 0}, kDownZ);
    CHECK(h.found());
    CHECK_NEAR(h.t, 8, kTol);
    CHECK_VEC_NEAR(h.normal, Vec3(0, 0, 1), kTol);
    // Toward the surface point (1.2, 0, -8.4): t = 1, normal (0.6, 0, 0.8).
    const Hit o = cast(s, {0, 0, 0}, {1.2, 0, -8.4});
    CHECK(o.found());
    CHECK_NEAR(o.t, 1, kTol);
    CHECK_VEC_NEAR(o.normal, Vec3(0.6, 0, 0.8), kTol);
}

TEST(parser_scale_then_translate_translates_first) {
    // M = S(2) T(0,0,-10): centre (0,0,-20), radius 2, entered at z = -18.
    const Scene s = parseText(sceneWith(
        "Transform { Scale 2 2 2 Translate 0 0 -10 Sphere { center 0 0 0 radius 1 } }", 1));
    const Hit h = cast(s, {0, 0, 0}, kDownZ);
    CHECK(h.found());
    CHECK_NEAR(h.t, 18, kTol);
}

TEST(parser_rotate_then_translate) {
    // M = Rz(90) T(2,0,0): the sphere goes to (2,0,0), then to (0,2,0).
    const Scene s = parseText(sceneWith(
        "Transform { ZRotate 90 Translate 2 0 0 Sphere { center 0 0 0 radius 0.5 } }", 1));
    CHECK_VEC_NEAR(hitPointDown(s, {0, 2, 10}), Vec3(0, 2, 0.5), kTol);
    CHECK(!cast(s, {2, 0, 10}, kDownZ).found());
    // The other order leaves it at (2,0,0).
    const Scene r = parseText(sceneWith(
        "Transform { Translate 2 0 0 ZRotate 90 Sphere { center 0 0 0 radius 0.5 } }", 1));
    CHECK_VEC_NEAR(hitPointDown(r, {2, 0, 10}), Vec3(2, 0, 0.5), kTol);
    CHECK(!cast(r, {0, 2, 10}, kDownZ).found());
}

TEST(parser_translate_then_xrotate) {
    // M = T(0,0,-5) Rx(90) on centre (0,2,0): Rx gives (0,0,2), T gives (0,0,-3);
    // from (0,0,10) the sphere of radius 0.5 is entered at z = -2.5: t = 12.5.
    const Scene s = parseText(sceneWith(
        "Transform { Translate 0 0 -5 XRotate 90 Sphere { center 0 2 0 radius 0.5 } }", 1));
    const Hit h = cast(s, {0, 0, 10}, kDownZ);
    CHECK(h.found());
    CHECK_NEAR(h.t, 12.5, kTol);
    // M = Rx(90) T(0,0,-5): (0,2,-5) rotated is (0, 2cos - (-5)sin, 2sin + (-5)cos) = (0,5,2).
    const Scene r = parseText(sceneWith(
        "Transform { XRotate 90 Translate 0 0 -5 Sphere { center 0 2 0 radius 0.5 } }", 1));
    CHECK_VEC_NEAR(hitPointDown(r, {0, 5, 10}), Vec3(0, 5, 2.5), kTol);
}

TEST(parser_each_rotation_kind) {
    // XRotate 90 maps +y to +z: (0,2,0) -> (0,0,2); entered at z = 2.5, t = 7.5.
    const Scene x = parseText(sceneWith("Transform { XRotate 90 Sphere { center 0 2 0 radius 0.5 } }", 1));
    CHECK_NEAR(cast(x, {0, 0, 10}, kDownZ).t, 7.5, kTol);
    CHECK(!cast(x, {0, 2, 10}, kDownZ).found());
    // YRotate 90 maps +z to +x: (0,0,2) -> (2,0,0).
    const Scene y = parseText(sceneWith("Transform { YRotate 90 Sphere { center 0 0 2 radius 0.5 } }", 1));
    CHECK_VEC_NEAR(hitPointDown(y, {2, 0, 10}), Vec3(2, 0, 0.5), kTol);
    // ZRotate 90 maps +x to +y.
    const Scene z = parseText(sceneWith("Transform { ZRotate 90 Sphere { center 2 0 0 radius 0.5 } }", 1));
    CHECK_VEC_NEAR(hitPointDown(z, {0, 2, 10}), Vec3(0, 2, 0.5), kTol);
    // Rotate { axis degrees }: about +z by 90, then about (1,1,1) by 120 (x -> y).
    const Scene a = parseText(sceneWith("Transform { Rotate { 0 0 1 90 } Sphere { center 2 0 0 radius 0.5 } }", 1));
    CHECK_VEC_NEAR(hitPointDown(a, {0, 2, 10}), Vec3(0, 2, 0.5), kTol);
    const Scene b = parseText(sceneWith("Transform { Rotate { 1 1 1 120 } Sphere { center 2 0 0 radius 0.5 } }", 1));
    CHECK_VEC_NEAR(hitPointDown(b, {0, 2, 10}), Vec3(0, 2, 0.5), kTol);
    CHECK(!cast(b, {2, 0, 10}, kDownZ).found());
}

TEST(parser_uniform_scale) {
    // Centre (1,0,0) radius 1 scaled by 3: centre (3,0,0) radius 3, entered at z = 3.
    const Scene s = parseText(sceneWith("Transform { UniformScale 3 Sphere { center 1 0 0 radius 1 } }", 1));
    const Hit h = cast(s, {3, 0, 10}, kDownZ);
    CHECK(h.found());
    CHECK_NEAR(h.t, 7, kTol);
    // x = 5.4: (2.4)^2 + z^2 = 9 -> z = 1.8, t = 8.2.
    CHECK_NEAR(cast(s, {5.4, 0, 10}, kDownZ).t, 8.2, kTol);
}

TEST(parser_matrix4f_is_read_column_by_column) {
    // Columns (1,0,0,0) (0,1,0,0) (0,0,1,0) (3,4,5,1): a translation by (3,4,5).
    const Scene s = parseText(sceneWith(
        "Transform { Matrix4f { 1 0 0 0  0 1 0 0  0 0 1 0  3 4 5 1 } Sphere { center 0 0 0 radius 1 } }", 1));
    const Hit h = cast(s, {3, 4, 10}, kDownZ);
    CHECK(h.found());
    CHECK_NEAR(h.t, 4, kTol);  // top at z = 6
    // Columns (0,1,0,0) (-1,0,0,0) ...: x -> +y, the rotation ZRotate 90
    // (read row by row it would be ZRotate -90).
    const Scene r = parseText(sceneWith(
        "Transform { Matrix4f { 0 1 0 0  -1 0 0 0  0 0 1 0  0 0 0 1 } Sphere { center 2 0 0 radius 0.5 } }", 1));
    CHECK_VEC_NEAR(hitPointDown(r, {0, 2, 10}), Vec3(0, 2, 0.5), kTol);
    CHECK(!cast(r, {0, -2, 10}, kDownZ).found());
}

TEST(parser_matrix4f_multiplies_on_the_left) {
    // Translate 2 0 0 then Matrix4f (ZRotate 90): M = Matrix * T = Rz T,
    // so the sphere goes to (2,0,0) and then to (0,2,0).
    const Scene s = parseText(sceneWith(
        "Transform { Translate 2 0 0 Matrix4f { 0 1 0 0  -1 0 0 0  0 0 1 0  0 0 0 1 } "
        "Sphere { center 0 0 0 radius 0.5 } }",
        1));
    CHECK_VEC_NEAR(hitPointDown(s, {0, 2, 10}), Vec3(0, 2, 0.5), kTol);
    CHECK(!cast(s, {2, 0, 10}, kDownZ).found());
    CHECK(!cast(s, {0, -2, 10}, kDownZ).found());
    // Scale 2 then Matrix4f (translate 3,0,0): M = Mt S, centre (3,0,0), radius 2.
    // Matrix4f then Scale 2: M = Mt, then M * S = Mt S as well.
    const char* orders[] = {
        "Transform { Scale 2 2 2 Matrix4f { 1 0 0 0 0 1 0 0 0 0 1 0 3 0 0 1 } Sphere { center 0 0 0 radius 1 } }",
        "Transform { Matrix4f { 1 0 0 0 0 1 0 0 0 0 1 0 3 0 0 1 } Scale 2 2 2 Sphere { center 0 0 0 radius 1 } }",
    };
    for (const char* text : orders) {
        const Scene m = parseText(sceneWith(text, 1));
        CHECK_VEC_NEAR(hitPointDown(m, {3, 0, 10}), Vec3(3, 0, 2), kTol);
        CHECK(!cast(m, {6, 0, 10}, kDownZ).found());
    }
    // Whereas Scale 2 then Translate 3 is S T: centre (6,0,0).
    const Scene st = parseText(sceneWith("Transform { Scale 2 2 2 Translate 3 0 0 Sphere { center 0 0 0 radius 1 } }", 1));
    CHECK_VEC_NEAR(hitPointDown(st, {6, 0, 10}), Vec3(6, 0, 2), kTol);
    CHECK(!cast(st, {3, 0, 10}, kDownZ).found());
}

TEST(parser_non_uniform_scale_normal) {
    // Scale 1 0.2 1: from (0, 0.12, 10) down the ellipsoid x^2 + 25y^2 + z^2 = 1 is
    // met at z = 0.8 (t = 9.2) with normal (0, 3, 0.8) / sqrt(9.64).
    const Scene s = parseText(sceneWith("Transform { Scale 1 0.2 1 Sphere { center 0 0 0 radius 1 } }", 1));
    const Hit h = cast(s, {0, 0.12, 10}, kDownZ);
    CHECK(h.found());
    CHECK_NEAR(h.t, 9.2, kTol);
    const double len = std::sqrt(9.64);
    CHECK_VEC_NEAR(h.normal, Vec3(0, 3 / len, 0.8 / len), kTol);
}

TEST(parser_nested_transforms) {
    // Scale 2 1 1 around Translate 3 0 0: the ellipsoid centred (6,0,0), semi-axes (2,1,1).
    const Scene s = parseText(sceneWith(
        "Transform { Scale 2 1 1 Transform { Translate 3 0 0 Sphere { center 0 0 0 radius 1 } } }", 1));
    const Hit h = cast(s, {7.2, 10, 0}, {0, -1, 0});
    CHECK(h.found());
    CHECK_NEAR(h.t, 9.2, kTol);
    const double len = std::sqrt(0.73);
    CHECK_VEC_NEAR(h.normal, Vec3(0.3 / len, 0.8 / len, 0), kTol);
    CHECK(!cast(s, {3, 10, 0}, {0, -1, 0}).found());
    // A Transform around a Group around a Transform.
    const Scene g = parseText(sceneWith(
        "Transform { Translate 0 0 -4 Group { numObjects 1 Transform { UniformScale 2 "
        "Sphere { center 0 0 0 radius 1 } } } }",
        1));
    CHECK_NEAR(cast(g, {0, 0, 10}, kDownZ).t, 12, kTol);  // centre z = -4, radius 2
}

TEST(parser_plane_normal_as_written) {
    // normal 0 2 0 offset 4 is the plane y = 2.
    const Scene s = parseText(sceneWith("Plane { normal 0 2 0 offset 4 }", 1));
    const Hit h = cast(s, {0, 10, 0}, {0, -1, 0});
    CHECK(h.found());
    CHECK_NEAR(h.t, 8, kTol);
    CHECK_VEC_NEAR(h.normal, Vec3(0, 1, 0), kTol);
}

TEST(parser_triangle) {
    const Scene s = parseText(sceneWith("Triangle { vertex0 0 0 0 vertex1 0 1 0 vertex2 1 0 0 }", 1));
    // cross((0,1,0), (1,0,0)) = (0,0,-1)
    const Hit h = cast(s, {0.25, 0.25, 10}, kDownZ);
    CHECK(h.found());
    CHECK_NEAR(h.t, 10, kTol);
    CHECK_VEC_NEAR(h.normal, Vec3(0, 0, -1), kTol);
}

TEST(parser_triangle_mesh_beside_the_scene) {
    namespace fs = std::filesystem;
    const auto stamp = std::chrono::steady_clock::now().time_since_epoch().count();
    const fs::path dir = fs::temp_directory_path() / ("raycast_unit_" + std::to_string(stamp));
    fs::create_directories(dir / "mesh");
    {
        std::ofstream out(dir / "mesh" / "tri.obj", std::ios::binary);
        out << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
    }
    const std::string text = sceneWith(
        "TriangleMesh { obj_file mesh/tri.obj }\n"
        "Transform { Translate 5 0 -2 TriangleMesh { obj_file mesh/tri.obj } }",
        2);
    bool parsed = false;
    try {
        const Scene s = SceneParser(text, "test.txt", dir).parse();
        parsed = true;
        const Hit h = cast(s, {0.25, 0.25, 10}, kDownZ);
        CHECK(h.found());
        CHECK_NEAR(h.t, 10, kTol);
        CHECK_VEC_NEAR(h.normal, Vec3(0, 0, 1), kTol);
        CHECK_EQ(h.material, 0);
        CHECK_NEAR(cast(s, {5.25, 0.25, 10}, kDownZ).t, 12, kTol);
        CHECK(!cast(s, {0.75, 0.75, 10}, kDownZ).found());
    } catch (const Error& e) {
        check::fail(__FILE__, __LINE__, e.what());
    }
    CHECK(parsed);
    std::error_code ec;
    fs::remove_all(dir, ec);
}

namespace {

// The geometries under the scene's Group (each Transform holds one object here).
std::set<const MeshData*> meshGeometries(const Scene& scene) {
    std::set<const MeshData*> found;
    for (const auto& object : scene.group->objects()) {
        const Object3D* leaf = object.get();
        if (const auto* t = dynamic_cast<const Transform*>(leaf)) leaf = &t->child();
        if (const auto* mesh = dynamic_cast<const Mesh*>(leaf)) found.insert(&mesh->data());
    }
    return found;
}

// Four TriangleMesh blocks naming `files`, each moved to its own corner and
// given materials 0 1 0 1 (red, green).
std::string fourMeshScene(const std::string (&files)[4]) {
    std::string objects;
    const char* corners[4] = {"-1.5 -1.5 0", "0.5 -1.5 0", "-1.5 0.5 0", "0.5 0.5 0"};
    for (int i = 0; i < 4; ++i)
        objects += "MaterialIndex " + std::to_string(i % 2) + " Transform { Translate " + corners[i] +
                   " TriangleMesh { obj_file " + files[i] + " } }\n";
    return "PerspectiveCamera { center 0 0 10 direction 0 0 -1 up 0 1 0 angle 30 width 32 height 32 }\n"
           "Lights { numLights 1 DirectionalLight { direction 0.2 0.3 -1 color 1 1 1 } }\n"
           "Materials { numMaterials 2 Material { diffuseColor 1 0 0 } Material { diffuseColor 0 1 0 } }\n"
           "Group { numObjects 4\n" + objects + "}\n";
}

}  // namespace

TEST(parser_mesh_named_four_ways_is_loaded_once) {
    // One OBJ as m.obj, ./m.obj, a symlink and a hard link: one geometry, one
    // warning, one source file; the image equals that of four separate copies,
    // with the accelerated and the brute-force path.
    namespace fs = std::filesystem;
    const auto stamp = std::chrono::steady_clock::now().time_since_epoch().count();
    const fs::path dir = fs::temp_directory_path() / ("raycast_unit_shared_" + std::to_string(stamp));
    fs::create_directories(dir);
    const std::string obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0.5\nf 1 2 3\nf 2 4 3\nf 1 1 2\n";
    for (const char* name : {"m.obj", "copy1.obj", "copy2.obj", "copy3.obj"}) std::ofstream(dir / name) << obj;
    fs::create_symlink("m.obj", dir / "link.obj");
    fs::create_hard_link(dir / "m.obj", dir / "hard.obj");
    const std::string sharedNames[4] = {"m.obj", "./m.obj", "link.obj", "hard.obj"};
    const std::string copyNames[4] = {"m.obj", "copy1.obj", "copy2.obj", "copy3.obj"};
    try {
        int sharedWarnings = 0, copyWarnings = 0;
        const Scene shared = SceneParser(fourMeshScene(sharedNames), "shared.txt", dir, [&](const std::string&) {
                                 ++sharedWarnings;
                             }).parse();
        const Scene copies = SceneParser(fourMeshScene(copyNames), "copies.txt", dir, [&](const std::string&) {
                                 ++copyWarnings;
                             }).parse();
        CHECK_EQ(meshGeometries(shared).size(), std::size_t(1));
        CHECK_EQ(meshGeometries(copies).size(), std::size_t(4));
        CHECK_EQ(sharedWarnings, 1);
        CHECK_EQ(copyWarnings, 4);
        CHECK_EQ(shared.sourceFiles.size(), std::size_t(2));
        CHECK_EQ(copies.sourceFiles.size(), std::size_t(5));
        CHECK_EQ(countPrimitives(*shared.group).triangles, std::size_t(8));

        const SceneBvh sharedBvh(*shared.group, 2), copiesBvh(*copies.group, 2);
        // Each instance its own material: red at the bottom left, green at the bottom right.
        Hit left, right;
        CHECK(sharedBvh.intersect({{-1.25, -1.25, 10}, kDownZ}, left));
        CHECK(sharedBvh.intersect({{0.75, -1.25, 10}, kDownZ}, right));
        CHECK_EQ(left.material, 0);
        CHECK_EQ(right.material, 1);
        RenderOptions options;
        options.threads = 2;
        const RgbImage expected = renderBytes(copies, *copies.group, options);
        CHECK(renderBytes(copies, copiesBvh, options).rgb == expected.rgb);
        CHECK(renderBytes(shared, *shared.group, options).rgb == expected.rgb);
        CHECK(renderBytes(shared, sharedBvh, options).rgb == expected.rgb);
        const std::uint8_t* red = expected.at(10, 10);  // row 0 at the bottom
        const std::uint8_t* green = expected.at(21, 10);
        CHECK(red[0] > 0 && red[1] == 0);
        CHECK(green[1] > 0 && green[0] == 0);
    } catch (const Error& e) {
        check::fail(__FILE__, __LINE__, e.what());
    }
    std::error_code ec;
    fs::remove_all(dir, ec);
}

// A Triangle or a mesh whose coordinates lie beyond the triangle test's range
// (robust.h: 2^768 and 2^-768 in double, 2^96 and 2^-96 in float, where its
// products of three lengths leave the range) is held at a power of two of its
// size under a RangeScale, and hit where it is: t and normal as at size 1.
// A vertex no face uses does not decide.
TEST(parser_coordinates_beyond_the_range_are_held_scaled) {
    namespace fs = std::filesystem;
    const auto stamp = std::chrono::steady_clock::now().time_since_epoch().count();
    const fs::path dir = fs::temp_directory_path() / ("raycast_unit_range_" + std::to_string(stamp));
    fs::create_directories(dir);
    char buffer[64];
    const auto write = [&](Real value) { return std::string(buffer, std::to_chars(buffer, buffer + 64, value).ptr); };
    try {
        for (const int exponent : {3 * kCoordinateExponentLimit, -3 * kCoordinateExponentLimit}) {
            const Real size = std::ldexp(Real(1), exponent);
            const std::string b = write(size), far = write(10 * size);
            std::ofstream(dir / "far.obj") << "v 0 0 0\nv " << b << " 0 0\nv 0 " << b << " 0\nf 1 2 3\n";
            const std::string text =
                "PerspectiveCamera { center 0 0 " + far + " direction 0 0 -1 up 0 1 0 angle 30 width 8 height 8 }\n" +
                kOneMaterial + "Group { numObjects 2 MaterialIndex 0\n" +
                "Triangle { vertex0 0 0 0 vertex1 0 " + b + " 0 vertex2 " + b + " 0 0 }\n" +
                "Transform { Translate " + b + " 0 0 TriangleMesh { obj_file far.obj } } }\n";
            const Scene scene = SceneParser(text, "range.txt", dir).parse();
            const auto& objects = scene.group->objects();
            CHECK_EQ(std::string(objects[0]->kind()), std::string("RangeScale"));
            const auto& moved = dynamic_cast<const Transform&>(*objects[1]);
            CHECK_EQ(std::string(moved.child().kind()), std::string("RangeScale"));
            const SceneBvh bvh(*scene.group, 2);
            for (const Real x : {Real(0.25), Real(1.25)}) {
                const Ray ray{{x * size, Real(0.25) * size, 10 * size}, kDownZ};
                Hit plain, accelerated;
                CHECK(scene.group->intersect(ray, plain));
                CHECK(bvh.intersect(ray, accelerated));
                CHECK_EQ(plain.t, 10 * size);
                CHECK_EQ(accelerated.t, plain.t);
                CHECK_VEC_NEAR(plain.normal, Vec3(0, 0, x < 1 ? -1 : 1), kTol);
            }
        }
        // Faces at size 1 beside an unused vertex far out: held as they are.
        std::ofstream(dir / "stray.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nv "
                                         << write(std::ldexp(Real(1), 3 * kCoordinateExponentLimit)) << " 0 0\nf 1 2 3\n";
        const Scene stray = SceneParser(sceneWith("TriangleMesh { obj_file stray.obj }", 1), "stray.txt", dir).parse();
        CHECK_EQ(std::string(stray.group->objects()[0]->kind()), std::string("TriangleMesh"));
        CHECK_NEAR(cast(stray, {0.25, 0.25, 10}, kDownZ).t, 10, kTol);
    } catch (const Error& e) {
        check::fail(__FILE__, __LINE__, e.what());
    }
    std::error_code ec;
    fs::remove_all(dir, ec);
}

// ---------------------------------------------------------------- materials

TEST(parser_material_index_scopes_across_nesting) {
    // MaterialIndex holds for every following object in file order, into and
    // out of Groups and Transforms, until the next MaterialIndex.
    const std::string text = kCamera +
                             "Materials { numMaterials 3\n"
                             "  Material { diffuseColor 1 0 0 }\n"
                             "  Material { diffuseColor 0 1 0 }\n"
                             "  Material { diffuseColor 0 0 1 }\n"
                             "}\n"
                             "Group {\n"
                             "  numObjects 4\n"
                             "  MaterialIndex 1\n"
                             "  Group {\n"
                             "    numObjects 2\n"
                             "    Sphere { center 0 0 0 radius 0.5 }\n"    // A: 1
                             "    MaterialIndex 2\n"
                             "    Sphere { center 3 0 0 radius 0.5 }\n"    // B: 2
                             "  }\n"
                             "  Sphere { center 6 0 0 radius 0.5 }\n"      // C: 2 (not restored)
                             "  Transform { Translate 9 0 0 Group {\n"
                             "    numObjects 2\n"
                             "    Sphere { center 0 0 0 radius 0.5 }\n"    // D: 2, at x = 9
                             "    MaterialIndex 0\n"
                             "    Sphere { center 0 3 0 radius 0.5 }\n"    // E: 0, at (9,3)
                             "  } }\n"
                             "  Sphere { center 12 0 0 radius 0.5 }\n"     // F: 0
                             "}\n";
    const Scene s = parseText(text);
    struct Expect {
        Vec3 at;
        int material;
    };
    const Expect expects[] = {{{0, 0, 10}, 1}, {{3, 0, 10}, 2}, {{6, 0, 10}, 2},
                              {{9, 0, 10}, 2}, {{9, 3, 10}, 0}, {{12, 0, 10}, 0}};
    for (const Expect& e : expects) {
        const Hit h = cast(s, e.at, kDownZ);
        CHECK(h.found());
        CHECK_NEAR(h.t, 9.5, kTol);
        CHECK_EQ(h.material, e.material);
    }
    CHECK_EQ(s.materials.size(), std::size_t(3));
    CHECK(s.materials[2].diffuseColor == Vec3(0, 0, 1));
}

TEST(parser_material_index_applies_to_every_object_kind) {
    const std::string text = kCamera +
                             "Materials { numMaterials 2 Material { } Material { } }\n"
                             "Group { numObjects 3\n"
                             "  MaterialIndex 1\n"
                             "  Transform { Translate 0 0 -1 Plane { normal 0 0 1 offset -5 } }\n"
                             "  MaterialIndex 0\n"
                             "  Triangle { vertex0 2 0 0 vertex1 3 0 0 vertex2 2 1 0 }\n"
                             "  MaterialIndex 1\n"
                             "  MaterialIndex 0\n"
                             "  Sphere { center -3 0 0 radius 1 }\n"
                             "}\n";
    const Scene s = parseText(text);
    const Hit plane = cast(s, {0, 5, 10}, kDownZ);
    CHECK_NEAR(plane.t, 16, kTol);  // z = -6
    CHECK_EQ(plane.material, 1);
    const Hit tri = cast(s, {2.25, 0.25, 10}, kDownZ);
    CHECK_NEAR(tri.t, 10, kTol);
    CHECK_EQ(tri.material, 0);
    const Hit sphere = cast(s, {-3, 0, 10}, kDownZ);
    CHECK_NEAR(sphere.t, 9, kTol);
    CHECK_EQ(sphere.material, 0);  // the last of two consecutive MaterialIndex lines
}

TEST(parser_defaults) {
    const std::string text = kCamera +
                             "Materials { numMaterials 2\n"
                             "  Material { }\n"
                             "  PhongMaterial { diffuseColor 0.25 0.5 0.75 }\n"
                             "}\n"
                             "Group { numObjects 0 }\n";
    const Scene s = parseText(text);
    // No Background block: 0.5 grey. No Lights block: none.
    CHECK(s.background == Vec3(0.5, 0.5, 0.5));
    CHECK(s.lights.empty());
    CHECK_EQ(s.materials.size(), std::size_t(2));
    // An empty material: diffuse 1 1 1, specular 0 0 0, shininess 0.
    CHECK(s.materials[0].diffuseColor == Vec3(1, 1, 1));
    CHECK(s.materials[0].specularColor == Vec3(0, 0, 0));
    CHECK_EQ(s.materials[0].shininess, Real(0));
    CHECK(s.materials[1].diffuseColor == Vec3(0.25, 0.5, 0.75));
    CHECK(s.materials[1].specularColor == Vec3(0, 0, 0));
    CHECK_EQ(s.materials[1].shininess, Real(0));
    CHECK(s.group->objects().empty());
}

TEST(parser_background_lights_and_material_fields) {
    const std::string text = kCamera +
                             "Lights { numLights 2\n"
                             "  DirectionalLight { direction 0 0 -2 color 0.8 0.7 0.6 }\n"
                             "  PointLight { position 0 3 4 color 1 1 1 }\n"
                             "}\n"
                             "Background { color 0.1 0.2 0.3 }\n"
                             "Materials { numMaterials 1\n"
                             "  PhongMaterial { diffuseColor 0.1 0.4 0.1 specularColor 0.6 0.5 0.4 shininess 16 }\n"
                             "}\n"
                             "Group { numObjects 0 }\n";
    const Scene s = parseText(text);
    CHECK(s.background == Vec3(0.1, 0.2, 0.3));
    CHECK_EQ(s.lights.size(), std::size_t(2));
    if (s.lights.size() == 2) {
        // A directional light travelling along -z shines from +z.
        CHECK_VEC_NEAR(s.lights[0]->directionFrom({5, 5, 5}), Vec3(0, 0, 1), kTol);
        CHECK(s.lights[0]->color() == Vec3(0.8, 0.7, 0.6));
        CHECK_VEC_NEAR(s.lights[1]->directionFrom({0, 0, 0}), Vec3(0, 0.6, 0.8), kTol);
    }
    CHECK(s.materials[0].diffuseColor == Vec3(0.1, 0.4, 0.1));
    CHECK(s.materials[0].specularColor == Vec3(0.6, 0.5, 0.4));
    CHECK_EQ(s.materials[0].shininess, Real(16));
}

// ---------------------------------------------------------------- lexical details

TEST(parser_glued_braces) {
    const std::string text =
        "PerspectiveCamera{center 0 0 10 direction 0 0 -1 up 0 1 0 angle 30 width 8 height 6}\n"
        "Materials{numMaterials 1 PhongMaterial{diffuseColor 0.1 0.2 0.3 specularColor 0.4 0.5 0.6 shininess 20}}\n"
        "Group{numObjects 1 MaterialIndex 0 Transform{Translate 1 0 0 Sphere{center 0 0 0 radius 1}}}";
    const Scene s = parseText(text);
    CHECK_EQ(s.materials[0].shininess, Real(20));
    CHECK(s.materials[0].specularColor == Vec3(0.4, 0.5, 0.6));
    CHECK_EQ(s.camera.width(), 8);
    CHECK_EQ(s.camera.height(), 6);
    CHECK_NEAR(cast(s, {1, 0, 10}, kDownZ).t, 9, kTol);
}

TEST(parser_comments) {
    const std::string text =
        "# a scene\n"
        "PerspectiveCamera { # the camera\n"
        "  center 0 0 10 # where\n"
        "  direction 0 0 -1\n"
        "  up 0 1 0\n"
        "  angle 30#glued comment\n"
        "  width 8 height 8\n"
        "}\n"
        "# Group { numObjects 5 }\n"
        "Materials { numMaterials 1 Material { diffuseColor 1 0 0 } }\n"
        "Group { numObjects 1 MaterialIndex 0\n"
        "  # Sphere { center 0 0 0 radius 5 }\n"
        "  Sphere { center 0 0 0 radius 1 } # radius 1, not 5\n"
        "}\n"
        "# trailing comment without newline";
    const Scene s = parseText(text);
    CHECK_EQ(s.group->objects().size(), std::size_t(1));
    CHECK_NEAR(cast(s, {0, 0, 10}, kDownZ).t, 9, kTol);
    CHECK(s.materials[0].diffuseColor == Vec3(1, 0, 0));
}

TEST(parser_crlf_and_tabs) {
    std::string text = sceneWith("Transform {\n Translate 0 0 -1\n Sphere {\n center 0 0 0\n radius 2\n }\n}", 1);
    std::string converted;
    for (const char c : text) {
        if (c == '\n')
            converted += "\r\n";
        else if (c == ' ')
            converted += '\t';
        else
            converted += c;
    }
    const Scene s = parseText(converted);
    // Centre (0,0,-1), radius 2: entered at z = 1, t = 9.
    CHECK_NEAR(cast(s, {0, 0, 10}, kDownZ).t, 9, kTol);
    CHECK_EQ(s.camera.width(), 8);
    // CR-only line ends are white space too.
    std::string crOnly;
    for (const char c : text) crOnly += c == '\n' ? '\r' : c;
    CHECK_NEAR(cast(parseText(crOnly), {0, 0, 10}, kDownZ).t, 9, kTol);
}

TEST(parser_blocks_in_any_order) {
    const std::string text =
        "Group { numObjects 1 MaterialIndex 1 Sphere { center 0 0 0 radius 1 } }\n"
        "Background { color 0 0.25 0 }\n"
        "Materials { numMaterials 2 Material { diffuseColor 1 0 0 } Material { diffuseColor 0 0 1 } }\n"
        "Lights { numLights 1 DirectionalLight { direction 0 -1 0 color 1 1 1 } }\n" +
        kCamera;
    const Scene s = parseText(text);
    const Hit h = cast(s, {0, 0, 10}, kDownZ);
    CHECK_EQ(h.material, 1);
    CHECK(s.background == Vec3(0, 0.25, 0));
    CHECK_EQ(s.lights.size(), std::size_t(1));
    CHECK_EQ(s.camera.width(), 8);
    CHECK_VEC_NEAR(s.camera.generateRay(4, 4).direction, Vec3(0, 0, -1), kTol);
}

TEST(parser_number_forms) {
    const std::string text =
        "PerspectiveCamera { center +0 0 10 direction -.16 -.12 -.5 up 0 +1 0 angle 3e1 width 8 height 8 }\n"
        "Background { color +.25 1e-1 -0 }\n" +
        kOneMaterial +
        "Group { numObjects 1 MaterialIndex +0 Sphere { center +2 -.5 0 radius .5 } }\n";
    const Scene s = parseText(text);
    CHECK(s.background == Vec3(0.25, 0.1, 0));
    // Sphere at (2, -0.5, 0) radius 0.5: entered at z = 0.5, t = 9.5.
    const Hit h = cast(s, {2, -0.5, 10}, kDownZ);
    CHECK(h.found());
    CHECK_NEAR(h.t, 9.5, kTol);
    // The centre pixel looks along normalize(-.16, -.12, -.5) = (-.16, -.12, -.5) / sqrt(0.29).
    const double len = std::sqrt(0.29);
    CHECK_VEC_NEAR(s.camera.generateRay(4, 4).direction, Vec3(-0.16 / len, -0.12 / len, -0.5 / len), kTol);
}

// ---------------------------------------------------------------- errors

TEST(parser_errors_point_at_the_token) {
    // MaterialIndex 3 with 1 material.
    const std::string bad = kCamera + kOneMaterial + "Group {\n    numObjects 1\n    MaterialIndex 3\n" +
                            "    Sphere { center 0 0 0 radius 1 }\n}\n";
    // kCamera is 8 lines and kOneMaterial 4, so "MaterialIndex 3" is line 15.
    CHECK_THROWS(parseText(bad), InputError, "test.txt:15:19");
    CHECK_THROWS(parseText(bad), InputError, "out of range");
    // An object before any MaterialIndex.
    CHECK_THROWS(parseText(kCamera + kOneMaterial + "Group { numObjects 1 Sphere { center 0 0 0 radius 1 } }"),
                 InputError, "test.txt:13:22");
    // numObjects disagreeing with the objects given.
    CHECK_THROWS(parseText(sceneWith("Sphere { center 0 0 0 radius 1 }", 2)), InputError, "numObjects");
    // Missing camera.
    CHECK_THROWS(parseText(kOneMaterial + "Group { numObjects 0 }"), InputError, "PerspectiveCamera");
}

CHECK_MAIN()
