#include "raycast/render/explain.h"

#include <map>

#include "raycast/core/error.h"
#include "raycast/core/image.h"
#include "raycast/io/obj_loader.h"
#include "raycast/render/renderer.h"
#include "raycast/render/sampler.h"
#include "render/adaptive_tracer.h"
#include "raycast/scene/mesh_data.h"
#include "raycast/scene/transform.h"

namespace raycast {

namespace {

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

// Tests the ray against every primitive the root hands over, depth first
// (the scene's order), each alone with a fresh Hit, as Group::intersect
// would; keeps each one's path from the root.
class ObjectWalk final : public PrimitiveSink {
public:
    ObjectWalk(const SceneProvenance& provenance, FaceLines& faceLines) : provenance_(provenance), faceLines_(faceLines) {}

    std::vector<ObjectTest> run(const Object3D& root, const Ray& ray) {
        tests_.clear();
        path_.clear();
        rays_ = {ray};
        nextChild_.clear();
        root.handOver(*this);
        markNearest();
        return std::move(tests_);
    }

    void bounded(const Object3D& primitive, const Bounds3&, std::size_t) override { testPrimitive(primitive); }
    void unbounded(const Object3D& primitive) override { testPrimitive(primitive); }
    void mesh(const Object3D& mesh, const MeshData& data, int) override {
        ObjectTest& test = testPrimitive(mesh);
        if (const auto origin = provenance_.objects.find(&mesh); origin != provenance_.objects.end()) {
            test.meshName = origin->second.meshName;
            test.meshPath = origin->second.meshPath;
        }
        Real t = 0;
        test.face = test.t ? nearestFace(data, rays_.back(), Hit{}.t, t) : -1;
        if (test.face < 0) return;
        for (int c = 0; c < 3; ++c) test.faceVertices[c] = data.faces[test.face][c] + 1;
        if (!test.meshPath.empty()) test.faceLine = faceLines_.lineOf(test.meshPath, test.face);
    }
    void enterTransform(const Transform& transform) override {
        enter(transform);
        rays_.push_back(transform.toObject(rays_.back()));
        path_.back().objectToWorld = transform.objectToWorld();
        path_.back().localRay = rays_.back();
    }
    void leaveTransform() override {
        rays_.pop_back();
        leave();
    }
    void enterGroup(const Object3D& group) override { enter(group, true); }
    void leaveGroup() override { leave(); }

private:
    // A step onto `object`: the next child of the Group above, or the child
    // of a Transform (or the root: childIndex -1).
    void enter(const Object3D& object, bool isGroup = false) {
        PathStep step;
        step.kind = object.kind();
        if (!nextChild_.empty() && nextChild_.back() >= 0) step.childIndex = nextChild_.back()++;
        if (const auto origin = provenance_.objects.find(&object); origin != provenance_.objects.end())
            step.loc = origin->second.keyword;
        path_.push_back(std::move(step));
        nextChild_.push_back(isGroup ? 0 : -1);
    }
    void leave() {
        path_.pop_back();
        nextChild_.pop_back();
    }

