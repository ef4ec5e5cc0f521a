// parseObj: face forms, negative indices, fan triangulation, ignored
// statements, line ends, and errors with line:col.
#include <array>
#include <charconv>
#include <cmath>
#include <limits>
#include <string>

#include "raycast/core/error.h"
#include "raycast/io/obj_loader.h"
#include "unit_helpers.h"

using namespace raycast;

namespace {

using Face = std::array<int, 3>;

const std::string kTriangle = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
const std::string kSquare = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n";

bool facesAre(const ObjResult& r, std::initializer_list<Face> expected) {
    if (r.mesh.faces.size() != expected.size()) return false;
    std::size_t i = 0;
    for (const Face& f : expected)
        if (r.mesh.faces[i++] != f) return false;
    return true;
}

}  // namespace

TEST(obj_plain_indices) {
    const ObjResult r = parseObj(kTriangle + "f 1 2 3\n", "m.obj");
    CHECK_EQ(r.mesh.vertices.size(), std::size_t(3));
    CHECK(r.mesh.vertices[1] == Vec3(1, 0, 0));
    CHECK(r.mesh.vertices[2] == Vec3(0, 1, 0));
    CHECK(facesAre(r, {{0, 1, 2}}));
    CHECK_EQ(r.degenerateFaces, 0);
}

TEST(obj_vertex_number_forms) {
    const ObjResult r = parseObj("v -1.5 +2 .25\nv 1e1 -0 3.\nv 1 2 3 1\n"
                                 "f 1 2 3\n",
                                 "m.obj");
    CHECK(r.mesh.vertices[0] == Vec3(-1.5, 2, 0.25));
    CHECK(r.mesh.vertices[1] == Vec3(10, 0, 3));
    CHECK(r.mesh.vertices[2] == Vec3(1, 2, 3));  // the optional w is dropped
}

TEST(obj_slash_forms) {
    const std::string head = kTriangle + "vt 0 0\nvt 1 0\nvt 0 1\nvn 0 0 1\n";
    CHECK(facesAre(parseObj(head + "f 1/1 2/2 3/3\n", "m.obj"), {{0, 1, 2}}));
    CHECK(facesAre(parseObj(head + "f 1/1/1 2/2/1 3/3/1\n", "m.obj"), {{0, 1, 2}}));
    CHECK(facesAre(parseObj(head + "f 1//1 2//1 3//1\n", "m.obj"), {{0, 1, 2}}));
    // Mixed on one line, reordered.
    CHECK(facesAre(parseObj(head + "f 3//1 1/1 2/2/1\n", "m.obj"), {{2, 0, 1}}));
}

TEST(obj_negative_indices_count_back_from_the_vertices_so_far) {
    // After three vertices -3 -2 -1 are 1 2 3; after six, -3 -2 -1 are 4 5 6.
    const std::string text = kTriangle + "f -3 -2 -1\n" + "v 0 0 1\nv 1 0 1\nv 0 1 1\n" + "f -3 -2 -1\n" +
                             "f -1 -2 -6\n" + "f -1/1 -2//1 1\n";
    const ObjResult r = parseObj(text + "vt 0 0\n", "m.obj");
    CHECK(facesAre(r, {{0, 1, 2}, {3, 4, 5}, {5, 4, 0}, {5, 4, 0}}));
}

TEST(obj_polygons_are_fan_triangulated) {
    CHECK(facesAre(parseObj(kSquare + "f 1 2 3 4\n", "m.obj"), {{0, 1, 2}, {0, 2, 3}}));
    // A pentagon: (0,1,2) (0,2,3) (0,3,4).
    const std::string pentagon = "v 0 0 0\nv 2 0 0\nv 3 1 0\nv 1 3 0\nv -1 1 0\nf 1 2 3 4 5\n";
    CHECK(facesAre(parseObj(pentagon, "m.obj"), {{0, 1, 2}, {0, 2, 3}, {0, 3, 4}}));
    // Slash forms in a quad, starting elsewhere.
    CHECK(facesAre(parseObj(kSquare + "f 2/1 3/1 4/1 1/1\n", "m.obj"), {{1, 2, 3}, {1, 3, 0}}));
}

TEST(obj_degenerate_faces_are_dropped_and_counted) {
    // 1 2 3 is a real triangle; in the fan of 1 2 3 5, (1,3,5) is collinear
    // because vertex 5 = (2,2,0) lies on the line through (0,0,0) and (1,1,0).
    const std::string text = kSquare + "v 2 2 0\nf 1 2 3 5\nf 1 1 2\n";
    const ObjResult r = parseObj(text, "m.obj");
    CHECK(facesAre(r, {{0, 1, 2}}));
    CHECK_EQ(r.degenerateFaces, 2);
    CHECK_THROWS(parseObj(kTriangle + "f 1 1 2\n", "deg.obj"), InputError, "degenerate");
}

