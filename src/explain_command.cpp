#include "raycast/explain_command.h"

#include <charconv>
#include <iostream>
#include <memory>
#include <string>

#include "raycast/error.h"
#include "raycast/explain_format.h"
#include "raycast/parse_number.h"
#include "raycast/scene_bvh.h"
#include "raycast/scene_parser.h"

namespace raycast {

namespace {

struct ExplainArgs {
    std::vector<std::string> positional;
    ExplainRequest request;
    int width = 0, height = 0;
    bool json = false, accelerate = true;
};

int intIn(std::string_view text, std::string_view option, int low, int high) {
    int value = 0;
    if (!parseInt(text, value) || value < low || value > high)
        throw UsageError(std::string(option) + " takes an integer " + std::to_string(low) + ".." +
                         std::to_string(high) + ", not '" + std::string(text) + "'");
    return value;
}

ExplainArgs parseExplainArgs(const std::vector<std::string_view>& args) {
    ExplainArgs parsed;
    for (std::size_t i = 0; i < args.size(); ++i) {
        const std::string_view a = args[i];
        const auto value = [&]() -> std::string_view {
            if (i + 1 >= args.size()) throw UsageError("option " + std::string(a) + " needs a value");
            return args[++i];
        };
        if (a == "--json") {
            parsed.json = true;
        } else if (a == "--spp") {
            parsed.request.samplesPerPixel = intIn(value(), a, 1, 65536);
        } else if (a == "--sample") {
            parsed.request.sample = intIn(value(), a, 0, 65535);
        } else if (a == "--seed") {
            const std::string_view v = value();
            const auto [end, ec] = std::from_chars(v.data(), v.data() + v.size(), parsed.request.seed);
            if (v.empty() || ec != std::errc() || end != v.data() + v.size())
                throw UsageError("--seed takes a non-negative integer, not '" + std::string(v) + "'");
        } else if (a == "--size") {
            parsed.width = intIn(value(), "--size", 1, 1 << 28);
            parsed.height = intIn(value(), "--size", 1, 1 << 28);
            if (static_cast<long long>(parsed.width) * parsed.height > SceneParser::kMaxPixels)
                throw UsageError("--size: at most 2^28 pixels in all");
        } else if (a == "--accel") {
            const std::string_view v = value();
            if (v != "bvh" && v != "none") throw UsageError("--accel takes bvh or none, not '" + std::string(v) + "'");
            parsed.accelerate = v == "bvh";
        } else if (a.size() > 1 && a[0] == '-' && !(a[1] >= '0' && a[1] <= '9')) {
            throw UsageError("explain: unknown option '" + std::string(a) + "'");
        } else {
            parsed.positional.emplace_back(a);
        }
    }
    if (parsed.positional.size() != 3) throw UsageError("explain needs SCENE.txt X Y");
    // Out-of-range values are reported against the image size by explainPixel.
    parsed.request.x = intIn(parsed.positional[1], "explain X", -(1 << 30), 1 << 30);
    parsed.request.y = intIn(parsed.positional[2], "explain Y", -(1 << 30), 1 << 30);
    return parsed;
}

}  // namespace

int runExplain(const std::vector<std::string_view>& args) {
    const ExplainArgs parsed = parseExplainArgs(args);
    Scene scene = loadScene(parsed.positional[0], [](const std::string& warning) { std::cerr << warning << '\n'; });
    if (parsed.width > 0) scene.camera = scene.camera.withResolution(parsed.width, parsed.height);
    // The render's own intersection structure: its nearest hits are the image's.
    std::unique_ptr<SceneBvh> bvh;
    if (parsed.accelerate) bvh = std::make_unique<SceneBvh>(*scene.group, 1);
    const Object3D& objects = bvh ? static_cast<const Object3D&>(*bvh) : *scene.group;
    const PixelExplanation explanation = explainPixel(scene, objects, parsed.request);
    std::cout << (parsed.json ? explanationJson(explanation) : explanationText(explanation));
    return 0;
}

}  // namespace raycast
