#include "raycast/io/scene_parser.h"

#include "raycast/core/image.h"

#include <sys/stat.h>

#include <algorithm>
#include <array>
#include <map>
#include <new>
#include <optional>
#include <system_error>

#include "raycast/scene/mesh.h"
#include "raycast/io/obj_loader.h"
#include "raycast/scene/plane.h"
#include "raycast/core/robust.h"
#include "raycast/scene/sphere.h"
#include "raycast/core/suggest.h"
#include "raycast/scene/transform.h"
#include "raycast/scene/triangle.h"

namespace raycast {

namespace {

Real largestUsedCoordinate(const MeshData& mesh) {
    Real largest = 0;
    for (const auto& face : mesh.faces)
        for (const int v : face) largest = std::max(largest, maxMagnitudeOf(mesh.vertices[v]));
    return largest;
}

const SceneParser::ShapeRow* shapeNamed(std::string_view word) {
    for (const auto& row : SceneParser::shapes())
        if (row.keyword == word) return &row;
    return nullptr;
}

// Where an object should be: names what may stand there, and the nearest.
[[noreturn]] void refuseUnknownObject(const Token& word) {
    std::vector<std::string_view> objects = {"Group", "Transform"};
    for (const auto& row : SceneParser::shapes()) objects.push_back(row.keyword);
    std::string expected;
    for (std::size_t k = 0; k < objects.size(); ++k)
        expected += (k == 0 ? "" : k + 1 == objects.size() ? " or " : ", ") + std::string(objects[k]);
    objects.push_back("MaterialIndex");
    throw InputError(word.loc, "unknown object " + quoteForMessage(word.text) + " (expected " + expected + ")" +
                                   didYouMean(word.text, objects));
}

// The fields each block may hold, for "did you mean" (the readers below
// decide what each one means).
const std::vector<std::string_view>& fieldNames(std::string_view block) {
    if (const auto* shape = shapeNamed(block)) return shape->fields;
    static const std::vector<std::string_view> material = {"diffuseColor", "specularColor", "shininess", "texture"};
    static const std::map<std::string_view, std::vector<std::string_view>> table = {
        {"PerspectiveCamera", {"center", "direction", "up", "angle", "width", "height"}},
        {"DirectionalLight", {"direction", "color"}},
        {"PointLight", {"position", "color"}},
        {"Background", {"color"}},
        {"Material", material},
        {"PhongMaterial", material},
    };
    static const std::vector<std::string_view> none;
    const auto found = table.find(block);
    return found == table.end() ? none : found->second;
}

// The words that begin a block or an object: met where a field or a '}'
// should be, they mean that the block before was not closed.
bool beginsBlock(std::string_view word) {
    static const std::vector<std::string_view> words = {
        "PerspectiveCamera", "Lights", "Background", "Materials", "Material", "PhongMaterial", "DirectionalLight",
        "PointLight", "Group", "Transform", "MaterialIndex"};
    return std::find(words.begin(), words.end(), word) != words.end() || shapeNamed(word);
}

// What a Group may hold.
bool isObjectWord(std::string_view word) {
    return word == "Group" || word == "Transform" || word == "MaterialIndex" || shapeNamed(word);
}

// At a word where a block's field or '}' should be: refuses it when it shows
// that the block, opened at `opened`, was never closed.
void refuseUnclosed(const Tokenizer& tokens, std::string_view block, const FileLoc& opened) {
    const Token& found = tokens.peek();
    const std::string what = std::string(block) + " opened at line " + std::to_string(opened.line);
    if (found.text.empty()) throw InputError(found.loc, "missing '}': the " + what + " is not closed at the end of the file");
    if (beginsBlock(found.text))
        throw InputError(found.loc, "missing '}' to close the " + what + " (found " + quoteForMessage(found.text) + ")");
}

// Reads `{ name value name value ... }`: calls readField(name) for each name,
// which consumes the value and returns false for a name the block lacks.
// A name given twice is an error; returns the names seen.
template <typename ReadField>
std::vector<std::string> parseFields(Tokenizer& tokens, std::string_view block, ReadField readField) {
    const FileLoc opened = tokens.peek().loc;
    tokens.expect("{");
    std::vector<std::string> seen;
    while (tokens.peek().text != "}") {
        refuseUnclosed(tokens, block, opened);
        const Token name = tokens.readWord("a field of " + std::string(block) + " or '}'");
        for (const auto& s : seen)
            if (s == name.text) throw InputError(name.loc, quoteForMessage(name.text) + " given twice in " + std::string(block));
        if (!readField(name.text))
            throw InputError(name.loc, "unknown field " + quoteForMessage(name.text) + " in " + std::string(block) +
                                           didYouMean(name.text, fieldNames(block)));
        seen.push_back(name.text);
    }
    tokens.next();
    return seen;
}

// A block that lists a counted number of entries, `{ numX N Kind {...} ... }`:
// Lights and Materials.
struct ListBlock {
    std::string_view block, countField, noun;  // "Lights", "numLights", "light"
    std::vector<std::string_view> kinds;       // the keywords an entry may begin with
};

// Reads a ListBlock: readEntry(keyword) reads each entry's own block. The
// count must match the entries, and a word that is no entry's keyword is an
// unclosed block or an unknown kind.
template <typename ReadEntry>
void parseList(Tokenizer& tokens, const ListBlock& list, ReadEntry readEntry) {
    const FileLoc opened = tokens.peek().loc;
    tokens.expect("{");
    tokens.expect(list.countField);
    const int expected = tokens.readCount(list.countField);
    const auto isKind = [&](std::string_view word) {
        return std::find(list.kinds.begin(), list.kinds.end(), word) != list.kinds.end();
    };
    std::string choices;
    for (const auto kind : list.kinds) choices += std::string(kind) + ", ";
    choices.replace(choices.size() - 2, 2, " or '}'");
    int given = 0;
    const std::string noun(list.noun), count(list.countField);
    while (tokens.peek().text != "}") {
        if (!isKind(tokens.peek().text)) refuseUnclosed(tokens, list.block, opened);
        const Token kind = tokens.readWord(choices);
        if (kind.text == list.countField)
            throw InputError(kind.loc, quoteForMessage(kind.text) + " given twice in " + std::string(list.block));
        if (!isKind(kind.text))
            throw InputError(kind.loc, "unknown " + noun + " " + quoteForMessage(kind.text) + didYouMean(kind.text, list.kinds));
        if (given == expected)
            throw InputError(kind.loc, "more " + noun + "s than " + count + " " + std::to_string(expected));
        readEntry(kind);
        ++given;
    }
    if (given != expected)
        throw InputError(tokens.peek().loc, count + " is " + std::to_string(expected) + " but " +
                                                std::to_string(given) + " " + noun + "s are given");
    tokens.next();
}

// No control byte belongs in a file name, and a NUL would even cut it short,
// so that another file than the one written would be opened.
void requireNoControlBytes(const Token& path) {
    for (std::size_t i = 0; i < path.text.size(); ++i) {
        const auto byte = static_cast<unsigned char>(path.text[i]);
        if (byte < 0x20 || byte == 0x7F)
            throw InputError(path.loc, "file name " + quoteForMessage(path.text) + " holds control byte " +
                                           quoteForMessage(path.text.substr(i, 1)) + " at character " +
                                           std::to_string(i + 1));
    }
}

void requireFields(const std::vector<std::string>& seen, const std::vector<std::string_view>& required,
                   std::string_view block, const FileLoc& loc) {
    for (const auto name : required) {
        bool found = false;
        for (const auto& s : seen) found |= s == name;
        if (!found) throw InputError(loc, std::string(block) + " lacks " + quoteForMessage(name));
    }
}

// The file's device and inode, the same however the path is spelt or linked;
// none when it cannot be stat'ed (loadObj then says why).
std::optional<std::pair<std::uint64_t, std::uint64_t>> fileIdentity(const std::filesystem::path& path) {
    struct stat status {};
    if (::stat(path.c_str(), &status) != 0) return std::nullopt;
    return std::pair<std::uint64_t, std::uint64_t>{status.st_dev, status.st_ino};
}

}  // namespace

SceneParser::SceneParser(std::string text, std::string fileName, std::filesystem::path sceneDir, WarningSink warn)
    : tokens_(std::move(text), std::move(fileName)), sceneDir_(std::move(sceneDir)), warningSink_(std::move(warn)) {}

SceneParser::SceneParser(FileReader file, std::filesystem::path sceneDir, WarningSink warn, int threads)
    : tokens_(std::move(file)), sceneDir_(std::move(sceneDir)), warningSink_(std::move(warn)), threads_(threads) {}

void SceneParser::warn(const FileLoc& loc, const std::string& message) {
    if (warningSink_) warningSink_(loc.str() + ": warning: " + message);
}

Scene SceneParser::parse() {
    std::optional<PerspectiveCamera> camera;
    std::unique_ptr<Group> group;
    std::vector<std::string> blocksSeen;
    while (!tokens_.atEnd()) {
        const Token block = tokens_.readWord("a top-level block");
        for (const auto& s : blocksSeen)
            if (s == block.text) throw InputError(block.loc, "block " + quoteForMessage(block.text) + " given twice");
        if (block.text == "PerspectiveCamera") {
            camera = parseCamera();
        } else if (block.text == "Lights") {
            parseLights();
        } else if (block.text == "Background") {
            provenance_.background = {block.loc.line, block.loc.column};
            parseBackground();
        } else if (block.text == "Materials") {
            parseMaterials();
        } else if (block.text == "Group") {
            group = parseGroup(1);
            provenance_.objects[group.get()].keyword = {block.loc.line, block.loc.column};
        } else {
            throw InputError(block.loc, "unknown top-level block " + quoteForMessage(block.text) +
                                            " (expected PerspectiveCamera, Lights, Background, Materials or Group)" +
                                            didYouMean(block.text, {"PerspectiveCamera", "Lights", "Background",
                                                                    "Materials", "Group"}));
        }
        blocksSeen.push_back(block.text);
    }
    const FileLoc end = tokens_.peek().loc;
    if (!camera) throw InputError(end, "scene has no PerspectiveCamera");
    if (!group) throw InputError(end, "scene has no Group");
    for (const auto& [index, loc] : materialUses_)
        if (index >= static_cast<int>(materials_.size()))
            throw InputError(loc, "MaterialIndex " + std::to_string(index) + " out of range (" +
                                      std::to_string(materials_.size()) + " materials)");
    std::vector<std::string> sources{std::string(tokens_.fileName())};
    sources.insert(sources.end(), meshFiles_.begin(), meshFiles_.end());
    return Scene{*camera, std::move(lights_), background_, std::move(materials_), std::move(group),
                 std::move(sources), std::move(provenance_)};
}

PerspectiveCamera SceneParser::parseCamera() {
    const FileLoc start = tokens_.peek().loc;
    Vec3 center, direction, up;
    Real angle = 0;
    int width = 0, height = 0;
    FileLoc directionLoc, upLoc, angleLoc, widthLoc, heightLoc;
    const auto seen = parseFields(tokens_, "PerspectiveCamera", [&](std::string_view name) {
        const FileLoc loc = tokens_.peek().loc;
        if (name == "center") {
            center = tokens_.readVec3("center");
        } else if (name == "direction") {
            directionLoc = loc;
            direction = tokens_.readVec3("direction");
        } else if (name == "up") {
            upLoc = loc;
            up = tokens_.readVec3("up");
        } else if (name == "angle") {
            angleLoc = loc;
            angle = tokens_.readReal("angle");
        } else if (name == "width") {
            widthLoc = loc;
            width = tokens_.readCount("width");
        } else if (name == "height") {
            heightLoc = loc;
            height = tokens_.readCount("height");
        } else {
            return false;
        }
        return true;
    });
    requireFields(seen, {"center", "direction", "up", "angle", "width", "height"}, "PerspectiveCamera", start);
    if (direction == Vec3{}) throw InputError(directionLoc, "camera direction is zero");
    if (parallelWithinRounding(direction, up))
        throw InputError(upLoc, "camera up is zero or parallel to the direction");
    if (!(angle > 0 && angle < 180)) throw InputError(angleLoc, "camera angle must be in (0, 180) degrees");
    if (width <= 0) throw InputError(widthLoc, "image width must be positive");
    if (height <= 0) throw InputError(heightLoc, "image height must be positive");
    if (static_cast<long long>(width) * height > kMaxPixels)
        throw InputError(heightLoc, "image of " + std::to_string(width) + "x" + std::to_string(height) +
                                      " pixels exceeds the limit of 2^28 pixels");
    return PerspectiveCamera(center, direction, up, degreesToRadians(angle), width, height);
}

void SceneParser::parseLights() {
    parseList(tokens_, {"Lights", "numLights", "light", {"DirectionalLight", "PointLight"}},
              [&](const Token& kind) { parseLight(kind); });
}

void SceneParser::parseLight(const Token& kind) {
    const bool directional = kind.text == "DirectionalLight";
    const std::string_view where = directional ? "direction" : "position";
    Vec3 vector, color;
    FileLoc vectorLoc;
    const auto seen = parseFields(tokens_, kind.text, [&](std::string_view name) {
        if (name == where) {
            vectorLoc = tokens_.peek().loc;
            vector = tokens_.readVec3(where);
        } else if (name == "color") {
            color = tokens_.readVec3("color");
        } else {
            return false;
        }
        return true;
    });
    requireFields(seen, {where, "color"}, kind.text, kind.loc);
    provenance_.lights.push_back({kind.loc.line, kind.loc.column});
    if (directional) {
        if (vector == Vec3{}) throw InputError(vectorLoc, "light direction is zero");
        lights_.push_back(std::make_unique<DirectionalLight>(vector, color));
    } else {
        lights_.push_back(std::make_unique<PointLight>(vector, color));
    }
}

void SceneParser::parseBackground() {
    parseFields(tokens_, "Background", [&](std::string_view name) {
        if (name != "color") return false;
        background_ = tokens_.readVec3("color");
        return true;
    });
}

void SceneParser::parseMaterials() {
    parseList(tokens_, {"Materials", "numMaterials", "material", {"Material", "PhongMaterial"}},
              [&](const Token& kind) { parseMaterial(kind); });
}

void SceneParser::parseMaterial(const Token& kind) {
    PhongMaterial material;
    parseFields(tokens_, kind.text, [&](std::string_view name) {
        if (name == "diffuseColor") {
            material.diffuseColor = tokens_.readVec3("diffuseColor");
        } else if (name == "specularColor") {
            material.specularColor = tokens_.readVec3("specularColor");
        } else if (name == "shininess") {
            const FileLoc loc = tokens_.peek().loc;
            material.shininess = tokens_.readReal("shininess");
            if (material.shininess < 0) throw InputError(loc, "shininess must not be negative");
        } else if (name == "texture") {
            const Token file = tokens_.readWord("a texture file name");
            warn(file.loc, "texture " + quoteForMessage(file.text) + " ignored: the ray caster does not texture");
        } else {
            return false;
        }
        return true;
    });
    materials_.push_back(material);
    provenance_.materials.push_back({kind.loc.line, kind.loc.column});
}

std::unique_ptr<Group> SceneParser::parseGroup(int depth) {
    const FileLoc opened = tokens_.peek().loc;
    tokens_.expect("{");
    tokens_.expect("numObjects");
    const int expected = tokens_.readCount("numObjects");
    std::vector<std::unique_ptr<Object3D>> objects;
    std::optional<Token> lastMaterialIndex;  // not yet followed by an object
    while (tokens_.peek().text != "}") {
        if (!isObjectWord(tokens_.peek().text)) refuseUnclosed(tokens_, "Group", opened);
        const Token word = tokens_.readWord("an object, MaterialIndex or '}'");
        if (word.text == "numObjects") throw InputError(word.loc, "'numObjects' given twice in Group");
        if (word.text == "MaterialIndex") {
            const FileLoc loc = tokens_.peek().loc;
            currentMaterial_ = tokens_.readCount("MaterialIndex");
            materialUses_.emplace_back(currentMaterial_, loc);
            lastMaterialIndex = word;
            continue;
        }
        if (static_cast<int>(objects.size()) == expected)
            throw InputError(word.loc, "more objects than numObjects " + std::to_string(expected));
        objects.push_back(parseObject(word, depth));
        lastMaterialIndex.reset();
    }
    // The course's parser refuses this; accepted, as it harms nothing, but
    // said, as it is most likely an object forgotten or put elsewhere.
    if (lastMaterialIndex)
        warn(lastMaterialIndex->loc, "MaterialIndex after the Group's last object applies to no object of this Group");
    if (static_cast<int>(objects.size()) != expected)
        throw InputError(tokens_.peek().loc, "numObjects is " + std::to_string(expected) + " but " +
                                                 std::to_string(objects.size()) + " objects are given");
    tokens_.next();
    return std::make_unique<Group>(std::move(objects));
}

int SceneParser::materialFor(const Token& object) const {
    if (currentMaterial_ < 0) throw InputError(object.loc, quoteForMessage(object.text) + " comes before any MaterialIndex");
    return currentMaterial_;
}

// `depth` levels of Groups and Transforms hold the object; only a Group or
// Transform adds one, so a leaf at the deepest allowed level is fine.
std::unique_ptr<Object3D> SceneParser::parseObject(const Token& keyword, int depth) {
    // Only Groups and Transforms recurse; the leaves are parsed in functions
    // of their own so that each level of nesting costs a small stack frame
    // (1000 levels must fit in a sanitizer build's 8 MiB stack too).
    const std::string_view kind = keyword.text;
    if ((kind == "Group" || kind == "Transform") && depth >= kMaxNesting)
        throw InputError(keyword.loc, std::string(kind) + " at level " + std::to_string(depth + 1) +
                                          ": Groups and Transforms nested deeper than " + std::to_string(kMaxNesting));
    if (kind == "Group") return located(parseGroup(depth + 1), keyword);
    if (kind == "Transform") return located(parseTransform(keyword, depth + 1), keyword);
    if (const auto* shape = shapeNamed(kind)) return (this->*shape->read)(keyword);
    refuseUnknownObject(keyword);
}

const std::vector<SceneParser::ShapeRow>& SceneParser::shapes() {
    static const std::vector<ShapeRow> rows = {
        {"Sphere", {"center", "radius"}, &SceneParser::parseSphere},
        {"Plane", {"normal", "offset"}, &SceneParser::parsePlane},
        {"Triangle", {"vertex0", "vertex1", "vertex2"}, &SceneParser::parseTriangle},
        {"TriangleMesh", {"obj_file"}, &SceneParser::parseTriangleMesh},
    };
    return rows;
}


std::unique_ptr<Object3D> SceneParser::parseTriangleMesh(const Token& keyword) {
    const int material = materialFor(keyword);
    ObjectOrigin origin;
    LoadedMesh mesh = parseMesh(keyword, origin);
    return restoredScale(located(std::make_unique<Mesh>(std::move(mesh.data), material), keyword, std::move(origin)),
                         mesh.rangeExponent, keyword);
}

std::unique_ptr<Object3D> SceneParser::restoredScale(std::unique_ptr<Object3D> object, int exponent,
                                                     const Token& keyword) {
    if (exponent == 0) return object;
    const Real factor = std::ldexp(Real(1), exponent);
    return located(std::make_unique<Transform>(Mat4::scaling({factor, factor, factor}),
                                               Mat4::scaling({1 / factor, 1 / factor, 1 / factor}), std::move(object),
                                               "RangeScale"),
                   keyword);
}

std::unique_ptr<Object3D> SceneParser::parseSphere(const Token& keyword) {
    const int material = materialFor(keyword);
    Vec3 center;
    Real radius = 0;
    FileLoc radiusLoc;
    const auto seen = parseFields(tokens_, keyword.text, [&](std::string_view name) {
        if (name == "center") {
            center = tokens_.readVec3("center");
        } else if (name == "radius") {
            radiusLoc = tokens_.peek().loc;
            radius = tokens_.readReal("radius");
        } else {
            return false;
        }
        return true;
    });
    requireFields(seen, fieldNames(keyword.text), keyword.text, keyword.loc);
    if (!(radius > 0)) throw InputError(radiusLoc, "sphere radius must be positive");
    return located(std::make_unique<Sphere>(center, radius, material), keyword);
}

std::unique_ptr<Object3D> SceneParser::parsePlane(const Token& keyword) {
    const int material = materialFor(keyword);
    Vec3 normal;
    Real offset = 0;
    FileLoc normalLoc;
    const auto seen = parseFields(tokens_, keyword.text, [&](std::string_view name) {
        if (name == "normal") {
            normalLoc = tokens_.peek().loc;
            normal = tokens_.readVec3("normal");
        } else if (name == "offset") {
            offset = tokens_.readReal("offset");
        } else {
            return false;
        }
        return true;
    });
    requireFields(seen, fieldNames(keyword.text), keyword.text, keyword.loc);
    if (normal == Vec3{}) throw InputError(normalLoc, "plane normal is zero");
    return located(std::make_unique<Plane>(normal, offset, material), keyword);
}

std::unique_ptr<Object3D> SceneParser::parseTriangle(const Token& keyword) {
    const int material = materialFor(keyword);
    std::array<Vec3, 3> v;
    const auto seen = parseFields(tokens_, keyword.text, [&](std::string_view name) {
        for (int i = 0; i < 3; ++i)
            if (name == "vertex" + std::to_string(i)) {
                v[i] = tokens_.readVec3(name);
                return true;
            }
        return false;
    });
    requireFields(seen, fieldNames(keyword.text), keyword.text, keyword.loc);
    if (spansNoArea(v[1] - v[0], v[2] - v[0])) throw InputError(keyword.loc, "triangle has zero area");
    const int exponent = rangeExponentOf(std::max({maxMagnitudeOf(v[0]), maxMagnitudeOf(v[1]), maxMagnitudeOf(v[2])}));
    for (Vec3& vertex : v) vertex = scaledByPowerOfTwo(vertex, -exponent);
    return restoredScale(located(std::make_unique<Triangle>(v[0], v[1], v[2], material), keyword), exponent, keyword);
}

void SceneParser::refuseMisspeltTransformation(const Token& word) {
    static const std::vector<std::string_view> operations = {"Scale",   "UniformScale", "Translate", "XRotate",
                                                             "YRotate", "ZRotate",      "Rotate",    "Matrix4f"};
    if (beginsBlock(word.text)) return;
    const std::string hint = didYouMean(word.text, operations);
    if (!hint.empty()) throw InputError(word.loc, "unknown transformation " + quoteForMessage(word.text) + hint);
}

std::unique_ptr<Object3D> SceneParser::located(std::unique_ptr<Object3D> object, const Token& keyword,
                                                ObjectOrigin origin) {
    origin.keyword = {keyword.loc.line, keyword.loc.column};
    provenance_.objects.emplace(object.get(), std::move(origin));
    return object;
}

std::unique_ptr<Object3D> SceneParser::parseTransform(const Token& keyword, int depth) {
    const FileLoc opened = tokens_.peek().loc;
    tokens_.expect("{");
    Mat4 matrix = Mat4::identity();
    for (;;) {
        if (tokens_.atEnd()) refuseUnclosed(tokens_, "Transform", opened);
        const Token word = tokens_.readWord("a transformation or an object");
        if (applyTransformation(word.text, matrix)) continue;
        refuseMisspeltTransformation(word);
        auto child = parseObject(word, depth);
        if (tokens_.atEnd()) refuseUnclosed(tokens_, "Transform", opened);
        if (isObjectWord(tokens_.peek().text))
            throw InputError(tokens_.peek().loc, "expected '}', found " + quoteForMessage(tokens_.peek().text) +
                                                     " (a Transform holds exactly one object)");
        tokens_.expect("}");
        const auto inverse = matrix.inverse();
        if (!inverse) throw InputError(keyword.loc, "Transform matrix is singular");
        return std::make_unique<Transform>(matrix, *inverse, std::move(child));
    }
}

// Its own function, out of parseTransform's recursive frame (see parseObject).
bool SceneParser::applyTransformation(std::string_view op, Mat4& matrix) {
    const FileLoc loc = tokens_.peek().loc;
    if (op == "Scale") {
        const Vec3 s = tokens_.readVec3("Scale");
        if (s.x == 0 || s.y == 0 || s.z == 0) throw InputError(loc, "Scale by zero makes the Transform singular");
        matrix = matrix * Mat4::scaling(s);
    } else if (op == "UniformScale") {
        const Real s = tokens_.readReal("UniformScale");
        if (s == 0) throw InputError(loc, "UniformScale by zero makes the Transform singular");
        matrix = matrix * Mat4::scaling({s, s, s});
    } else if (op == "Translate") {
        matrix = matrix * Mat4::translation(tokens_.readVec3("Translate"));
    } else if (op == "XRotate") {
        matrix = matrix * Mat4::rotationX(degreesToRadians(tokens_.readReal("XRotate")));
    } else if (op == "YRotate") {
        matrix = matrix * Mat4::rotationY(degreesToRadians(tokens_.readReal("YRotate")));
    } else if (op == "ZRotate") {
        matrix = matrix * Mat4::rotationZ(degreesToRadians(tokens_.readReal("ZRotate")));
    } else if (op == "Rotate") {
        tokens_.expect("{");
        const FileLoc axisLoc = tokens_.peek().loc;
        const Vec3 axis = tokens_.readVec3("the Rotate axis");
        if (axis == Vec3{}) throw InputError(axisLoc, "Rotate axis is zero");
        const Real degrees = tokens_.readReal("the Rotate angle");
        tokens_.expect("}");
        matrix = matrix * Mat4::rotation(axis, degreesToRadians(degrees));
    } else if (op == "Matrix4f") {
        tokens_.expect("{");
        std::array<Real, 16> values{};
        for (Real& v : values) v = tokens_.readReal("Matrix4f");
        tokens_.expect("}");
        const Mat4 given = Mat4::fromColumnMajor(values);
        if (!given.isAffine()) throw InputError(loc, "Matrix4f must be affine (last row 0 0 0 1)");
        if (!given.inverse()) throw InputError(loc, "Matrix4f is singular");
        matrix = given * matrix;
    } else {
        return false;
    }
    return true;
}

SceneParser::LoadedMesh SceneParser::parseMesh(const Token& keyword, ObjectOrigin& origin) {
    std::filesystem::path file;
    FileLoc fileLoc;
    const auto seen = parseFields(tokens_, "TriangleMesh", [&](std::string_view name) {
        if (name != "obj_file") return false;
        const Token path = tokens_.readWord("an OBJ file name");
        requireNoControlBytes(path);
        fileLoc = path.loc;
        file = std::filesystem::path(std::string(path.text));
        return true;
    });
    requireFields(seen, fieldNames("TriangleMesh"), "TriangleMesh", keyword.loc);
    origin.meshName = file.string();
    // Next to the scene file first, then the working directory, so the course's
    // `obj_file mesh/cube.obj` works from its own folder and from anywhere else.
    std::error_code ec;
    std::filesystem::path resolved = file;
    if (file.is_relative()) {
        const auto besideScene = sceneDir_ / file;
        if (std::filesystem::exists(besideScene, ec) || !std::filesystem::exists(file, ec)) resolved = besideScene;
    }
    if (!std::filesystem::exists(resolved, ec))
        throw InputError(fileLoc, "cannot find mesh " + quoteForMessage(file.string()) +
                                      (file.is_relative() ? " beside the scene (" + quoteForMessage(resolved.string()) +
                                                                ") or in the working directory"
                                                          : ""),
                         ExitCode::Io);
    origin.meshPath = resolved.string();
    const auto identity = fileIdentity(resolved);
    if (identity)
        if (const auto cached = meshesByFile_.find(*identity); cached != meshesByFile_.end()) return cached->second;
    ObjResult obj;
    try {
        obj = loadObj(resolved.string(), threads_);
        meshFiles_.push_back(resolved.string());
    } catch (const IoError& e) {
        throw InputError(fileLoc, e.reason(), ExitCode::Io);
    }
    if (obj.degenerateFaces > 0)
        warn(fileLoc, "skipped " + std::to_string(obj.degenerateFaces) + " degenerate (zero-area) faces in " +
                          quoteForMessage(resolved.string()));
    if (!obj.skipped.empty()) {
        std::string kinds;
        for (const auto& [kind, count] : obj.skipped)
            kinds += (kinds.empty() ? "" : ", ") + std::to_string(count) + " '" + kind + "'";
        warn(fileLoc, "skipped " + kinds + " in " + quoteForMessage(resolved.string()) +
                          ": raycast reads only the vertices (v) and faces (f)");
    }
    // (A vertex no face uses does not decide, if it is what leaves the range.)
    const int exponent =
        rangeExponentOf(obj.largestCoordinate) != 0 ? rangeExponentOf(largestUsedCoordinate(obj.mesh)) : 0;
    if (exponent != 0)
        for (Vec3& vertex : obj.mesh.vertices) vertex = scaledByPowerOfTwo(vertex, -exponent);
    const LoadedMesh loaded{std::make_shared<const MeshData>(std::move(obj.mesh)), exponent};
    if (identity) meshesByFile_.emplace(*identity, loaded);
    return loaded;
}

Scene loadScene(const std::string& path, const WarningSink& warn, int threads) {
    FileReader file(path);  // IoError before the try: an unreadable scene is no memory problem
    try {
        return SceneParser(std::move(file), std::filesystem::path(path).parent_path(), warn, threads).parse();
    } catch (const std::bad_alloc&) {
        throw OutOfMemoryError("parsing '" + path + "'");
    }
}

}  // namespace raycast
