// reference_render.cpp -- independent brute-force reference ray caster.
//
// Used only to cross-check golden images of the main ray caster. It shares no
// code with the main program: one file, C++20 standard library only, double
// precision everywhere, every ray tested against every primitive.
//
// Usage:  reference_render [--depth FILE [NEAR FAR]] [--normals FILE] SCENE.txt OUT.bmp
//
// Besides the colour image OUT.bmp it can write, from the same primary ray and
// the same nearest hit used for shading:
//   * --depth FILE [NEAR FAR]: grey g = (FAR - t) / (FAR - NEAR), t the hit's
//     distance along the unit-length camera ray (world distance): white at
//     NEAR, black at FAR, black for a miss. Without NEAR FAR, NEAR and FAR are
//     the smallest and largest t of any hit in the image; NEAR == FAR makes
//     every hit white;
//   * --normals FILE: (|n.x|, |n.y|, |n.z|) of the unit world-space shading
//     normal, black for a miss.
// Every channel is quantised like the colour image: int(v * 255) truncated
// toward zero, clamped to 0..255, NaN -> 0.
//
// Formula choices (deliberately independent of a "typical" implementation):
//   * ray/sphere: plain quadratic a t^2 + b t + c = 0 with the un-normalised
//     (object-space) direction, smaller positive root preferred;
//   * ray/plane: t = (offset - n.o) / (n.d) with the normal as written;
//   * ray/triangle: 3x3 linear system for (beta, gamma, t) solved by Cramer's
//     rule with explicitly expanded 3x3 determinants;
//   * transforms: nested transforms are flattened into one world matrix per
//     primitive, inverted once by the cofactor / adjugate method; the ray is
//     mapped into object space (direction not renormalised, so t is world t);
//   * normals: transpose(M^-1) * n, then normalised.
//
// Build: g++ -std=c++20 -O2 -Wall -Wextra -o reference_render reference_render.cpp

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

[[noreturn]] void fail(const std::string& msg) { throw std::runtime_error(msg); }

// ---------------------------------------------------------------- vectors
struct V3 {
    double x = 0, y = 0, z = 0;
};
V3 operator+(V3 a, V3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
V3 operator-(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
V3 operator-(V3 a) { return {-a.x, -a.y, -a.z}; }
V3 operator*(double s, V3 a) { return {s * a.x, s * a.y, s * a.z}; }
V3 hadamard(V3 a, V3 b) { return {a.x * b.x, a.y * b.y, a.z * b.z}; }
double dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
V3 cross(V3 a, V3 b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
V3 unit(V3 a) {
    double l = std::sqrt(dot(a, a));
    return {a.x / l, a.y / l, a.z / l};
}

// Determinant of the 3x3 matrix whose COLUMNS are c0, c1, c2 (cofactor
// expansion along the first row, written out).
double det3cols(V3 c0, V3 c1, V3 c2) {
    return c0.x * (c1.y * c2.z - c2.y * c1.z)
         - c1.x * (c0.y * c2.z - c2.y * c0.z)
         + c2.x * (c0.y * c1.z - c1.y * c0.z);
}

// ---------------------------------------------------------------- 4x4 matrices
struct M4 {
    double e[4][4];  // e[row][col]
};

M4 identity() {
    M4 m{};
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) m.e[i][j] = (i == j) ? 1.0 : 0.0;
    return m;
}

M4 matmul(const M4& a, const M4& b) {
    M4 r{};
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) {
            double s = 0;
            for (int k = 0; k < 4; ++k) s += a.e[i][k] * b.e[k][j];
            r.e[i][j] = s;
        }
    return r;
}

// Minor of a 4x4: determinant of the 3x3 left after deleting row r, column c.
double minor4(const M4& m, int r, int c) {
    double s[3][3];
    int ii = 0;
    for (int i = 0; i < 4; ++i) {
        if (i == r) continue;
        int jj = 0;
        for (int j = 0; j < 4; ++j) {
            if (j == c) continue;
            s[ii][jj++] = m.e[i][j];
        }
        ++ii;
    }
    return s[0][0] * (s[1][1] * s[2][2] - s[1][2] * s[2][1])
         - s[0][1] * (s[1][0] * s[2][2] - s[1][2] * s[2][0])
         + s[0][2] * (s[1][0] * s[2][1] - s[1][1] * s[2][0]);
}

// Inverse by the adjugate: inv[i][j] = cofactor(j, i) / det.
M4 inverse(const M4& m) {
    double cof[4][4];
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c)
            cof[r][c] = (((r + c) % 2) ? -1.0 : 1.0) * minor4(m, r, c);
    double det = 0;
    for (int c = 0; c < 4; ++c) det += m.e[0][c] * cof[0][c];
    if (det == 0 || !std::isfinite(det)) fail("singular transform matrix");
    M4 inv{};
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) inv.e[i][j] = cof[j][i] / det;
    return inv;
}

