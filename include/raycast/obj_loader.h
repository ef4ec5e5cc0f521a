#pragma once
#include <string>
#include <string_view>
#include <vector>

#include "raycast/mesh.h"

namespace raycast {

struct ObjResult {
    MeshData mesh;
    long long degenerateFaces = 0;  // zero-area triangles, dropped
};

// Reads the `v` and `f` statements of a Wavefront OBJ text (faces `i`, `i/j`,
// `i/j/k`, `i//k`, negative indices relative to the vertices so far, polygons
// fan-triangulated); ignores vn, vt, g, o, s, usemtl, mtllib and comments.
// Throws InputError at `fileName:line:col` for anything else or out of range.
// With `faceLines`, also the line of the statement each face came from
// (`raycast explain`; a render passes none and keeps no such list).
ObjResult parseObj(std::string_view text, std::string_view fileName, std::vector<int>* faceLines = nullptr);

// Reads the file at once and parses it; IoError when it cannot be read.
ObjResult loadObj(const std::string& path);

// The whole content of a file; IoError naming `path` when it cannot be read.
// (Text: std::string, or LargeString for meshes and images.)
template <typename Text = std::string>
Text readFile(const std::string& path);

}  // namespace raycast
