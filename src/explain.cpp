#include "raycast/explain.h"

#include <map>

#include "raycast/error.h"
#include "raycast/image.h"
#include "raycast/mesh.h"
#include "raycast/obj_loader.h"
#include "raycast/plane.h"
#include "raycast/renderer.h"
#include "raycast/sampler.h"
#include "raycast/sphere.h"
#include "raycast/transform.h"
#include "raycast/triangle.h"

namespace raycast {

namespace {

std::string kindOf(const Object3D& object) {
    if (dynamic_cast<const Group*>(&object)) return "Group";
    if (dynamic_cast<const Transform*>(&object)) return "Transform";
    if (dynamic_cast<const Sphere*>(&object)) return "Sphere";
    if (dynamic_cast<const Plane*>(&object)) return "Plane";
    if (dynamic_cast<const Triangle*>(&object)) return "Triangle";
    if (dynamic_cast<const Mesh*>(&object)) return "TriangleMesh";
    return "Object";
}

// The OBJ line of each face of a mesh file, read again for explain only
// (a render keeps no such list), once per file.
class FaceLines {
public:
    int lineOf(const std::string& path, int face) {
        auto found = lines_.find(path);
        if (found == lines_.end()) {
            std::vector<int> lines;
            parseObj(readFile<LargeString>(path), path, &lines);
            found = lines_.emplace(path, std::move(lines)).first;
        }
        return face >= 0 && face < static_cast<int>(found->second.size()) ? found->second[face] : 0;
    }

private:
    std::map<std::string, std::vector<int>> lines_;
};

// Tests the ray against every primitive below `object`, depth first (the
// scene's order), each alone with a fresh Hit, as Group::intersect would.
class ObjectWalk {
public:
    ObjectWalk(const SceneProvenance& provenance, FaceLines& faceLines) : provenance_(provenance), faceLines_(faceLines) {}

    std::vector<ObjectTest> run(const Object3D& root, const Ray& ray) {
        tests_.clear();
        path_.clear();
        visit(root, ray, -1);
        markNearest();
        return std::move(tests_);
    }

private:
    PathStep stepFor(const Object3D& object, int childIndex) const {
        PathStep step;
        step.kind = kindOf(object);
        step.childIndex = childIndex;
        if (const auto origin = provenance_.objects.find(&object); origin != provenance_.objects.end())
            step.loc = origin->second.keyword;
        return step;
    }

    void visit(const Object3D& object, const Ray& ray, int childIndex) {
        path_.push_back(stepFor(object, childIndex));
        if (const auto* group = dynamic_cast<const Group*>(&object)) {
            for (std::size_t k = 0; k < group->objects().size(); ++k)
                visit(*group->objects()[k], ray, static_cast<int>(k));
        } else if (const auto* transform = dynamic_cast<const Transform*>(&object)) {
            const Ray local = transform->toObject(ray);
            path_.back().objectToWorld = transform->objectToWorld();
            path_.back().localRay = local;
            visit(transform->child(), local, -1);
        } else {
            testPrimitive(object, ray);
        }
        path_.pop_back();
    }

    void testPrimitive(const Object3D& object, const Ray& ray) {
        ObjectTest test;
        test.path = path_;
        Hit hit;
        if (object.intersect(ray, hit)) {
            test.t = hit.t;
            test.objectNormal = hit.normal;
        }
        if (const auto* mesh = dynamic_cast<const Mesh*>(&object)) {
            const auto origin = provenance_.objects.find(&object);
            if (origin != provenance_.objects.end()) {
                test.meshName = origin->second.meshName;
                test.meshPath = origin->second.meshPath;
            }
            Real t = 0;
            test.face = test.t ? mesh->nearestFace(ray, Hit{}.t, t) : -1;
            if (test.face >= 0) {
                for (int c = 0; c < 3; ++c) test.faceVertices[c] = mesh->data().faces[test.face][c] + 1;
                if (!test.meshPath.empty()) test.faceLine = faceLines_.lineOf(test.meshPath, test.face);
            }
        }
        tests_.push_back(std::move(test));
    }

