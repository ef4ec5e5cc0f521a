// `raycast explain SCENE.txt X Y`: everything the render computes for one pixel.
#include <iostream>
#include <memory>

#include "commands.h"
#include "raycast/render/explain.h"
#include "raycast/render/explain_format.h"
#include "raycast/accel/scene_bvh.h"
#include "raycast/io/scene_parser.h"

namespace raycast::cli {

namespace {

struct ExplainArgs {
    ExplainRequest request;
    AdaptiveArgs adaptive;
    int width = 0, height = 0;
    bool json = false;
    Accel accel;
};

Command makeExplainCommand(ExplainArgs& e) {
    return withAdaptiveRows(Command{
        "explain",
        "SCENE.txt X Y",
        {
            {"--spp", "N", 1, {}, "the render's samples per pixel (default 1)",
             [&e](const Args& v) {
                 e.request.samplesPerPixel = intValue("--spp", v[0], 1, 65536, "a count 1..65536");
                 e.adaptive.sppGiven = true;
             }},
            {"--seed", "S", 1, {}, "the render's jitter seed (default 0)",
             [&e](const Args& v) { e.request.seed = parseSeed(v[0]); }},
            {"--sample", "K", 1, {}, "report only sample K (the colour is still the mean of all)",
             [&e](const Args& v) { e.request.sample = intValue("--sample", v[0], 0, 65535, "a sample 0..65535"); }},
            {"--size", "W H", 2, {}, "the render's --size",
             [&e](const Args& v) {
                 const auto [w, h] = parseSize(v);
                 e.width = w;
                 e.height = h;
             }},
            {"--accel", "auto|bvh|lbvh|screen|none", 1, {}, "the render's --accel (the same bytes every way; one ray\nneeds no bins: screen traces by trees)",
             [&e](const Args& v) { e.accel = parseAccel(v[0]); }},
            {"--json", "", 0, {}, "one JSON object instead of text (keys: README)",
             [&e](const Args&) { e.json = true; }},
        },
        "Prints, for pixel (X, Y), X from the left and Y from the bottom row (the course's\n"
        "generateRay convention), the samples, the camera ray, every object in scene order\n"
        "with its t and where the scene writes it, the nearest hit, its shading per light\n"
        "and the stored bytes: those of the rendered image, for the same options; with\n"
        "--adaptive, also why the pixel took the samples it took.\n"},
        e.adaptive, false);
}

}  // namespace

const Command& explainCommand() {
    static ExplainArgs unused;
    static const Command command = makeExplainCommand(unused);
    return command;
}

int runExplain(const Args& args) {
    ExplainArgs e;
    const Args operands = parseOptions(makeExplainCommand(e), args);
    if (operands.size() > 3) throw UsageFailure{"too many arguments: explain takes SCENE.txt X Y"};
    if (operands.size() < 3) throw UsageFailure{"explain needs SCENE.txt X Y"};
    e.request.adaptive = adaptiveSettings(e.adaptive);
    // Out-of-range positions are reported against the image size by explainPixel.
    e.request.x = intValue("explain X", operands[1], -(1 << 30), 1 << 30, "a pixel column");
    e.request.y = intValue("explain Y", operands[2], -(1 << 30), 1 << 30, "a pixel row");
    setStage("parsing the scene");
    Scene scene = loadScene(std::string(operands[0]), [](const std::string& warning) { std::cerr << warning << '\n'; });
    if (e.width > 0) scene.camera = scene.camera.withResolution(e.width, e.height);
    // The render's own intersection structure: its nearest hits are the image's.
    setStage("building the BVH");
    const std::unique_ptr<SceneBvh> bvh =
        e.accel.trees ? std::make_unique<SceneBvh>(*scene.group, 1, nullptr, e.accel.meshBuild) : nullptr;
    const Object3D& objects = bvh ? static_cast<const Object3D&>(*bvh) : *scene.group;
    setStage("explaining the pixel");
    const PixelExplanation explanation = explainPixel(scene, objects, e.request);
    std::cout << (e.json ? explanationJson(explanation) : explanationText(explanation));
    return 0;
}

}  // namespace raycast::cli
