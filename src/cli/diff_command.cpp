// `raycast diff A B`: how far two images are apart, and where.
#include <iostream>

#include "commands.h"
#include "raycast/io/image_format.h"
#include "raycast/core/error.h"
#include "raycast/render/image_diff.h"
#include "raycast/io/obj_loader.h"
#include "raycast/io/output_set.h"

namespace raycast::cli {

namespace {

struct DiffRequest {
    int tolerance = 0;
    Real maxFraction = 0;
    std::string out;
    int list = 0;
};

Command makeDiffCommand(DiffRequest& d) {
    return Command{
        "diff",
        "A B",
        {
            {"--tolerance", "LEVELS", 1, {}, "a channel may differ by this many levels (default 0)",
             [&d](const Args& v) { d.tolerance = intValue("--tolerance", v[0], 0, 255, "a level 0..255"); }},
            {"--max-fraction", "F", 1, {}, "the share of pixels that may differ more (default 0)",
             [&d](const Args& v) { d.maxFraction = realValue("--max-fraction", v[0], 0, 1, "a number in 0..1"); }},
            {"--out", "DIFF", 1, {}, "write a picture of the difference: A in dim grey,\noffending pixels in red",
             [&d](const Args& v) { d.out = std::string(v[0]); }},
            {"--list", "N", 1, {}, "print the N pixels that differ most (largest channel difference\nfirst, ties top row first, then left to right), as X Y from the\nbottom row, ready for `raycast explain SCENE X Y`",
             [&d](const Args& v) { d.list = intValue("--list", v[0], 1, int{kMaxPixels}, "a count of at least 1"); }},
        },
        "A and B are BMP, PNG or PPM images. Prints the largest and mean channel difference and the share of pixels off by more\n"
        "than LEVELS; exits 0 when that share is at most F, 1 when not (or the sizes differ),\n"
        "2 when an image cannot be read.\n"};
}

// An image that cannot be read is exit 2 for diff (as for the usage).
RgbImage readImage(const std::string& path) {
    try {
        return decodeImage(readFile(path), path);
    } catch (const IoError& e) {
        throw CommandFailure{std::string("raycast diff: ") + e.what(), static_cast<int>(ExitCode::Usage)};
    }
}

}  // namespace

const Command& diffCommand() {
    static DiffRequest unused;
    static const Command command = makeDiffCommand(unused);
    return command;
}

int runDiff(const Args& args) {
    DiffRequest d;
    const Args files = parseOptions(makeDiffCommand(d), args);
    if (files.size() != 2) throw UsageFailure{"diff needs exactly two images"};
    OutputSet outputs;
    ImageFormat outFormat = ImageFormat::Bmp;
    if (!d.out.empty()) {
        outputs.add(d.out, "--out");
        outputs.refuseInput(std::string(files[0]), "image A");
        outputs.refuseInput(std::string(files[1]), "image B");
        outFormat = outputs.imageFormatOf(0, std::nullopt);
    }
    setStage("reading the images");
    const RgbImage a = readImage(std::string(files[0]));
    const RgbImage b = readImage(std::string(files[1]));
    if (a.width != b.width || a.height != b.height) {
        std::cout << "size: " << a.width << "x" << a.height << " vs " << b.width << "x" << b.height << '\n';
        std::cerr << "raycast diff: images differ in size\n";
        return static_cast<int>(ExitCode::Mismatch);
    }
    const ImageDiff diff = compareImages(a, b, d.tolerance);
    std::cout << "max_difference: " << diff.maxDifference << '\n'
              << "mean_difference: " << diff.meanDifference << '\n'
              << "pixels_over_tolerance: " << diff.pixelsOver << '\n'
              << "fraction_over_tolerance: " << diff.fractionOver << '\n';
    if (d.list > 0) std::cout << differenceListText(largestDifferences(a, b, static_cast<std::size_t>(d.list)), a.height);
    if (!d.out.empty()) {
        setStage("writing the difference picture");
        stageImage(outputs, 0, diff.picture, outFormat);
        outputs.commit();
    }
    return diff.fractionOver <= d.maxFraction ? 0 : static_cast<int>(ExitCode::Mismatch);
}

}  // namespace raycast::cli
