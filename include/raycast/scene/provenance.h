#pragma once
#include <string>
#include <unordered_map>
#include <vector>

namespace raycast {

class Object3D;

// A line and column in the scene file (Scene::sourceFiles[0]); line 0 when
// the scene does not say it (a default background).
struct SourceLoc {
    int line = 0;
    int column = 0;
};

// Where one object of the scene's tree was written: what `raycast explain`
// names. For a TriangleMesh also its file, as written and as found.
struct ObjectOrigin {
    SourceLoc keyword;
    std::string meshName;
    std::string meshPath;
};

// Where the parser found each part of a scene. Kept beside the objects, not
// in them: the intersection data stays as small as it was, and a render only
// pays a map entry per object (a mesh is one object) at parse time.
struct SceneProvenance {
    std::unordered_map<const Object3D*, ObjectOrigin> objects;  // Groups and Transforms too
    std::vector<SourceLoc> materials;                           // by material index
    std::vector<SourceLoc> lights;                              // by light index
    SourceLoc background;
};

}  // namespace raycast