    // The nearest hit, the first in scene order among equal t: Group::intersect's choice.
    void markNearest() {
        ObjectTest* best = nullptr;
        for (auto& test : tests_)
            if (test.t && (!best || *test.t < *best->t)) best = &test;
        if (best) best->nearest = true;
    }

    const SceneProvenance& provenance_;
    FaceLines& faceLines_;
    std::vector<PathStep> path_;
    std::vector<ObjectTest> tests_;
};

// The Phong terms per light at a found hit, in shade()'s order and arithmetic.
std::vector<LightTerm> lightTerms(const Scene& scene, const Ray& ray, const Hit& hit) {
    const PhongMaterial& material = scene.materials[hit.material];
    const Vec3 point = ray.at(hit.t);
    const Vec3 toViewer = -normalize(ray.direction);
    std::vector<LightTerm> terms;
    for (std::size_t k = 0; k < scene.lights.size(); ++k) {
        const Light& light = *scene.lights[k];
        LightTerm term;
        term.kind = dynamic_cast<const DirectionalLight*>(&light) ? "DirectionalLight" : "PointLight";
        if (k < scene.provenance.lights.size()) term.loc = scene.provenance.lights[k];
        term.toLight = light.directionFrom(point);
        term.terms = material.terms(hit.normal, term.toLight, toViewer);
        term.color = light.color();
        term.contribution = material.shade(hit.normal, term.toLight, toViewer, light.color());
        terms.push_back(term);
    }
    return terms;
}

}  // namespace

PixelExplanation explainPixel(const Scene& scene, const Object3D& objects, const ExplainRequest& request) {
    const PerspectiveCamera& camera = scene.camera;
    if (request.x < 0 || request.x >= camera.width() || request.y < 0 || request.y >= camera.height())
        throw UsageError("pixel (" + std::to_string(request.x) + ", " + std::to_string(request.y) +
                         ") is outside the " + std::to_string(camera.width()) + "x" +
                         std::to_string(camera.height()) + " image");
    const int samples = std::max(1, request.samplesPerPixel);
    if (request.sample && (*request.sample < 0 || *request.sample >= samples))
        throw UsageError("--sample " + std::to_string(*request.sample) + " is not one of the " +
                         std::to_string(samples) + " samples (0.." + std::to_string(samples - 1) + ")");
    PixelExplanation e;
    e.sceneFile = scene.sourceFiles.empty() ? std::string() : scene.sourceFiles.front();
    e.width = camera.width();
    e.height = camera.height();
    e.x = request.x;
    e.y = request.y;
    e.rowFromTop = camera.height() - 1 - request.y;
    e.samplesPerPixel = samples;
    e.seed = request.seed;
    e.cameraCenter = camera.center();
    e.cameraW = camera.w();
    e.cameraH = camera.h();
    e.cameraU = camera.u();
    e.focal = camera.focal();
    e.background = scene.background;
    e.backgroundLoc = scene.provenance.background;
    e.materialLocs = scene.provenance.materials;

    FaceLines faceLines;
    ObjectWalk walk(scene.provenance, faceLines);
    const PixelSampler sampler(samples, request.seed);
    Vec3 mean;
    for (int s = 0; s < samples; ++s) {
        SampleReport report;
        report.index = s;
        sampler.position(request.x, request.y, s, report.x, report.y);
        report.ray = camera.generateRay(report.x, report.y);
        Hit hit;
        report.color = traceRay(scene, objects, report.ray, hit);
        mean = runningMean(mean, report.color, s);
        if (request.sample && *request.sample != s) continue;
        report.hit = hit.found();
        if (report.hit) {
            report.t = hit.t;
            report.point = report.ray.at(hit.t);
            report.worldNormal = hit.normal;
            report.material = hit.material;
            report.lights = lightTerms(scene, report.ray, hit);
        }
        report.objects = walk.run(*scene.group, report.ray);
        e.samples.push_back(std::move(report));
    }
    e.color = mean;
    e.clamped = {std::clamp(mean.x, Real(0), Real(1)), std::clamp(mean.y, Real(0), Real(1)),
                 std::clamp(mean.z, Real(0), Real(1))};
    e.bytes = {quantize(mean.x), quantize(mean.y), quantize(mean.z)};
    return e;
}

}  // namespace raycast
