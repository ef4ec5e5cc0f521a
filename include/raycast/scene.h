#pragma once
#include <memory>
#include <vector>

#include "raycast/camera.h"
#include "raycast/group.h"
#include "raycast/light.h"
#include "raycast/material.h"

namespace raycast {

// Everything a scene file says, validated: rendering cannot fail on it.
struct Scene {
    PerspectiveCamera camera;
    std::vector<std::unique_ptr<Light>> lights;
    Vec3 background{0.5, 0.5, 0.5};
    std::vector<PhongMaterial> materials;
    std::unique_ptr<Group> group;
};

}  // namespace raycast
