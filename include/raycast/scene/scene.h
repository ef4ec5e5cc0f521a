#pragma once
#include <memory>
#include <string>
#include <vector>

#include "raycast/scene/camera.h"
#include "raycast/scene/group.h"
#include "raycast/scene/light.h"
#include "raycast/scene/material.h"
#include "raycast/scene/provenance.h"

namespace raycast {

// Everything a scene file says, validated: rendering cannot fail on it.
struct Scene {
    PerspectiveCamera camera;
    std::vector<std::unique_ptr<Light>> lights;
    Vec3 background{0.5, 0.5, 0.5};
    std::vector<PhongMaterial> materials;
    std::unique_ptr<Group> group;
    // The files it was read from, the scene file first, then each distinct
    // mesh file once, in the order first named: what a --tile fingerprint covers.
    std::vector<std::string> sourceFiles;
    // Where each part was written, for `raycast explain`.
    SceneProvenance provenance;
};

// What --stats reports: primitives after flattening Groups (a mesh is one
// object), and triangles in Triangle objects and meshes, a mesh counted once
// per Transform that places it (and per TriangleMesh block naming it, though
// the blocks share one copy).
struct PrimitiveCounts {
    std::size_t objects = 0;
    std::size_t triangles = 0;
};
PrimitiveCounts countPrimitives(const Object3D& root);

}  // namespace raycast
