#pragma once
#include <array>

#include "raycast/core/memory.h"
#include "raycast/core/ray.h"

namespace raycast {

// The triangles of one OBJ file (the course's TriangleMesh).
struct MeshData {
    LargeVector<Vec3> vertices;
    LargeVector<std::array<int, 3>> faces;  // indices into vertices, counter-clockwise
};

// The face Mesh::intersect takes, by brute force: the nearest at 0 < t < tMax
// (its t in `t`), the first in file order among equal t; -1 for none.
// `raycast explain` names it.
int nearestFace(const MeshData& data, const Ray& ray, Real tMax, Real& t);

}  // namespace raycast