V3 xformPoint(const M4& m, V3 p) {  // affine: w = 1, bottom row ignored
    return {m.e[0][0] * p.x + m.e[0][1] * p.y + m.e[0][2] * p.z + m.e[0][3],
            m.e[1][0] * p.x + m.e[1][1] * p.y + m.e[1][2] * p.z + m.e[1][3],
            m.e[2][0] * p.x + m.e[2][1] * p.y + m.e[2][2] * p.z + m.e[2][3]};
}
V3 xformDir(const M4& m, V3 d) {  // w = 0
    return {m.e[0][0] * d.x + m.e[0][1] * d.y + m.e[0][2] * d.z,
            m.e[1][0] * d.x + m.e[1][1] * d.y + m.e[1][2] * d.z,
            m.e[2][0] * d.x + m.e[2][1] * d.y + m.e[2][2] * d.z};
}
V3 xformTransposed(const M4& m, V3 n) {  // transpose(m) * n (upper 3x3)
    return {m.e[0][0] * n.x + m.e[1][0] * n.y + m.e[2][0] * n.z,
            m.e[0][1] * n.x + m.e[1][1] * n.y + m.e[2][1] * n.z,
            m.e[0][2] * n.x + m.e[1][2] * n.y + m.e[2][2] * n.z};
}

const double kPi = 3.14159265358979323846;
double rad(double deg) { return deg * kPi / 180.0; }

M4 rotationAbout(V3 axis, double deg) {  // Rodrigues, right-handed
    V3 a = unit(axis);
    double c = std::cos(rad(deg)), s = std::sin(rad(deg)), k = 1 - c;
    M4 m = identity();
    m.e[0][0] = c + a.x * a.x * k;
    m.e[0][1] = a.x * a.y * k - a.z * s;
    m.e[0][2] = a.x * a.z * k + a.y * s;
    m.e[1][0] = a.y * a.x * k + a.z * s;
    m.e[1][1] = c + a.y * a.y * k;
    m.e[1][2] = a.y * a.z * k - a.x * s;
    m.e[2][0] = a.z * a.x * k - a.y * s;
    m.e[2][1] = a.z * a.y * k + a.x * s;
    m.e[2][2] = c + a.z * a.z * k;
    return m;
}

M4 rotX(double deg) {
    double c = std::cos(rad(deg)), s = std::sin(rad(deg));
    M4 m = identity();
    m.e[1][1] = c; m.e[1][2] = -s;
    m.e[2][1] = s; m.e[2][2] = c;
    return m;
}
M4 rotY(double deg) {
    double c = std::cos(rad(deg)), s = std::sin(rad(deg));
    M4 m = identity();
    m.e[0][0] = c;  m.e[0][2] = s;
    m.e[2][0] = -s; m.e[2][2] = c;
    return m;
}
M4 rotZ(double deg) {
    double c = std::cos(rad(deg)), s = std::sin(rad(deg));
    M4 m = identity();
    m.e[0][0] = c; m.e[0][1] = -s;
    m.e[1][0] = s; m.e[1][1] = c;
    return m;
}
M4 scaling(V3 s) {
    M4 m = identity();
    m.e[0][0] = s.x; m.e[1][1] = s.y; m.e[2][2] = s.z;
    return m;
}
M4 translation(V3 t) {
    M4 m = identity();
    m.e[0][3] = t.x; m.e[1][3] = t.y; m.e[2][3] = t.z;
    return m;
}

// ---------------------------------------------------------------- scene data
struct Material {
    V3 kd{1, 1, 1};
    V3 ks{0, 0, 0};
    double shininess = 0;
};