    ObjectTest& testPrimitive(const Object3D& object) {
        enter(object);
        ObjectTest test;
        test.path = path_;
        leave();
        Hit hit;
        if (object.intersect(rays_.back(), hit)) {
            test.t = hit.t;
            test.objectNormal = hit.normal;
        }
        tests_.push_back(std::move(test));
        return tests_.back();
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
    std::vector<int> nextChild_;  // per step of path_: a Group's next child index, -1 for the rest
    std::vector<Ray> rays_;       // the ray in each Transform's space, the world's first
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
        term.kind = light.kind();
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

namespace {

// The first `count` samples' colours of pixel (i, j) under --adaptive.
std::vector<Vec3> nestedColours(const Scene& scene, const Object3D& objects, const NestedSampler& sampler, int i,
                                int j, int from, int count) {
    std::vector<Vec3> colours;
    const NestedSampler::Pixel pixel = sampler.pixel(i, j);
    for (int s = from; s < count; ++s) {
        Real x = 0, y = 0;
        sampler.position(pixel, s, x, y);
        colours.push_back(traceRay(scene, objects, scene.camera.generateRay(x, y)));
    }
    return colours;
}

// The adaptive tracer's decisions on the pixel, made again with its own
// functions from the same samples: fills e's contrast and rounds, returns
// the colours of all the samples the pixel takes.
std::vector<Vec3> replayAdaptive(const Scene& scene, const Object3D& objects, const ExplainRequest& request,
                                 PixelExplanation& e) {
    const AdaptiveSampling& settings = *request.adaptive;
    const NestedSampler sampler(request.seed);
    const auto firstMean = [](const std::vector<Vec3>& first) {
        PixelEstimate estimate;
        for (const Vec3& c : first) estimate.add(c);
        return estimate.mean;
    };
    std::vector<Vec3> colours = nestedColours(scene, objects, sampler, request.x, request.y, 0, settings.minSamples);
    const Vec3 own = firstMean(colours);
    for (int j = std::max(request.y - 1, 0); j <= std::min(request.y + 1, scene.camera.height() - 1); ++j)
        for (int i = std::max(request.x - 1, 0); i <= std::min(request.x + 1, scene.camera.width() - 1); ++i)
            if (i != request.x || j != request.y)
                e.neighbourContrast = std::max(
                    e.neighbourContrast,
                    contrastLevels(own, firstMean(nestedColours(scene, objects, sampler, i, j, 0, settings.minSamples))));
    PixelEstimate estimate;
    for (const Vec3& c : colours) estimate.add(c);
    for (;;) {
        const bool more = refinesFurther(estimate, e.neighbourContrast, settings);
        e.rounds.push_back({estimate.count, estimate.errorLevels(), more});
        if (!more) return colours;
        for (const Vec3& c : nestedColours(scene, objects, sampler, request.x, request.y, estimate.count,
                                           nextCount(estimate.count, settings))) {
            colours.push_back(c);
            estimate.add(c);
        }
    }
}

void checkPixel(const PerspectiveCamera& camera, const ExplainRequest& request) {
    if (request.x < 0 || request.x >= camera.width() || request.y < 0 || request.y >= camera.height())
        throw UsageError("pixel (" + std::to_string(request.x) + ", " + std::to_string(request.y) +
                         ") is outside the " + std::to_string(camera.width()) + "x" +
                         std::to_string(camera.height()) + " image");
}

void checkSample(const ExplainRequest& request, int samples) {
    if (request.sample && (*request.sample < 0 || *request.sample >= samples))
        throw UsageError("--sample " + std::to_string(*request.sample) + " is not one of the " +
                         std::to_string(samples) + " samples (0.." + std::to_string(samples - 1) + ")");
}

// What the explanation says of the pixel before its samples: the image, the
// camera, the background and where the scene gave them.
void describeSetting(const Scene& scene, const ExplainRequest& request, int samples, PixelExplanation& e) {
    const PerspectiveCamera& camera = scene.camera;
    e.sceneFile = scene.sourceFiles.empty() ? std::string() : scene.sourceFiles.front();
    e.width = camera.width();
    e.height = camera.height();
    e.x = request.x;
    e.y = request.y;
    e.rowFromTop = camera.height() - 1 - request.y;
    e.samplesPerPixel = samples;
    e.seed = request.seed;
    e.adaptive = request.adaptive;
    e.cameraCenter = camera.center();
    e.cameraW = camera.w();
    e.cameraH = camera.h();
    e.cameraU = camera.u();
    e.focal = camera.focal();
    e.background = scene.background;
    e.backgroundLoc = scene.provenance.background;
    e.materialLocs = scene.provenance.materials;
}

// The hit of one sample's ray, as the renderer shades it.
void describeHit(const Scene& scene, const Hit& hit, SampleReport& report) {
    report.hit = hit.found();
    if (!report.hit) return;
    report.t = hit.t;
    report.point = report.ray.at(hit.t);
    report.worldNormal = hit.normal;
    report.material = hit.material;
    report.lights = lightTerms(scene, report.ray, hit);
}

}  // namespace

PixelExplanation explainPixel(const Scene& scene, const Object3D& objects, const ExplainRequest& request) {
    checkPixel(scene.camera, request);
    std::vector<Vec3> adaptiveColours;
    PixelExplanation e;
    if (request.adaptive) adaptiveColours = replayAdaptive(scene, objects, request, e);
    const int samples = request.adaptive ? static_cast<int>(adaptiveColours.size()) : std::max(1, request.samplesPerPixel);
    checkSample(request, samples);
    describeSetting(scene, request, samples, e);

    FaceLines faceLines;
    ObjectWalk walk(scene.provenance, faceLines);
    const PixelSampler sampler(samples, request.seed);
    const NestedSampler nested(request.seed);
    Vec3 mean;
    for (int s = 0; s < samples; ++s) {
        SampleReport report;
        report.index = s;
        if (request.adaptive)
            nested.position(nested.pixel(request.x, request.y), s, report.x, report.y);
        else
            sampler.position(request.x, request.y, s, report.x, report.y);
        report.ray = scene.camera.generateRay(report.x, report.y);
        Hit hit;
        report.color = traceRay(scene, objects, report.ray, hit);
        mean = runningMean(mean, report.color, s);
        if (request.sample && *request.sample != s) continue;
        describeHit(scene, hit, report);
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
