// --adaptive, --min-spp, --max-spp, --threshold (and the render's
// --samples-map): the rows the render and explain share, and their checks.
#include <algorithm>

#include "commands.h"

namespace raycast::cli {

namespace {

std::vector<Option> adaptiveOptions(AdaptiveArgs& a, bool withSamplesMap) {
    std::vector<Option> rows{
        {"--adaptive", "", 0, {},
         "samples where the image needs them: each pixel starts with\n--min-spp samples and takes more, doubling, up to --max-spp,\nuntil its error is estimated within --threshold levels",
         [&a](const Args&) { a.adaptive = true; }},
        {"--min-spp", "N", 1, {}, "--adaptive: the samples every pixel takes (default 4)",
         [&a](const Args& v) { a.minSamples = intValue("--min-spp", v[0], 1, 65536, "a count 1..65536"); }},
        {"--max-spp", "N", 1, {}, "--adaptive: the most samples a pixel takes (default 64)",
         [&a](const Args& v) { a.maxSamples = intValue("--max-spp", v[0], 1, 65536, "a count 1..65536"); }},
        {"--threshold", "LEVELS", 1, {}, "--adaptive: the error a pixel may keep, in levels of 255\n(default 0.5)",
         [&a](const Args& v) { a.threshold = realValue("--threshold", v[0], 0, 255, "a number of levels from 0 to 255"); }},
    };
    if (withSamplesMap)
        rows.push_back({"--samples-map", "FILE", 1, {},
                        "--adaptive: also write the samples each pixel took as grey,\nblack at --min-spp, white at --max-spp",
                        [&a](const Args& v) { setOutputPath(a.samplesMapPath, v[0], "--samples-map"); }});
    return rows;
}

}  // namespace

// After --spp, where a reader of --help looks for them.
Command withAdaptiveRows(Command command, AdaptiveArgs& a, bool withSamplesMap) {
    const auto spp = std::find_if(command.options.begin(), command.options.end(),
                                  [](const Option& option) { return option.name == "--spp"; });
    const std::vector<Option> rows = adaptiveOptions(a, withSamplesMap);
    command.options.insert(spp == command.options.end() ? spp : spp + 1, rows.begin(), rows.end());
    return command;
}

// Each of the options without --adaptive, or --spp with it, is a mistake the
// user should hear about, not a silent no-op.
std::optional<AdaptiveSampling> adaptiveSettings(const AdaptiveArgs& a) {
    if (!a.adaptive) {
        const char* stray = a.minSamples ? "--min-spp" : a.maxSamples ? "--max-spp" : a.threshold ? "--threshold"
                                                      : !a.samplesMapPath.empty() ? "--samples-map" : nullptr;
        if (stray) throw UsageFailure{std::string(stray) + " applies to --adaptive sampling: add --adaptive"};
        return std::nullopt;
    }
    if (a.sppGiven)
        throw UsageFailure{"--spp cannot be combined with --adaptive, which places its own jittered samples "
                           "(--min-spp and --max-spp bound how many): drop one of them"};
    AdaptiveSampling s;
    // One bound alone moves the other's default out of its way.
    s.minSamples = a.minSamples.value_or(std::min(s.minSamples, a.maxSamples.value_or(s.minSamples)));
    s.maxSamples = a.maxSamples.value_or(std::max(s.maxSamples, s.minSamples));
    s.threshold = a.threshold.value_or(s.threshold);
    if (s.minSamples > s.maxSamples)
        throw UsageFailure{"--min-spp " + std::to_string(s.minSamples) + " is more than --max-spp " +
                           std::to_string(s.maxSamples)};
    return s;
}

}  // namespace raycast::cli
