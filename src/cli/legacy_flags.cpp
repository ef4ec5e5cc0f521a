#include "commands.h"

#include <string>

namespace raycast::cli {

std::string legacyEquivalent(const Args& args) {
    std::string input, output, size, depth, normals;
    bool legacy = false;
    for (std::size_t i = 0; i < args.size(); ++i) {
        const std::string_view a = args[i];
        const auto take = [&](int n) {
            std::string words;
            for (int k = 0; k < n && i + 1 < args.size(); ++k) words += (k ? " " : "") + std::string(args[++i]);
            return words;
        };
        if (a == "-input") {
            input = take(1);
        } else if (a == "-output") {
            output = take(1);
        } else if (a == "-size") {
            size = take(2);
        } else if (a == "-depth") {
            // 6.837: -depth NEAR FAR FILE; raycast: --depth FILE NEAR FAR.
            const std::string range = take(2);
            depth = take(1) + " " + range;
        } else if (a == "-normals") {
            normals = take(1);
        } else {
            continue;
        }
        legacy = true;
    }
    if (!legacy) return {};
    std::string command = "raycast";
    if (!size.empty()) command += " --size " + size;
    if (!depth.empty()) command += " --depth " + depth;
    if (!normals.empty()) command += " --normals " + normals;
    return command + " " + (input.empty() ? "SCENE.txt" : input) + " " + (output.empty() ? "OUT.bmp" : output);
}

}  // namespace raycast::cli
