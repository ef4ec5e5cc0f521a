#pragma once
#include "raycast/image.h"
#include "raycast/scene.h"

namespace raycast {

// The colour a ray carries back: the background on a miss, otherwise the
// course's Phong sum over all lights at the nearest hit (no shadows).
Vec3 traceRay(const Scene& scene, const Ray& ray);

// One ray per pixel through image-plane point (i, j): the course convention.
Image render(const Scene& scene);

}  // namespace raycast