struct Light {
    bool directional = true;
    V3 vec;    // direction (directional) or position (point)
    V3 color;
};

enum class Kind { Sphere, Plane, Triangle };

struct Prim {
    Kind kind = Kind::Sphere;
    V3 a, b, c;        // sphere: a = centre; plane: a = normal; triangle: a, b, c
    double s = 0;      // sphere radius or plane offset
    int material = -1; // -1: no MaterialIndex seen yet -> default material
    bool transformed = false;
    M4 inv{};          // world -> object (only if transformed)
};

struct Scene {
    bool haveCamera = false;
    V3 camCenter, camDir, camUp;
    double camAngle = 0;
    long width = 0, height = 0;
    std::vector<Light> lights;
    V3 background{0.5, 0.5, 0.5};
    std::vector<Material> materials;
    std::vector<Prim> prims;
};

// ---------------------------------------------------------------- tokenizer
std::vector<std::string> tokenize(const std::string& text) {
    std::vector<std::string> out;
    std::string cur;
    auto flush = [&] {
        if (!cur.empty()) out.push_back(cur);
        cur.clear();
    };
    for (std::size_t i = 0; i < text.size(); ++i) {
        char ch = text[i];
        if (ch == '#') {
            flush();
            while (i < text.size() && text[i] != '\n') ++i;
        } else if (ch == '{' || ch == '}') {
            flush();
            out.emplace_back(1, ch);
        } else if (ch == ' ' || ch == '\t' || ch == '\r' || ch == '\n' || ch == '\f' ||
                   ch == '\v') {
            flush();
        } else {
            cur.push_back(ch);
        }
    }
    flush();
    return out;
}

std::string readFile(const std::filesystem::path& p) {
    std::ifstream in(p, std::ios::binary);
    if (!in) fail("cannot open file: " + p.string());
    std::ostringstream ss;
    ss << in.rdbuf();
    if (in.bad()) fail("error reading file: " + p.string());
    return ss.str();
}

bool parseDouble(const std::string& s, double& v) {
    if (s.empty()) return false;
    const char* b = s.c_str();
    char* e = nullptr;
    v = std::strtod(b, &e);
    return e == b + s.size() && std::isfinite(v);
}

// ---------------------------------------------------------------- OBJ loader
void loadObj(const std::filesystem::path& path, std::vector<std::array<V3, 3>>& tris) {
    std::string text = readFile(path);
    std::istringstream in(text);
    std::string line;
    std::vector<V3> verts;
    long lineNo = 0;
    while (std::getline(in, line)) {
        ++lineNo;
        auto hash = line.find('#');
        if (hash != std::string::npos) line.erase(hash);
        for (char& ch : line)
            if (ch == '\r' || ch == '\t' || ch == '\f' || ch == '\v') ch = ' ';
        std::istringstream ls(line);
        std::string head;
        if (!(ls >> head)) continue;
        auto where = [&] { return path.string() + ":" + std::to_string(lineNo); };
        if (head == "v") {
            std::string sx, sy, sz;
            V3 p;
            if (!(ls >> sx >> sy >> sz) || !parseDouble(sx, p.x) || !parseDouble(sy, p.y) ||
                !parseDouble(sz, p.z))
                fail("bad vertex line at " + where());
            verts.push_back(p);
        } else if (head == "f") {
            std::vector<std::size_t> idx;
            std::string item;
            while (ls >> item) {
                std::string first = item.substr(0, item.find('/'));
                char* e = nullptr;
                long k = std::strtol(first.c_str(), &e, 10);
                if (first.empty() || *e != '\0') fail("bad face index at " + where());
                long n = static_cast<long>(verts.size());
                long zeroBased = (k > 0) ? k - 1 : n + k;  // negative: relative to end
                if (k == 0 || zeroBased < 0 || zeroBased >= n)
                    fail("face index out of range at " + where());
                idx.push_back(static_cast<std::size_t>(zeroBased));
            }
            for (std::size_t q = 2; q < idx.size(); ++q)  // fan triangulation
                tris.push_back({verts[idx[0]], verts[idx[q - 1]], verts[idx[q]]});
        }
        // every other line type is ignored
    }
}

