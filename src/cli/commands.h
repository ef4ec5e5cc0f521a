#pragma once
// The subcommands of the command line, each a function of its arguments
// returning the exit code; errors are thrown for main to print.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "options.h"
#include "raycast/accel/bvh.h"
#include "raycast/io/image_format.h"
#include "raycast/io/output_set.h"
#include "raycast/render/renderer.h"

namespace raycast::cli {

// The scene file itself cannot be read: an I/O failure (exit 4) that main
// reports with the usage, as it is most often a mistyped name.
struct SceneUnreadable {
    std::string message;
};

// A failure whose message is complete as it is (main prints it alone).
struct CommandFailure {
    std::string message;
    int exitCode;
};

// What the run is doing, for the message when memory runs out.
void setStage(std::string_view stage);
std::string_view currentStage();

// Output k of `set` is `image`'s file in `format`, written as it is encoded.
inline void stageImage(OutputSet& set, std::size_t k, const RgbImage& image, ImageFormat format) {
    set.stage(k, [&](const ByteSink& sink) { writeImage(image, format, sink); }, imageFileSize(image, format));
}

// The command tables (their usage and help) and the runs.
const Command& renderCommand();
const Command& mergeCommand();
const Command& diffCommand();
const Command& explainCommand();
int runRender(const Args& args);
int runMerge(const Args& args);
int runDiff(const Args& args);
int runExplain(const Args& args);

// Option values shared by the render and explain.
std::uint64_t parseSeed(std::string_view value);
std::pair<int, int> parseSize(const Args& values);  // --size W H
// --accel auto|bvh|lbvh|screen|none: whether to build trees, how the mesh
// trees are built (none: each by SceneBvh's rule, meshBuildFor), and when a
// uniform render bins meshes by the screen instead (screen_bins.h).
struct Accel {
    enum class Bins { kNever, kWhereCheaper, kAlways };
    bool trees = true;
    std::optional<BvhBuild> meshBuild;
    Bins bins = Bins::kWhereCheaper;
};
Accel parseAccel(std::string_view value);

// --adaptive and its options, as the render and explain take them: rows for
// a command's table, and the settings they make (checked together).
struct AdaptiveArgs {
    bool adaptive = false, sppGiven = false;
    std::optional<int> minSamples, maxSamples;
    std::optional<Real> threshold;
    std::string samplesMapPath;  // the render only
};
// `command` with the rows (and --samples-map) inserted right after its --spp.
Command withAdaptiveRows(Command command, AdaptiveArgs& a, bool withSamplesMap);
// The settings, or none without --adaptive; throws UsageFailure for an
// option of it without --adaptive, for --spp with it, for min > max.
std::optional<AdaptiveSampling> adaptiveSettings(const AdaptiveArgs& a);

// When `args` are the MIT 6.837 ray caster's flags (-input, -output, -size,
// -depth, -normals), the raycast command that does the same; else empty.
std::string legacyEquivalent(const Args& args);

}  // namespace raycast::cli