// Sides so small that the squares of their lengths underflow to zero (below
// the square root of the least denormal): a triangle of them still spans an
// area, and three such points on a line still do not. The largest coordinate
// of any vertex, used by a face or not, is counted (the parser's range scale).
TEST(obj_tiny_faces_keep_their_area) {
    const Real side = std::sqrt(std::numeric_limits<Real>::denorm_min()) / 4;
    char buffer[64];
    const auto write = [&](Real value) { return std::string(buffer, std::to_chars(buffer, buffer + 64, value).ptr); };
    const std::string s = write(side), twice = write(2 * side);
    CHECK(cross(Vec3{side, 0, 0}, Vec3{0, side, 0}) == Vec3{});  // what made them look degenerate
    const std::string text = "v 0 0 0\nv " + s + " 0 0\nv 0 " + s + " 0\nv " + twice + " 0 0\nv 0 0 -3\n"
                             "f 1 2 3\nf 1 2 4\n";
    const ObjResult r = parseObj(text, "tiny.obj");
    CHECK(facesAre(r, {{0, 1, 2}}));
    CHECK_EQ(r.degenerateFaces, 1);
    CHECK_EQ(r.largestCoordinate, Real(3));
}

TEST(obj_ignored_statements_comments_and_blank_lines) {
    const std::string text =
        "# a comment\n"
        "mtllib things.mtl\n"
        "o thing\n"
        "g group one\n"
        "\n"
        "   \t \n"
        "v 0 0 0 # trailing comment\n"
        "v 1 0 0\n"
        "vn 0 0 1\n"
        "vt 0.5 0.5\n"
        "s off\n"
        "usemtl red\n"
        "v 0 1 0\n"
        "  f 1 2 3   # indented, with a comment\n";
    const ObjResult r = parseObj(text, "m.obj");
    CHECK_EQ(r.mesh.vertices.size(), std::size_t(3));
    CHECK(facesAre(r, {{0, 1, 2}}));
}

TEST(obj_crlf_and_missing_final_newline) {
    const ObjResult crlf = parseObj("v 0 0 0\r\nv 1 0 0\r\nv 0 1 0\r\nf 1 2 3\r\n", "m.obj");
    CHECK(facesAre(crlf, {{0, 1, 2}}));
    CHECK(crlf.mesh.vertices[2] == Vec3(0, 1, 0));
    const ObjResult noNewline = parseObj("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3", "m.obj");
    CHECK(facesAre(noNewline, {{0, 1, 2}}));
    const ObjResult both = parseObj("v 0 0 0\r\nv 1 0 0\r\nv 0 1 0\r\nf 3 2 1", "m.obj");
    CHECK(facesAre(both, {{2, 1, 0}}));
    // With CRLF the third line is still line 3.
    CHECK_THROWS(parseObj("v 0 0 0\r\nv 1 0 0\r\nf 1 2 0\r\n", "crlf.obj"), InputError, "crlf.obj:3:7");
}

TEST(obj_index_zero_is_an_error_at_its_column) {
    CHECK_THROWS(parseObj(kTriangle + "f 1 2 0\n", "zero.obj"), InputError, "zero.obj:4:7");
    CHECK_THROWS(parseObj(kTriangle + "f 0 2 3\n", "zero.obj"), InputError, "zero.obj:4:3");
    CHECK_THROWS(parseObj(kTriangle + "f 0 2 3\n", "zero.obj"), InputError, "out of range");
}

TEST(obj_out_of_range_indices) {
    CHECK_THROWS(parseObj(kTriangle + "f 1 2 4\n", "big.obj"), InputError, "big.obj:4:7");
    CHECK_THROWS(parseObj(kTriangle + "f 1 2 4\n", "big.obj"), InputError, "out of range");
    CHECK_THROWS(parseObj(kTriangle + "f 1  -4 2\n", "neg.obj"), InputError, "neg.obj:4:6");
    // A vertex defined only later does not count yet.
    CHECK_THROWS(parseObj("v 0 0 0\nv 1 0 0\nf 1 2 3\nv 0 1 0\n", "late.obj"), InputError, "late.obj:3:7");
    // Slash forms report the corner's column too.
    CHECK_THROWS(parseObj(kTriangle + "f 1/1 2/2 9/3\n", "slash.obj"), InputError, "slash.obj:4:11");
}

TEST(obj_other_errors) {
    CHECK_THROWS(parseObj(kTriangle + "f 1 2\n", "two.obj"), InputError, "two.obj:4");
    CHECK_THROWS(parseObj(kTriangle + "curv 1 2\nf 1 2 3\n", "kw.obj"), InputError, "kw.obj:4:1");
    CHECK_THROWS(parseObj("v 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "short.obj"), InputError, "short.obj:1");
    CHECK_THROWS(parseObj("v 0 zero 0\n", "bad.obj"), InputError, "bad.obj:1:5");
    CHECK_THROWS(parseObj(kTriangle, "empty.obj"), InputError, "no faces");
    CHECK_THROWS(parseObj(kTriangle + "f 1/x 2 3\n", "x.obj"), InputError, "x.obj:4:3");
}

CHECK_MAIN()