// ---------------------------------------------------------------- scene parser
class Parser {
public:
    Parser(std::vector<std::string> toks, std::filesystem::path sceneDir, Scene& scene)
        : t_(std::move(toks)), dir_(std::move(sceneDir)), sc_(scene) {}

    void parseAll() {
        while (pos_ < t_.size()) {
            std::string kw = next();
            if (kw == "PerspectiveCamera") parseCamera();
            else if (kw == "Lights") parseLights();
            else if (kw == "Background") parseBackground();
            else if (kw == "Materials") parseMaterials();
            else if (kw == "Group") {
                Ctx ctx;
                parseGroup(ctx);
            } else fail("unexpected top-level token '" + kw + "'");
        }
    }

private:
    struct Ctx {
        bool transformed = false;
        M4 world = identity();
        M4 inv = identity();
    };

    std::vector<std::string> t_;
    std::size_t pos_ = 0;
    std::filesystem::path dir_;
    Scene& sc_;
    int curMat_ = -1;

    std::string next() {
        if (pos_ >= t_.size()) fail("unexpected end of scene file");
        return t_[pos_++];
    }
    const std::string& peek() const {
        static const std::string empty;
        return pos_ < t_.size() ? t_[pos_] : empty;
    }
    void expect(const std::string& s) {
        std::string g = next();
        if (g != s) fail("expected '" + s + "' but found '" + g + "'");
    }
    double number() {
        std::string s = next();
        double v;
        if (!parseDouble(s, v)) fail("expected a number but found '" + s + "'");
        return v;
    }
    long integer() {
        double v = number();
        if (v != std::floor(v) || std::fabs(v) > 1e9) fail("expected an integer");
        return static_cast<long>(v);
    }
    V3 vec3() {
        V3 v;
        v.x = number();
        v.y = number();
        v.z = number();
        return v;
    }

    void parseCamera() {
        expect("{");
        bool c = false, d = false, u = false, a = false, w = false, h = false;
        while (true) {
            std::string kw = next();
            if (kw == "}") break;
            if (kw == "center") { sc_.camCenter = vec3(); c = true; }
            else if (kw == "direction") { sc_.camDir = vec3(); d = true; }
            else if (kw == "up") { sc_.camUp = vec3(); u = true; }
            else if (kw == "angle") { sc_.camAngle = number(); a = true; }
            else if (kw == "width") { sc_.width = integer(); w = true; }
            else if (kw == "height") { sc_.height = integer(); h = true; }
            else fail("unknown PerspectiveCamera field '" + kw + "'");
        }
        if (!(c && d && u && a && w && h)) fail("PerspectiveCamera is missing a field");
        if (sc_.width <= 0 || sc_.height <= 0 || sc_.width > 100000 || sc_.height > 100000)
            fail("bad image size");
        sc_.haveCamera = true;
    }

    void parseLights() {
        expect("{");
        while (true) {
            std::string kw = next();
            if (kw == "}") break;
            if (kw == "numLights") { (void)integer(); continue; }
            Light L;
            if (kw == "DirectionalLight") L.directional = true;
            else if (kw == "PointLight") L.directional = false;
            else fail("unknown light type '" + kw + "'");
            expect("{");
            bool haveVec = false;
            while (true) {
                std::string f = next();
                if (f == "}") break;
                if (f == "direction" && L.directional) { L.vec = vec3(); haveVec = true; }
                else if (f == "position" && !L.directional) { L.vec = vec3(); haveVec = true; }
                else if (f == "color") L.color = vec3();
                else fail("unknown light field '" + f + "'");
            }
            if (!haveVec) fail("light without direction/position");
            sc_.lights.push_back(L);
        }
    }

    void parseBackground() {
        expect("{");
        while (true) {
            std::string kw = next();
            if (kw == "}") break;
            if (kw == "color") sc_.background = vec3();
            else fail("unknown Background field '" + kw + "'");
        }
    }

    void parseMaterials() {
        expect("{");
        while (true) {
            std::string kw = next();
            if (kw == "}") break;
            if (kw == "numMaterials") { (void)integer(); continue; }
            if (kw != "Material" && kw != "PhongMaterial")
                fail("unknown material type '" + kw + "'");
            expect("{");
            Material m;
            while (true) {
                std::string f = next();
                if (f == "}") break;
                if (f == "diffuseColor") m.kd = vec3();
                else if (f == "specularColor") m.ks = vec3();
                else if (f == "shininess") m.shininess = number();
                else if (f == "texture") (void)next();  // ignored
                else fail("unknown material field '" + f + "'");
            }
            sc_.materials.push_back(m);
        }
    }

