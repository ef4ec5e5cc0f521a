// The command line: argument handling, messages and exit codes. Everything
// else lives in the library.
#include <cstdio>
#include <iostream>
#include <new>
#include <string>
#include <string_view>
#include <vector>

#include "raycast/bmp.h"
#include "raycast/error.h"
#include "raycast/image_diff.h"
#include "raycast/obj_loader.h"
#include "raycast/output_file.h"
#include "raycast/parse_number.h"
#include "raycast/renderer.h"
#include "raycast/scene_parser.h"

using namespace raycast;

namespace {

constexpr std::string_view kUsage =
    "usage: raycast [--quiet] SCENE.txt OUT.bmp\n"
    "       raycast diff A.bmp B.bmp [--tolerance LEVELS] [--max-fraction F] [--out DIFF.bmp]\n"
    "       raycast --help | --version\n";

constexpr std::string_view kHelp =
    "Renders a scene in the MIT 6.837 / Tsinghua PA1 ray caster format to a 24-bit BMP.\n"
    "\n"
    "  --quiet              print nothing but errors\n"
    "  --help               show this help\n"
    "  --version            show the version\n"
    "\n"
    "diff compares two BMPs: it prints the largest and mean channel difference and the\n"
    "share of pixels off by more than LEVELS (default 0); it exits 0 when that share is\n"
    "at most F (default 0), 1 when not, 2 when an image cannot be read. --out writes a\n"
    "picture of the difference: A in dim grey, offending pixels in red.\n"
    "\n"
    "Exit codes: 0 success, 1 images differ (diff), 2 bad usage, 3 malformed scene or mesh,\n"
    "4 file cannot be read or written.\n";

struct UsageFailure {
    std::string message;
};

int runDiff(const std::vector<std::string_view>& args) {
    std::vector<std::string> files;
    int tolerance = 0;
    Real maxFraction = 0;
    std::string out;
    for (std::size_t i = 0; i < args.size(); ++i) {
        const std::string_view a = args[i];
        auto value = [&]() -> std::string_view {
            if (i + 1 >= args.size()) throw UsageFailure{"option " + std::string(a) + " needs a value"};
            return args[++i];
        };
        if (a == "--tolerance") {
            const std::string_view v = value();
            if (!parseInt(v, tolerance) || tolerance < 0 || tolerance > 255)
                throw UsageFailure{"--tolerance takes a level 0..255, not '" + std::string(v) + "'"};
        } else if (a == "--max-fraction") {
            const std::string_view v = value();
            if (!parseReal(v, maxFraction) || maxFraction < 0 || maxFraction > 1)
                throw UsageFailure{"--max-fraction takes a number in 0..1, not '" + std::string(v) + "'"};
        } else if (a == "--out") {
            out = std::string(value());
        } else if (a.size() > 1 && a[0] == '-') {
            throw UsageFailure{"unknown option '" + std::string(a) + "'"};
        } else {
            files.emplace_back(a);
        }
    }
    if (files.size() != 2) throw UsageFailure{"diff needs exactly two images"};
    if (!out.empty()) checkOutputPath(out);
    RgbImage a, b;
    try {
        a = decodeBmp(readFile(files[0]), files[0]);
        b = decodeBmp(readFile(files[1]), files[1]);
    } catch (const IoError& e) {
        std::cerr << "raycast diff: " << e.what() << '\n';
        return 2;
    }
    if (a.width != b.width || a.height != b.height) {
        std::cout << "size: " << a.width << "x" << a.height << " vs " << b.width << "x" << b.height << '\n';
        std::cerr << "raycast diff: images differ in size\n";
        return 1;
    }
    const ImageDiff diff = compareImages(a, b, tolerance);
    std::cout << "max_difference: " << diff.maxDifference << '\n'
              << "mean_difference: " << diff.meanDifference << '\n'
              << "pixels_over_tolerance: " << diff.pixelsOver << '\n'
              << "fraction_over_tolerance: " << diff.fractionOver << '\n';
    if (!out.empty()) writeFileAtomically(out, encodeBmp(diff.picture));
    return diff.fractionOver <= maxFraction ? 0 : 1;
}

int runRender(const std::vector<std::string_view>& args) {
    std::vector<std::string> files;
    bool quiet = false;
    for (const std::string_view a : args) {
        if (a == "--quiet") {
            quiet = true;
        } else if (a.size() > 1 && a[0] == '-') {
            throw UsageFailure{"unknown option '" + std::string(a) + "'"};
        } else {
            files.emplace_back(a);
        }
    }
    if (files.size() != 2) throw UsageFailure{files.size() < 2 ? "missing arguments" : "too many arguments"};
    const std::string& scenePath = files[0];
    const std::string& outPath = files[1];
    checkOutputPath(outPath);
    std::vector<std::string> warnings;
    const Scene scene = loadScene(scenePath, warnings);
    if (!quiet)
        for (const auto& w : warnings) std::cerr << w << '\n';
    const Image image = render(scene);
    writeFileAtomically(outPath, encodeBmp(quantize(image)));
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    const std::vector<std::string_view> args(argv + 1, argv + argc);
    try {
        if (args.size() == 1 && args[0] == "--help") {
            std::cout << kUsage << '\n' << kHelp;
            return 0;
        }
        if (args.size() == 1 && args[0] == "--version") {
            std::cout << "raycast " << RAYCAST_VERSION << '\n';
            return 0;
        }
        if (!args.empty() && args[0] == "diff") return runDiff({args.begin() + 1, args.end()});
        return runRender(args);
    } catch (const UsageFailure& e) {
        std::cerr << "raycast: error: " << e.message << '\n' << kUsage;
        return static_cast<int>(ExitCode::Usage);
    } catch (const InputError& e) {
        std::cerr << e.what() << '\n';
        return static_cast<int>(e.code());
    } catch (const Error& e) {
        std::cerr << "raycast: " << e.what() << '\n';
        if (e.code() == ExitCode::Usage) std::cerr << kUsage;
        return static_cast<int>(e.code());
    } catch (const std::bad_alloc&) {
        std::cerr << "raycast: error: out of memory\n";
        return static_cast<int>(ExitCode::Io);
    }
}
