#include "raycast/output_file.h"

#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

#include "raycast/error.h"

namespace raycast {

namespace fs = std::filesystem;

namespace {

// The temporary file being written, for the signal handler to remove: kept in
// a fixed buffer, as a handler may only call async-signal-safe functions.
char pendingTemporary[4096];
volatile std::sig_atomic_t pending = 0;

extern "C" void removePendingAndReraise(int signal) {
    if (pending) ::unlink(pendingTemporary);
    std::signal(signal, SIG_DFL);
    std::raise(signal);
}

// While alive, SIGINT, SIGTERM and SIGHUP remove `temporary` before the
// process dies of them. Signals the caller ignores (nohup) stay ignored.
class SignalCleanup {
public:
    explicit SignalCleanup(const std::string& temporary) {
        if (temporary.size() >= sizeof pendingTemporary) return;
        std::memcpy(pendingTemporary, temporary.c_str(), temporary.size() + 1);
        pending = 1;
        for (int k = 0; k < kCount; ++k) {
            previous_[k] = std::signal(kSignals[k], removePendingAndReraise);
            if (previous_[k] == SIG_IGN) std::signal(kSignals[k], SIG_IGN);
        }
        installed_ = true;
    }
    ~SignalCleanup() {
        if (!installed_) return;
        for (int k = 0; k < kCount; ++k) std::signal(kSignals[k], previous_[k] == SIG_ERR ? SIG_DFL : previous_[k]);
        pending = 0;
    }
    SignalCleanup(const SignalCleanup&) = delete;
    SignalCleanup& operator=(const SignalCleanup&) = delete;

private:
    static constexpr int kCount = 3;
    static constexpr int kSignals[kCount] = {SIGINT, SIGTERM, SIGHUP};
    void (*previous_[kCount])(int) = {};
    bool installed_ = false;
};

fs::path folderOf(const std::string& path) {
    const fs::path parent = fs::path(path).parent_path();
    return parent.empty() ? fs::path(".") : parent;
}

}  // namespace

void checkOutputPath(const std::string& path) {
    std::error_code ec;
    if (path.empty()) throw UsageError("empty output file name");
    if (!fs::is_directory(folderOf(path), ec))
        throw UsageError("output folder '" + folderOf(path).string() + "' does not exist");
    if (fs::is_directory(path, ec)) throw UsageError("output '" + path + "' is a folder");
}

void writeFileAtomically(const std::string& path, std::string_view bytes) {
    // A random suffix keeps concurrent renders into one folder apart.
    std::random_device entropy;
    const fs::path target(path);
    std::string name = ".";
    name.append(target.filename().string()).append(".tmp-").append(std::to_string(entropy()));
    const fs::path temporary = folderOf(path) / name;
    std::error_code ec;
    const SignalCleanup cleanup(temporary.string());
    {
        std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
        if (!out) throw IoError("cannot create '" + temporary.string() + "': " + std::strerror(errno));
        out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
        out.close();
        if (!out) {
            fs::remove(temporary, ec);
            throw IoError("cannot write '" + temporary.string() + "'");
        }
    }
    fs::rename(temporary, target, ec);
    if (ec) {
        fs::remove(temporary, ec);
        throw IoError("cannot replace '" + path + "': " + ec.message());
    }
}

}  // namespace raycast
