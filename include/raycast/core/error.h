#pragma once
#include <stdexcept>
#include <string>
#include <string_view>

namespace raycast {

// The process exit status for each way a run can end; README documents them.
enum class ExitCode : int {
    Success = 0,
    Mismatch = 1,  // `raycast diff`: the images differ beyond the tolerance
    Usage = 2,     // bad command line
    Input = 3,     // malformed or impossible scene or mesh
    Io = 4,        // a file could not be read or written
};

// A position in a text file, kept for every token so that later checks can
// still point at what they reject (after pbrt-v4's FileLoc).
struct FileLoc {
    std::string_view file;  // outlives the parse: it views the tokenizer's copy
    int line = 1;
    int column = 1;

    std::string str() const;
};

// Every failure is one of these; only main() catches, prints and exits.
class Error : public std::runtime_error {
public:
    Error(ExitCode code, const std::string& message) : std::runtime_error(message), code_(code) {}
    ExitCode code() const { return code_; }

private:
    ExitCode code_;
};

// "FILE:LINE:COL: error: MESSAGE"
// With ExitCode::Io where the input at `loc` names a file that cannot be
// read (a mesh missing or a folder): exit 4, as for the scene file itself.
class InputError : public Error {
public:
    InputError(const FileLoc& loc, const std::string& message, ExitCode code = ExitCode::Input)
        : Error(code, loc.str() + ": error: " + message) {}
};

class IoError : public Error {
public:
    explicit IoError(const std::string& reason) : Error(ExitCode::Io, "error: " + reason), reason_(reason) {}
    // The message without its "error: " prefix, for wrapping into another one.
    const std::string& reason() const { return reason_; }

private:
    std::string reason_;
};

class UsageError : public Error {
public:
    explicit UsageError(const std::string& message) : Error(ExitCode::Usage, "error: " + message) {}
};

// Memory ran out while doing `what` ("parsing 'mesh.obj'"): exit 4 like an
// I/O failure, but not an IoError, which callers turn into other messages
// (an unreadable scene gets the usage, an unreadable mesh a scene position).
class OutOfMemoryError : public Error {
public:
    explicit OutOfMemoryError(const std::string& what) : Error(ExitCode::Io, "error: out of memory while " + what) {}
};

// An input word as messages show it: in quotes, control bytes as \xNN, and
// cut after kQuotedLength characters with "...' (N characters)", so that a
// hostile word can make no message long or unprintable.
inline constexpr std::size_t kQuotedLength = 80;
std::string quoteForMessage(std::string_view word);

}  // namespace raycast
