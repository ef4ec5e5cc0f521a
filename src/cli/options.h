#pragma once
// The command line's options, one table row each: the parser, the usage
// line and the help text all come from the same rows.
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "raycast/core/real.h"
#include "raycast/io/image_format.h"

namespace raycast::cli {

// A command-line mistake: main prints it with the command's usage, exit 2.
struct UsageFailure {
    std::string message;
};

using Args = std::vector<std::string_view>;

struct Option {
    std::string_view name;    // "--threads"
    std::string_view values;  // "N", "W H", "" for a flag: as the usage shows them
    int arity = 0;            // how many values always follow
    // With `trailingNumbers` = K, K more numbers may follow, all or none
    // (--depth FILE [NEAR FAR]); fewer is a usage error naming the missing one.
    std::vector<std::string_view> trailingNumbers;
    std::string_view help;
    std::function<void(const Args& values)> apply;
};

// One command: its name ("" for the render), what goes after the options,
// its rows and a paragraph after them.
struct Command {
    std::string_view name;
    std::string_view operands;  // "SCENE.txt OUT.bmp|-"
    std::vector<Option> options;
    std::string_view about;
};

// Applies every option of `args` and returns the operands in order. Unknown
// options are refused with the nearest known name; `--` ends the options.
Args parseOptions(const Command& command, const Args& args);

// "raycast [--threads N] ... SCENE.txt OUT.bmp", wrapped at 80 columns
// after a leading "usage: ".
std::string usageLine(const Command& command);
// A line per option, --help (and the render's --version), then `about`:
// what --help prints below the usage.
std::string optionsHelp(const Command& command);

// The value of `option` as an integer in [low, high], or a usage error
// "OPTION takes WHAT, not 'VALUE'".
int intValue(std::string_view option, std::string_view value, int low, int high, std::string_view what);
Real realValue(std::string_view option, std::string_view value, Real low, Real high, std::string_view what);
// The value of --format (bmp, png or ppm), or a usage error naming the three.
ImageFormat imageFormatValue(std::string_view value);

// Sets `path` to the FILE of an output option (--depth FILE): given twice,
// the first file would be left unwritten without a word, so it is refused.
void setOutputPath(std::string& path, std::string_view value, std::string_view option);

}  // namespace raycast::cli
