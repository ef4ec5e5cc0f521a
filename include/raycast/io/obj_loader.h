#pragma once
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "raycast/core/file_reader.h"
#include "raycast/scene/mesh.h"

namespace raycast {

struct ObjResult {
    MeshData mesh;
    long long degenerateFaces = 0;  // zero-area triangles, dropped
    Real largestCoordinate = 0;     // the largest magnitude of any vertex coordinate
    // Statements exporters write that a ray caster has no use for (vt, vn,
    // vp, o, g, s, usemtl, mtllib, l, p), skipped: how many of each kind, in
    // the order first met.
    std::vector<std::pair<std::string, long long>> skipped;
};

// Reads the `v` and `f` statements of a Wavefront OBJ text (faces `i`, `i/j`,
// `i/j/k`, `i//k`, negative indices relative to the vertices so far, polygons
// fan-triangulated); skips vt, vn, vp, o, g, s, usemtl, mtllib, l, p (counted
// in ObjResult::skipped) and comments.
// Throws InputError at `fileName:line:col` for anything else or out of range,
// and for lines of more than a MiB. LF, CR and CRLF end lines; a UTF-8
// byte-order mark at the start is skipped.
// With `faceLines`, also the line of the statement each face came from
// (`raycast explain`; a render passes none and keeps no such list).
ObjResult parseObj(std::string_view text, std::string_view fileName, std::vector<int>* faceLines = nullptr);

// When loadObj reads a file on two threads: from `from` bytes on, in pieces
// of a quarter of the file but at most `block` bytes (and at least a quarter
// of that), each cut in two at a line end (tests choose small ones). A block
// of 3 MiB and the room for the line it cuts (a MiB) fill two huge pages.
// `balanced`: each piece is cut where the times of the piece before say
// both threads finish together; otherwise always at the same share (tests
// that must cut at every line).
struct ObjSplit {
    std::uint64_t from = std::uint64_t{16} << 20;
    std::size_t block = std::size_t{3} << 20;
    bool balanced = true;
};

// Parses the file as it reads it, a FileReader::kChunkSize piece at a time;
// IoError when it cannot be read, OutOfMemoryError naming it when the mesh
// does not fit. With `threads` above 1, a file from `split.from` bytes is
// read in pieces, each cut in two parts parsed side by side: the same result,
// errors included, as one thread gives.
ObjResult loadObj(const std::string& path, int threads = 1, const ObjSplit& split = {});

}  // namespace raycast
