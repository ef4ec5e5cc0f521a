// The command line: which command runs, and how its failures are reported.
// Everything else lives in the commands and the library.
#include <iostream>
#include <new>
#include <string_view>

#include "commands.h"
#include "raycast/core/error.h"
#include "raycast/io/signal_cleanup.h"
#include "raycast/core/suggest.h"

using namespace raycast;
using namespace raycast::cli;

namespace {

std::string_view stageNow = "starting";

const Command& commandFor(const Args& args) {
    if (!args.empty() && args[0] == "merge") return mergeCommand();
    if (!args.empty() && args[0] == "diff") return diffCommand();
    if (!args.empty() && args[0] == "explain") return explainCommand();
    return renderCommand();
}

bool asks(const Args& args, std::string_view a, std::string_view b = {}) {
    for (const std::string_view word : args) {
        if (word == "--") return false;
        if (word == a || (!b.empty() && word == b)) return true;
    }
    return false;
}

// A first word that is no file and looks like a misspelt command.
void refuseMisspeltCommand(const Args& args) {
    if (args.empty() || args[0].find_first_of("./") != std::string_view::npos || args[0][0] == '-') return;
    const std::string hint = didYouMean(args[0], {"merge", "diff", "explain"});
    if (!hint.empty() && args.size() != 2) throw UsageFailure{"unknown command " + quoteForMessage(args[0]) + hint};
}

void refuseLegacyFlags(const Args& args) {
    const std::string equivalent = legacyEquivalent(args);
    if (!equivalent.empty())
        throw UsageFailure{"raycast does not take the 6.837 ray caster's -input/-output/-size/-depth/-normals flags; "
                           "the same render is:\n    " + equivalent};
}

// What follows an error: "usage: " and the command's usage line; for the
// render, also the other commands' lines.
std::string usageText(const Command& command) {
    std::string text = "usage: " + usageLine(command);
    if (!command.name.empty()) return text;
    for (const Command* other : {&mergeCommand(), &diffCommand(), &explainCommand()}) {
        text += "       " + usageLine(*other);
    }
    return text + "       raycast --help | --version\n";
}

int run(const Args& args) {
    if (asks(args, "--version")) {
        std::cout << "raycast " << RAYCAST_VERSION << '\n';
        return 0;
    }
    const Command& command = commandFor(args);
    if (asks(args, "--help", "-h")) {
        std::cout << usageText(command) << '\n' << optionsHelp(command);
        return 0;
    }
    const Args rest(args.begin() + (command.name.empty() ? 0 : 1), args.end());
    if (&command == &mergeCommand()) return runMerge(rest);
    if (&command == &diffCommand()) return runDiff(rest);
    if (&command == &explainCommand()) return runExplain(rest);
    refuseLegacyFlags(args);
    refuseMisspeltCommand(args);
    return runRender(rest);
}

}  // namespace

namespace raycast::cli {

void setStage(std::string_view stage) { stageNow = stage; }
std::string_view currentStage() { return stageNow; }
}  // namespace raycast::cli

int main(int argc, char** argv) {
    installSignalCleanup();
    const Args args(argv + 1, argv + argc);
    const auto usage = [&] { std::cerr << usageText(commandFor(args)); };
    try {
        return run(args);
    } catch (const UsageFailure& e) {
        std::cerr << "raycast: error: " << e.message << '\n';
        usage();
        return static_cast<int>(ExitCode::Usage);
    } catch (const SceneUnreadable& e) {
        std::cerr << "raycast: " << e.message << '\n';
        usage();
        return static_cast<int>(ExitCode::Io);
    } catch (const CommandFailure& e) {
        std::cerr << e.message << '\n';
        return e.exitCode;
    } catch (const InputError& e) {
        std::cerr << e.what() << '\n';
        return static_cast<int>(e.code());
    } catch (const Error& e) {
        std::cerr << "raycast: " << e.what() << '\n';
        if (e.code() == ExitCode::Usage) usage();
        return static_cast<int>(e.code());
    } catch (const std::bad_alloc&) {
        std::cerr << "raycast: error: out of memory while " << currentStage() << '\n';
        return static_cast<int>(ExitCode::Io);
    }
}