    // After the keyword "Group" has been consumed.
    void parseGroup(const Ctx& ctx) {
        expect("{");
        while (true) {
            std::string kw = next();
            if (kw == "}") break;
            if (kw == "numObjects") { (void)integer(); continue; }
            if (kw == "MaterialIndex") { curMat_ = static_cast<int>(integer()); continue; }
            parseObject(kw, ctx);
        }
    }

    void addPrim(Prim p, const Ctx& ctx) {
        p.material = curMat_;
        p.transformed = ctx.transformed;
        p.inv = ctx.inv;
        sc_.prims.push_back(p);
    }

    void parseObject(const std::string& kw, const Ctx& ctx) {
        if (kw == "Group") {
            parseGroup(ctx);
        } else if (kw == "Sphere") {
            expect("{");
            Prim p;
            p.kind = Kind::Sphere;
            bool c = false, r = false;
            while (true) {
                std::string f = next();
                if (f == "}") break;
                if (f == "center") { p.a = vec3(); c = true; }
                else if (f == "radius") { p.s = number(); r = true; }
                else fail("unknown Sphere field '" + f + "'");
            }
            if (!c || !r) fail("Sphere is missing center or radius");
            addPrim(p, ctx);
        } else if (kw == "Plane") {
            expect("{");
            Prim p;
            p.kind = Kind::Plane;
            bool n = false, o = false;
            while (true) {
                std::string f = next();
                if (f == "}") break;
                if (f == "normal") { p.a = vec3(); n = true; }
                else if (f == "offset") { p.s = number(); o = true; }
                else fail("unknown Plane field '" + f + "'");
            }
            if (!n || !o) fail("Plane is missing normal or offset");
            addPrim(p, ctx);
        } else if (kw == "Triangle") {
            expect("{");
            Prim p;
            p.kind = Kind::Triangle;
            int got = 0;
            while (true) {
                std::string f = next();
                if (f == "}") break;
                if (f == "vertex0") { p.a = vec3(); got |= 1; }
                else if (f == "vertex1") { p.b = vec3(); got |= 2; }
                else if (f == "vertex2") { p.c = vec3(); got |= 4; }
                else fail("unknown Triangle field '" + f + "'");
            }
            if (got != 7) fail("Triangle is missing a vertex");
            addPrim(p, ctx);
        } else if (kw == "TriangleMesh") {
            expect("{");
            std::string file;
            while (true) {
                std::string f = next();
                if (f == "}") break;
                if (f == "obj_file") file = next();
                else fail("unknown TriangleMesh field '" + f + "'");
            }
            if (file.empty()) fail("TriangleMesh without obj_file");
            std::filesystem::path fp(file);
            if (fp.is_relative()) {
                std::filesystem::path alt = dir_ / fp;
                std::error_code ec;
                if (std::filesystem::is_regular_file(alt, ec)) fp = alt;
            }
            std::vector<std::array<V3, 3>> tris;
            loadObj(fp, tris);
            for (const auto& tr : tris) {
                Prim p;
                p.kind = Kind::Triangle;
                p.a = tr[0];
                p.b = tr[1];
                p.c = tr[2];
                addPrim(p, ctx);
            }
        } else if (kw == "Transform") {
            expect("{");
            M4 m = identity();
            bool done = false;
            while (true) {
                std::string f = next();
                if (f == "}") {
                    if (!done) fail("Transform without an object");
                    break;
                }
                if (done) fail("Transform has more than one object ('" + f + "')");
                if (f == "Scale") m = matmul(m, scaling(vec3()));
                else if (f == "UniformScale") { double s = number(); m = matmul(m, scaling({s, s, s})); }
                else if (f == "Translate") m = matmul(m, translation(vec3()));
                else if (f == "XRotate") m = matmul(m, rotX(number()));
                else if (f == "YRotate") m = matmul(m, rotY(number()));
                else if (f == "ZRotate") m = matmul(m, rotZ(number()));
                else if (f == "Rotate") {
                    bool br = (peek() == "{");
                    if (br) expect("{");
                    V3 axis = vec3();
                    double deg = number();
                    if (br) expect("}");
                    if (dot(axis, axis) == 0) fail("Rotate with zero axis");
                    m = matmul(m, rotationAbout(axis, deg));
                } else if (f == "Matrix4f") {
                    bool br = (peek() == "{");
                    if (br) expect("{");
                    M4 q{};
                    for (int k = 0; k < 16; ++k) q.e[k % 4][k / 4] = number();  // column-major
                    if (br) expect("}");
                    m = matmul(q, m);
                } else if (f == "MaterialIndex") {
                    curMat_ = static_cast<int>(integer());
                } else {
                    Ctx child;
                    child.transformed = true;
                    child.world = matmul(ctx.world, m);
                    child.inv = inverse(child.world);
                    parseObject(f, child);
                    done = true;
                }
            }
        } else {
            fail("unknown object type '" + kw + "'");
        }
    }
};

