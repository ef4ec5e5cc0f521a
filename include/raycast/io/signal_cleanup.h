#pragma once
#include <string>

namespace raycast {

// Temporary files that a terminating signal removes before the process dies
// of it, so that no run, however it ends short of SIGKILL, leaves one behind.

// Once, at the start of main: every signal whose default action ends the
// process (HUP, INT, QUIT, TERM, XCPU, the faults, the real-time signals...)
// first removes the watched files, then takes its previous action. Signals
// the caller ignores (nohup) stay ignored. SIGPIPE and SIGXFSZ are ignored
// instead, so that a write to a closed pipe or past the file size limit
// fails with EPIPE or EFBIG and is reported like any other failed write.
void installSignalCleanup();

// While watched, `path` is removed if a terminating signal arrives. A fixed
// number of files at once (a run writes at most a few); IoError beyond.
class WatchedTemporary {
public:
    explicit WatchedTemporary(const std::string& path);
    ~WatchedTemporary();
    WatchedTemporary(const WatchedTemporary&) = delete;
    WatchedTemporary& operator=(const WatchedTemporary&) = delete;
    // The file is gone or renamed: nothing to remove any more.
    void release();

private:
    int slot_;
};

}  // namespace raycast
