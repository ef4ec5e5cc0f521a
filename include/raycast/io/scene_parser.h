#pragma once
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "raycast/core/mat4.h"
#include "raycast/scene/mesh.h"
#include "raycast/scene/scene.h"
#include "raycast/io/tokenizer.h"

namespace raycast {

// Reads the course's scene format (README, "Scene format") into a validated
// Scene. Throws InputError at the offending token for anything malformed or
// impossible. Warnings (ignored textures, dropped degenerate faces) go to the
// sink as they arise, so they are not lost when a later error stops the parse.
using WarningSink = std::function<void(const std::string&)>;

class SceneParser {
public:
    // Deeper nesting of Groups and Transforms is refused rather than recursed into.
    static constexpr int kMaxNesting = 1000;

    // `sceneDir` is where relative obj_file paths are looked up first.
    SceneParser(std::string text, std::string fileName, std::filesystem::path sceneDir, WarningSink warn = {});
    // Reads the file as it goes (Tokenizer), never whole; its path names it in
    // messages. `threads`: how many cores the meshes' loading may use (loadObj).
    SceneParser(FileReader file, std::filesystem::path sceneDir, WarningSink warn = {}, int threads = 1);

    Scene parse();

    // The format's primitives, a row each: the keyword, its fields (all
    // required) and the member that reads its block. A new shape is a row
    // and its reader; the field hints, the object words and the messages
    // come from here.
    struct ShapeRow {
        std::string_view keyword;
        std::vector<std::string_view> fields;
        std::unique_ptr<Object3D> (SceneParser::*read)(const Token& keyword);
    };
    static const std::vector<ShapeRow>& shapes();

private:
    PerspectiveCamera parseCamera();
    void parseLights();
    void parseLight(const Token& kind);
    void parseBackground();
    void parseMaterials();
    void parseMaterial(const Token& kind);
    std::unique_ptr<Group> parseGroup(int depth);
    std::unique_ptr<Object3D> parseObject(const Token& keyword, int depth);
    std::unique_ptr<Object3D> parseTriangleMesh(const Token& keyword);
    std::unique_ptr<Object3D> parseSphere(const Token& keyword);
    std::unique_ptr<Object3D> parsePlane(const Token& keyword);
    std::unique_ptr<Object3D> parseTriangle(const Token& keyword);
    std::unique_ptr<Object3D> parseTransform(const Token& keyword, int depth);
    // A mesh file's geometry as the render holds it: its vertices times
    // 2^-rangeExponent (robust.h's rangeExponentOf; 0 for most meshes).
    struct LoadedMesh {
        std::shared_ptr<const MeshData> data;
        int rangeExponent = 0;
    };
    LoadedMesh parseMesh(const Token& keyword, ObjectOrigin& origin);
    // `object`, written at `keyword` and held at 2^-exponent of its size, under
    // the scale by 2^exponent that restores it (as is for 0).
    std::unique_ptr<Object3D> restoredScale(std::unique_ptr<Object3D> object, int exponent, const Token& keyword);
    // Notes where `object` was written; returns it.
    std::unique_ptr<Object3D> located(std::unique_ptr<Object3D> object, const Token& keyword,
                                      ObjectOrigin origin = {});
    int materialFor(const Token& object) const;
    void warn(const FileLoc& loc, const std::string& message);
    // Applies operation `op` (Scale, Translate, ...) with its values to
    // `matrix`; false when `op` is none.
    bool applyTransformation(std::string_view op, Mat4& matrix);
    // A word in a Transform that is no object but nearly an operation.
    void refuseMisspeltTransformation(const Token& word);

    Tokenizer tokens_;
    std::filesystem::path sceneDir_;
    std::vector<std::unique_ptr<Light>> lights_;
    std::vector<PhongMaterial> materials_;
    Vec3 background_{0.5, 0.5, 0.5};
    int currentMaterial_ = -1;
    // MaterialIndex values, checked once Materials is known (it may come last).
    std::vector<std::pair<int, FileLoc>> materialUses_;
    WarningSink warningSink_;
    int threads_ = 1;
    SceneProvenance provenance_;
    std::vector<std::string> meshFiles_;  // each distinct mesh file once, as first named
    // Each mesh file loaded, by (device, inode): the same file named twice (by
    // any path, link or spelling) is read, checked and warned about once.
    std::map<std::pair<std::uint64_t, std::uint64_t>, LoadedMesh> meshesByFile_;
};

// Reads and parses the scene file at `path` (IoError when it cannot be read,
// OutOfMemoryError naming it when memory runs out), its meshes on up to
// `threads` cores.
Scene loadScene(const std::string& path, const WarningSink& warn, int threads = 1);

}  // namespace raycast