// ---------------------------------------------------------------- intersection
// Returns true and sets t (> 0) and the object-space normal n if hit.
bool hitPrim(const Prim& p, V3 o, V3 d, double& t, V3& n) {
    switch (p.kind) {
    case Kind::Sphere: {
        V3 oc = o - p.a;
        double qa = dot(d, d);
        double qb = 2.0 * dot(oc, d);
        double qc = dot(oc, oc) - p.s * p.s;
        double disc = qb * qb - 4.0 * qa * qc;
        if (disc < 0 || qa == 0) return false;
        double sq = std::sqrt(disc);
        double t1 = (-qb - sq) / (2.0 * qa);
        double t2 = (-qb + sq) / (2.0 * qa);
        if (t1 > 0) t = t1;
        else if (t2 > 0) t = t2;
        else return false;
        V3 hp = o + t * d;
        n = (1.0 / p.s) * (hp - p.a);
        return true;
    }
    case Kind::Plane: {
        double den = dot(p.a, d);
        if (den == 0) return false;
        double tt = (p.s - dot(p.a, o)) / den;
        if (!(tt > 0)) return false;
        t = tt;
        n = unit(p.a);
        return true;
    }
    case Kind::Triangle: {
        // beta (v0 - v1) + gamma (v0 - v2) + t d = v0 - o
        V3 c0 = p.a - p.b, c1 = p.a - p.c, rhs = p.a - o;
        double det = det3cols(c0, c1, d);
        if (det == 0) return false;
        double beta = det3cols(rhs, c1, d) / det;
        double gamma = det3cols(c0, rhs, d) / det;
        double tt = det3cols(c0, c1, rhs) / det;
        if (!(beta >= 0 && gamma >= 0 && beta + gamma <= 1 && tt > 0)) return false;
        t = tt;
        n = unit(cross(p.b - p.a, p.c - p.a));
        return true;
    }
    }
    return false;
}

// ---------------------------------------------------------------- output
void put16(std::vector<unsigned char>& b, std::uint32_t v) {
    b.push_back(static_cast<unsigned char>(v & 0xff));
    b.push_back(static_cast<unsigned char>((v >> 8) & 0xff));
}
void put32(std::vector<unsigned char>& b, std::uint32_t v) {
    for (int k = 0; k < 4; ++k) b.push_back(static_cast<unsigned char>((v >> (8 * k)) & 0xff));
}

unsigned char toByte(double c) {
    double v = c * 255.0;
    if (!(v > 0)) return 0;  // also catches NaN
    if (v >= 255.0) return 255;
    return static_cast<unsigned char>(static_cast<int>(v));  // truncation toward zero
}

