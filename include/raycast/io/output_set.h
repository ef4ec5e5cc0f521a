#pragma once
#include <sys/types.h>

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "raycast/io/byte_sink.h"
#include "raycast/io/image_format.h"
#include "raycast/io/signal_cleanup.h"

namespace raycast {

// The files one run writes (README, "Where the outputs go"), checked before
// any work and committed together, so that no run, failed or successful,
// overwrites one of its inputs, replaces a special file or leaves a partial
// or stray file:
//  - a regular file (or a new name) is written to a temporary file beside
//    it, through symlinks to the file they name, and renamed over it at
//    commit, keeping its permissions;
//  - `-` is standard output, and an existing FIFO or character device is
//    written into in place, as a stream, at commit (never replaced);
//  - sockets, block devices, folders and terminals are refused.
// UsageError for a misuse (an output that is an input or another output),
// IoError for what the file system refuses; nothing is written by either.
class OutputSet {
public:
    OutputSet();
    OutputSet(const OutputSet&) = delete;
    OutputSet& operator=(const OutputSet&) = delete;
    // Removes every temporary file that was not committed.
    ~OutputSet();

    // What an output's name must be: an image's (its extension, if any, names
    // an image format: checked before a FIFO of that name is opened, which
    // waits for a reader), or any (a tile file).
    enum class Name { kImage, kAny };
    // Adds an output; `role` names it in messages ("OUT", "--depth"). Returns its index.
    std::size_t add(const std::string& path, const std::string& role, Name name = Name::kImage);
    // Refuses (UsageError) when an output is the file at `path`, an input of
    // the run that `what` describes ("the scene file").
    void refuseInput(const std::string& path, const std::string& what) const;

    // Output k is written into as a stream ("-", a FIFO, a device).
    bool isStream(std::size_t k) const;
    // Output k's image format: outputFormat of its name, with `given`
    // (--format). Written through a symlink, the file it lands in must have a
    // name of that format too (a PNG under frame.bmp opens nowhere).
    ImageFormat imageFormatOf(std::size_t k, std::optional<ImageFormat> given) const;

    // The complete content of output k, which `write` hands the sink it is
    // given a piece at a time: written to its temporary file as it comes, or
    // kept for a stream until commit. `size`, where known, is how many bytes
    // it will be: a file that replaces another gets its blocks first (see
    // output_set.cpp); a wrong size changes no byte.
    void stage(std::size_t k, const std::function<void(const ByteSink&)>& write,
               std::optional<std::size_t> size = std::nullopt);
    // The same, all of it at once.
    void stage(std::size_t k, std::string_view bytes);
    // Streams first, then the renames over existing files, then the new
    // names: the writes most likely to fail come before anything is replaced.
    void commit();

    struct Output;  // one output's state (output_set.cpp)

private:
    void refuseSameAs(const Output& added) const;
    std::vector<std::unique_ptr<Output>> outputs_;
};

}  // namespace raycast
