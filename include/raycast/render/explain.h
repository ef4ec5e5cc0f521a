#pragma once
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "raycast/core/mat4.h"
#include "raycast/render/renderer.h"
#include "raycast/scene/material.h"
#include "raycast/core/ray.h"
#include "raycast/scene/scene.h"

namespace raycast {

// What `raycast explain` asks: pixel (x, y) in course coordinates (y = 0 the
// bottom row), rendered with these samples; `sample` limits the report of
// samples to one (the colour is still the mean of all).
struct ExplainRequest {
    int x = 0;
    int y = 0;
    int samplesPerPixel = 1;
    std::uint64_t seed = 0;
    std::optional<int> sample;
    std::optional<AdaptiveSampling> adaptive;  // instead of samplesPerPixel
};

// --adaptive: one decision on a pixel, after `samples` samples: the error
// they leave (PixelEstimate::errorLevels) and whether it takes more.
struct AdaptiveRound {
    int samples = 0;
    Real error = 0;
    bool more = false;
};

// One step of an object's path from the scene's root Group: a Group, a
// Transform (with the ray carried into the space below it) or the object.
struct PathStep {
    std::string kind;  // Group, Transform, Sphere, Plane, Triangle, TriangleMesh
    SourceLoc loc;
    int childIndex = -1;  // its position in the Group above it; -1 for the root
    std::optional<Mat4> objectToWorld;  // a Transform's matrix
    std::optional<Ray> localRay;        // a Transform's: the ray below it
};

// One primitive the ray was tested against (brute force, in scene order).
struct ObjectTest {
    std::vector<PathStep> path;  // root Group first, the primitive last
    std::string meshName, meshPath;  // a TriangleMesh's file, as written and as found
    std::optional<Real> t;           // empty: missed
    bool nearest = false;
    Vec3 objectNormal;  // at its hit, in its own space
    int face = -1;      // a mesh's nearest face (0-based, as loaded)
    std::array<int, 3> faceVertices{};  // 1-based OBJ vertex numbers
    int faceLine = 0;   // the OBJ line of that face
};

// One light's share of the colour at a hit: PhongMaterial::terms and shade.
struct LightTerm {
    std::string kind;  // DirectionalLight or PointLight
    SourceLoc loc;
    Vec3 toLight;
    PhongTerms terms;
    Vec3 color;
    Vec3 contribution;
};

struct SampleReport {
    int index = 0;
    Real x = 0, y = 0;  // the image-plane point
    Ray ray;
    std::vector<ObjectTest> objects;
    bool hit = false;
    // At the nearest hit, from the render's own traceRay:
    Real t = 0;
    Vec3 point, worldNormal;
    int material = -1;
    std::vector<LightTerm> lights;
    Vec3 color;  // this sample's colour (the background on a miss)
};

struct PixelExplanation {
    std::string sceneFile;
    int width = 0, height = 0;
    int x = 0, y = 0, rowFromTop = 0;
    int samplesPerPixel = 1;  // with --adaptive, the samples the pixel took
    std::uint64_t seed = 0;
    std::optional<AdaptiveSampling> adaptive;
    Real neighbourContrast = 0;  // --adaptive: the largest, over its neighbours' first samples
    std::vector<AdaptiveRound> rounds;
    Vec3 cameraCenter, cameraW, cameraH, cameraU;
    Real focal = 0;
    std::vector<SampleReport> samples;  // all, or the one asked for
    Vec3 background;
    SourceLoc backgroundLoc;
    std::vector<SourceLoc> materialLocs;
    Vec3 color;  // the mean of all samples, unclamped
    Vec3 clamped;
    std::array<int, 3> bytes{};
};

// Everything the render computes for one pixel. The samples, rays, nearest
// hits and colours come from the render's own functions (PixelSampler or
// NestedSampler, generateRay, traceRay over `objects`, runningMean, the
// adaptive decisions, quantize), so the bytes and the count are the image's; the per-object list is a brute-force walk of the scene.
// Throws UsageError for a pixel or sample outside the image.
PixelExplanation explainPixel(const Scene& scene, const Object3D& objects, const ExplainRequest& request);

}  // namespace raycast