void writeBmp(const std::string& path, long w, long h, const std::vector<V3>& px) {
    std::uint32_t rowBytes = static_cast<std::uint32_t>((3 * w + 3) / 4 * 4);
    std::uint32_t dataBytes = rowBytes * static_cast<std::uint32_t>(h);
    std::vector<unsigned char> b;
    b.reserve(54 + dataBytes);
    b.push_back('B');
    b.push_back('M');
    put32(b, 54 + dataBytes);  // file size
    put32(b, 0);               // reserved
    put32(b, 54);              // pixel data offset
    put32(b, 40);              // BITMAPINFOHEADER size
    put32(b, static_cast<std::uint32_t>(w));
    put32(b, static_cast<std::uint32_t>(h));  // positive: bottom-up
    put16(b, 1);               // planes
    put16(b, 24);              // bits per pixel
    put32(b, 0);               // BI_RGB
    put32(b, dataBytes);
    put32(b, 2835);            // 72 dpi
    put32(b, 2835);
    put32(b, 0);
    put32(b, 0);
    for (long j = 0; j < h; ++j) {  // row j = 0 (bottom) first
        std::uint32_t used = 0;
        for (long i = 0; i < w; ++i) {
            const V3& c = px[static_cast<std::size_t>(j * w + i)];
            b.push_back(toByte(c.z));
            b.push_back(toByte(c.y));
            b.push_back(toByte(c.x));
            used += 3;
        }
        for (; used < rowBytes; ++used) b.push_back(0);
    }
    std::ofstream out(path, std::ios::binary);
    if (!out) fail("cannot open output file: " + path);
    out.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
    out.close();
    if (!out) fail("error writing output file: " + path);
}

// ---------------------------------------------------------------- render
// Per pixel (same order as the image): did the primary ray hit, the hit's t
// and the unit world-space shading normal. Filled by render().
struct Aux {
    std::vector<char> hit;
    std::vector<char> plane;  // the nearest hit is on a plane
    std::vector<double> t;
    std::vector<V3> n;
};

std::vector<V3> render(const Scene& sc, Aux& aux) {
    for (const Prim& p : sc.prims)
        if (p.material < -1 || p.material >= static_cast<int>(sc.materials.size()))
            fail("MaterialIndex " + std::to_string(p.material) + " out of range");

    V3 w = unit(sc.camDir);
    V3 hv = unit(cross(w, sc.camUp));
    V3 uv = cross(hv, w);
    double f = static_cast<double>(sc.height) / (2.0 * std::tan(rad(sc.camAngle) / 2.0));
    double halfW = static_cast<double>(sc.width) / 2.0;
    double halfH = static_cast<double>(sc.height) / 2.0;
    const Material defaultMat;

    std::vector<V3> img(static_cast<std::size_t>(sc.width * sc.height));
    aux.hit.assign(img.size(), 0);
    aux.plane.assign(img.size(), 0);
    aux.t.assign(img.size(), 0.0);
    aux.n.assign(img.size(), V3{});
    for (long j = 0; j < sc.height; ++j) {
        for (long i = 0; i < sc.width; ++i) {
            double x = (static_cast<double>(i) - halfW) / f;
            double y = (static_cast<double>(j) - halfH) / f;
            V3 dir = unit(x * hv + y * uv + w);
            V3 org = sc.camCenter;

            bool any = false;
            double best = 0;
            V3 bestN;
            int bestMat = -1;
            bool bestPlane = false;
            for (const Prim& p : sc.prims) {
                V3 o = org, d = dir;
                if (p.transformed) {
                    o = xformPoint(p.inv, org);
                    d = xformDir(p.inv, dir);  // not renormalised: same t as world
                }
                double t;
                V3 n;
                if (!hitPrim(p, o, d, t, n)) continue;
                if (!any || t < best) {
                    any = true;
                    best = t;
                    bestN = p.transformed ? unit(xformTransposed(p.inv, n)) : n;
                    bestMat = p.material;
                    bestPlane = p.kind == Kind::Plane;
                }
            }

            V3 col;
            if (!any) {
                col = sc.background;
            } else {
                const Material& m =
                    bestMat < 0 ? defaultMat : sc.materials[static_cast<std::size_t>(bestMat)];
                V3 hitP = org + best * dir;
                V3 V = -dir;
                for (const Light& L : sc.lights) {
                    V3 toL = L.directional ? -unit(L.vec) : unit(L.vec - hitP);
                    double nl = dot(bestN, toL);
                    V3 R = (2.0 * nl) * bestN - toL;
                    double diff = std::max(0.0, nl);
                    double spec = std::pow(std::max(0.0, dot(R, V)), m.shininess);
                    V3 term = diff * m.kd + spec * m.ks;
                    col = col + hadamard(L.color, term);
                }
            }
            const std::size_t k = static_cast<std::size_t>(j * sc.width + i);
            img[k] = col;
            if (any) {
                aux.hit[k] = 1;
                aux.plane[k] = bestPlane;
                aux.t[k] = best;
                aux.n[k] = bestN;
            }
        }
    }
    return img;
}

