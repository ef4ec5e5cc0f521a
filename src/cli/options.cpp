#include "options.h"

#include <charconv>
#include <system_error>

#include "raycast/core/error.h"
#include "raycast/core/suggest.h"
#include "raycast/io/parse_number.h"

namespace raycast::cli {

namespace {

const Option* find(const Command& command, std::string_view name) {
    for (const Option& option : command.options)
        if (option.name == name) return &option;
    return nullptr;
}

// A word meant as a number: one, or one beyond Real's range or not finite
// ("1e999", "inf", "nan"), which the option then refuses by name instead of
// taking it for an operand.
bool isNumberLike(std::string_view word) {
    Real ignored = 0;
    if (parseReal(word, ignored)) return true;
    if (!word.empty() && word[0] == '+') word.remove_prefix(1);
    double value = 0;
    const auto [end, error] = std::from_chars(word.data(), word.data() + word.size(), value);
    return !word.empty() && end == word.data() + word.size() &&
           (error == std::errc{} || error == std::errc::result_out_of_range);
}

[[noreturn]] void unknownOption(const Command& command, std::string_view word) {
    std::vector<std::string_view> names;
    for (const Option& option : command.options) names.push_back(option.name);
    names.push_back("--help");
    std::string where = command.name.empty() ? "" : " for " + std::string(command.name);
    throw UsageFailure{"unknown option " + quoteForMessage(word) + where + didYouMean(word, names)};
}

// The values of `option` at args[i + 1...]; advances i past them.
Args takeValues(const Option& option, const Args& args, std::size_t& i) {
    Args values;
    for (int k = 0; k < option.arity; ++k) {
        if (i + 1 >= args.size())
            throw UsageFailure{"option " + std::string(option.name) + " needs " + std::string(option.values)};
        values.push_back(args[++i]);
    }
    std::size_t numbers = 0;
    while (numbers < option.trailingNumbers.size() && i + 1 + numbers < args.size() &&
           isNumberLike(args[i + 1 + numbers]))
        ++numbers;
    if (numbers > 0 && numbers < option.trailingNumbers.size())
        throw UsageFailure{std::string(option.name) + " " + std::string(option.values) + ": " +
                           std::string(option.trailingNumbers[numbers]) + " is missing after " +
                           quoteForMessage(args[i + numbers])};
    for (std::size_t k = 0; k < numbers; ++k) values.push_back(args[++i]);
    return values;
}

}  // namespace

Args parseOptions(const Command& command, const Args& args) {
    Args operands;
    bool optionsEnded = false;
    for (std::size_t i = 0; i < args.size(); ++i) {
        const std::string_view word = args[i];
        // A negative number is no option: an operand (explain's X and Y).
        if (optionsEnded || word == "-" || word.size() < 2 || word[0] != '-' || isNumberLike(word)) {
            operands.push_back(word);
        } else if (word == "--") {
            optionsEnded = true;
        } else if (const Option* option = find(command, word)) {
            option->apply(takeValues(*option, args, i));
        } else {
            unknownOption(command, word);
        }
    }
    return operands;
}

std::string usageLine(const Command& command) {
    std::string head = "raycast";
    if (!command.name.empty()) head.append(" ").append(command.name);
    std::string out = head, line = "usage: " + head;
    const std::string indent(line.size(), ' ');
    const auto add = [&](const std::string& piece) {
        if (line.size() + 1 + piece.size() > 80) {
            out.append("\n").append(indent);
            line = indent;
        }
        out.append(" ").append(piece);
        line.append(" ").append(piece);
    };
    for (const Option& option : command.options) {
        std::string piece = "[" + std::string(option.name);
        if (!option.values.empty()) piece.append(" ").append(option.values);
        add(piece + "]");
    }
    add(std::string(command.operands));
    return out + "\n";
}

std::string optionsHelp(const Command& command) {
    constexpr std::size_t kColumn = 23;
    std::string out;
    for (const Option& option : command.options) {
        std::string left = "  " + std::string(option.name);
        if (!option.values.empty()) left.append(" ").append(option.values);
        left.resize(std::max(left.size() + 2, kColumn), ' ');
        // Help lines after the first are indented to the same column.
        std::string help(option.help);
        for (std::size_t at = help.find('\n'); at != std::string::npos; at = help.find('\n', at + kColumn + 1))
            help.insert(at + 1, std::string(kColumn, ' '));
        out.append(left).append(help).append("\n");
    }
    out.append("  --help, -h").append(kColumn - 12, ' ').append("show this help\n");
    if (command.name.empty()) out.append("  --version").append(kColumn - 11, ' ').append("show the version\n");
    if (!command.about.empty()) out.append("\n").append(command.about);
    return out;
}

int intValue(std::string_view option, std::string_view value, int low, int high, std::string_view what) {
    int n = 0;
    if (!parseInt(value, n) || n < low || n > high)
        throw UsageFailure{std::string(option) + " takes " + std::string(what) + ", not " + quoteForMessage(value)};
    return n;
}

Real realValue(std::string_view option, std::string_view value, Real low, Real high, std::string_view what) {
    Real x = 0;
    if (!parseReal(value, x) || x < low || x > high)
        throw UsageFailure{std::string(option) + " takes " + std::string(what) + ", not " + quoteForMessage(value)};
    return x;
}

ImageFormat imageFormatValue(std::string_view value) {
    const std::optional<ImageFormat> format = parseImageFormat(value);
    if (!format) throw UsageFailure{"--format takes bmp, png or ppm, not " + quoteForMessage(value)};
    return *format;
}

void setOutputPath(std::string& path, std::string_view value, std::string_view option) {
    if (!path.empty())
        throw UsageFailure{std::string(option) + " given twice (" + quoteForMessage(path) + " and " +
                           quoteForMessage(value) + "): each writes one file; give it once"};
    path = std::string(value);
}

}  // namespace raycast::cli