// Depth image: g = (FAR - t) / (FAR - NEAR), white (1) at NEAR, black at FAR,
// beyond it and for misses. Without an explicit range NEAR/FAR are the extreme t's of
// the hits on anything but planes, or of all hits when only planes are hit.
std::vector<V3> depthImage(const Aux& aux, bool haveRange, double nearT, double farT) {
    for (const bool skipPlanes : {true, false}) {
        if (haveRange) break;
        for (std::size_t k = 0; k < aux.t.size(); ++k) {
            if (!aux.hit[k] || (skipPlanes && aux.plane[k])) continue;
            if (!haveRange || aux.t[k] < nearT) nearT = aux.t[k];
            if (!haveRange || aux.t[k] > farT) farT = aux.t[k];
            haveRange = true;
        }
    }
    std::vector<V3> img(aux.t.size());
    for (std::size_t k = 0; k < aux.t.size(); ++k) {
        if (!aux.hit[k]) continue;  // black
        // NEAR == FAR: white up to it, black beyond. Long double holds the
        // width of any range of doubles (-1e308 to 1e308) without overflow.
        const long double t = aux.t[k], n = nearT, f = farT;
        const double g = n == f ? (t <= n ? 1.0 : 0.0) : static_cast<double>((f - t) / (f - n));
        img[k] = {g, g, g};
    }
    return img;
}

std::vector<V3> normalImage(const Aux& aux) {
    std::vector<V3> img(aux.n.size());
    for (std::size_t k = 0; k < aux.n.size(); ++k)
        if (aux.hit[k])
            img[k] = {std::fabs(aux.n[k].x), std::fabs(aux.n[k].y), std::fabs(aux.n[k].z)};
    return img;
}

int usage(const char* argv0) {
    std::cerr << "usage: " << (argv0 ? argv0 : "reference_render")
              << " [--depth FILE [NEAR FAR]] [--normals FILE] SCENE.txt OUT.bmp\n";
    return 2;
}

}  // namespace

int main(int argc, char** argv) {
    const char* argv0 = argc > 0 ? argv[0] : nullptr;
    // The last two arguments are SCENE and OUT; everything before is options.
    std::string depthFile, normalsFile;
    bool haveRange = false;
    double nearT = 0, farT = 0;
    if (argc < 3) return usage(argv0);
    const int nOpt = argc - 2;
    for (int a = 1; a < nOpt; ++a) {
        std::string opt = argv[a];
        if (opt == "--depth") {
            if (a + 1 >= nOpt) return usage(argv0);
            depthFile = argv[++a];
            double v;
            if (a + 1 < nOpt && parseDouble(argv[a + 1], v)) {
                if (a + 2 >= nOpt || !parseDouble(argv[a + 2], farT)) return usage(argv0);
                nearT = v;
                haveRange = true;
                a += 2;
            }
        } else if (opt == "--normals") {
            if (a + 1 >= nOpt) return usage(argv0);
            normalsFile = argv[++a];
        } else {
            return usage(argv0);
        }
    }
    try {
        std::filesystem::path scenePath(argv[nOpt]);
        std::string text = readFile(scenePath);
        Scene scene;
        std::filesystem::path dir = scenePath.parent_path();
        Parser parser(tokenize(text), dir, scene);
        parser.parseAll();
        if (!scene.haveCamera) fail("scene has no PerspectiveCamera");
        Aux aux;
        std::vector<V3> img = render(scene, aux);
        writeBmp(argv[nOpt + 1], scene.width, scene.height, img);
        if (!depthFile.empty())
            writeBmp(depthFile, scene.width, scene.height,
                     depthImage(aux, haveRange, nearT, farT));
        if (!normalsFile.empty())
            writeBmp(normalsFile, scene.width, scene.height, normalImage(aux));
    } catch (const std::exception& e) {
        std::cerr << "reference_render: error: " << e.what() << "\n";
        return 1;
    }
    return 0;
}
