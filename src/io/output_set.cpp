#include "raycast/io/output_set.h"

#include <fcntl.h>
#include <linux/fs.h>
#include <signal.h>
#include <sys/ioctl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstring>
#include <filesystem>
#include <random>

#include "raycast/core/error.h"

namespace raycast {

namespace fs = std::filesystem;

struct OutputSet::Output {
    std::string path;  // as given
    std::string role;
    bool stream = false;
    int fd = -1;             // a stream's descriptor (1 for `-`)
    std::string target;      // a file's path, symlinks followed
    std::string normalized;  // its absolute, normalized path, to compare
    bool exists = false;     // the file, or the stream, is there: dev and ino are its identity
    dev_t dev = 0;
    ino_t ino = 0;
    mode_t mode = 0;
    std::string temporary;
    std::unique_ptr<WatchedTemporary> watch;
    std::string pending;  // a stream's bytes, until commit
    bool committed = false;
};

namespace {

using Output = OutputSet::Output;

std::string inQuotes(const std::string& path) { return "'" + path + "'"; }
std::string errnoText(int code) { return std::strerror(code); }

std::string describe(const std::string& role, const std::string& path) {
    return path == "-" ? role + " (standard output)" : role + " " + inQuotes(path);
}

fs::path folderOf(const fs::path& path) {
    const fs::path parent = path.parent_path();
    return parent.empty() ? fs::path(".") : parent;
}

// Where writing `path` lands: symlinks followed to the file they name (which
// may not exist yet), at most as deep as the kernel's own limit.
std::string followLinks(const std::string& path) {
    fs::path current(path);
    for (int hop = 0; hop < 40; ++hop) {
        struct stat st {};
        if (::lstat(current.c_str(), &st) != 0 || !S_ISLNK(st.st_mode)) return current.string();
        std::error_code ec;
        const fs::path link = fs::read_symlink(current, ec);
        if (ec) throw IoError("cannot read the symlink " + inQuotes(current.string()) + ": " + ec.message());
        current = link.is_absolute() ? link : folderOf(current) / link;
    }
    throw IoError("too many levels of symlinks in " + inQuotes(path));
}

std::string normalizedPath(const std::string& path) {
    std::error_code ec;
    const fs::path absolute = fs::absolute(path, ec);
    const fs::path normal = fs::weakly_canonical(absolute, ec);
    return ec ? absolute.lexically_normal().string() : normal.string();
}

// Opens an existing FIFO or character device to write into, never waiting:
// a FIFO nobody reads is an error, not a hang.
int openStream(const std::string& role, const std::string& path, bool fifo) {
    const int fd = ::open(path.c_str(), O_WRONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
    if (fd < 0) {
        const int code = errno;
        if (fifo && code == ENXIO)
            throw IoError(describe(role, path) + " is a FIFO that no process reads: start the reader first");
        throw IoError("cannot open " + describe(role, path) + ": " + errnoText(code));
    }
    if (::isatty(fd)) {
        ::close(fd);
        throw UsageError(describe(role, path) + " is a terminal: write the image to a file");
    }
    ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK);
    return fd;
}

// An immutable or append-only file (chattr +i, +a) cannot be replaced: said
// before the render rather than after it.
void refuseUnreplaceable(const std::string& role, const Output& out) {
    const int fd = ::open(out.target.c_str(), O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
    if (fd < 0) return;
    int flags = 0;
    const bool known = ::ioctl(fd, FS_IOC_GETFLAGS, &flags) == 0;
    ::close(fd);
    if (known && (flags & (FS_IMMUTABLE_FL | FS_APPEND_FL)))
        throw IoError("cannot replace " + describe(role, out.path) +
                      ": it is immutable or append-only (lsattr shows it; chattr -i -a clears it)");
}

// A file to be created or replaced: its folder must take a new file now.
void checkFolder(const Output& out) {
    const fs::path target(out.target);
    const fs::path folder = folderOf(target);
    std::error_code ec;
    if (!fs::is_directory(folder, ec))
        throw UsageError("output folder " + inQuotes(folder.string()) + " of " + describe(out.role, out.path) +
                         " does not exist");
    const long nameMax = ::pathconf(folder.c_str(), _PC_NAME_MAX);
    const std::size_t name = target.filename().string().size();
    if (nameMax > 0 && name > static_cast<std::size_t>(nameMax))
        throw IoError("cannot create " + describe(out.role, out.path) + ": file name too long (" +
                      std::to_string(name) + " bytes, at most " + std::to_string(nameMax) + ")");
    if (::access(folder.c_str(), W_OK | X_OK) != 0)
        throw IoError("cannot create " + describe(out.role, out.path) + " in " + inQuotes(folder.string()) + ": " +
                      errnoText(errno));
}

// A path through a file ("scene.txt/out.bmp"): a usage mistake, as a
// missing folder is; names the file that stands in the way.
[[noreturn]] void refuseFileAsFolder(const Output& out) {
    fs::path folder = folderOf(fs::path(out.path));
    std::error_code ec;
    while (folder.has_relative_path() && !fs::exists(folder, ec)) folder = folder.parent_path();
    throw UsageError("output folder " + inQuotes(folder.string()) + " of " + describe(out.role, out.path) +
                     " is a file, not a folder");
}

void inspectStdout(Output& out) {
    struct stat st {};
    if (::fstat(STDOUT_FILENO, &st) != 0) throw IoError("standard output is closed: cannot write " + out.role);
    if (::isatty(STDOUT_FILENO))
        throw UsageError(out.role + " is '-', standard output, which is a terminal: redirect it (> out.bmp) or pipe it");
    out.stream = true;
    out.fd = STDOUT_FILENO;
    out.exists = true;
    out.dev = st.st_dev;
    out.ino = st.st_ino;
}

void inspectPath(Output& out, OutputSet::Name name) {
    struct stat st {};
    if (::stat(out.path.c_str(), &st) != 0) {
        if (errno == ENOTDIR) refuseFileAsFolder(out);
        if (errno != ENOENT) throw IoError("cannot inspect " + describe(out.role, out.path) + ": " + errnoText(errno));
        // A new file, or one that a dangling symlink names.
        out.target = followLinks(out.path);
        out.normalized = normalizedPath(out.target);
        checkFolder(out);
        return;
    }
    out.exists = true;
    out.dev = st.st_dev;
    out.ino = st.st_ino;
    out.mode = st.st_mode;
    if (S_ISDIR(st.st_mode)) throw UsageError(describe(out.role, out.path) + " is a folder");
    if (S_ISSOCK(st.st_mode))
        throw UsageError(describe(out.role, out.path) + " is a socket: raycast writes files, FIFOs and devices");
    if (S_ISBLK(st.st_mode))
        throw UsageError(describe(out.role, out.path) + " is a block device: refusing to write an image over it");
    if (S_ISFIFO(st.st_mode) || S_ISCHR(st.st_mode)) {
        if (name == OutputSet::Name::kImage) refuseForeignExtension(out.path);
        out.stream = true;
        out.fd = openStream(out.role, out.path, S_ISFIFO(st.st_mode));
        return;
    }
    // Through symlinks (and /dev/stdout's kind) to the file itself.
    std::error_code ec;
    out.target = fs::canonical(out.path, ec).string();
    if (ec) throw IoError("cannot resolve " + describe(out.role, out.path) + ": " + ec.message());
    out.normalized = out.target;
    checkFolder(out);
    refuseUnreplaceable(out.role, out);
}

// A name for the temporary file beside `target`, unique among concurrent
// runs; a short one when the long form would exceed the folder's limit.
std::string temporaryName(const fs::path& target, unsigned random) {
    const std::string name = target.filename().string();
    std::string candidate = "." + name + ".tmp-" + std::to_string(random);
    const long nameMax = ::pathconf(folderOf(target).c_str(), _PC_NAME_MAX);
    if (nameMax > 0 && candidate.size() > static_cast<std::size_t>(nameMax))
        candidate = ".raycast.tmp-" + std::to_string(random);
    return (folderOf(target) / candidate).string();
}

void writeAll(int fd, std::string_view bytes, const std::string& what) {
    while (!bytes.empty()) {
        const ssize_t n = ::write(fd, bytes.data(), bytes.size());
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) throw IoError("cannot write " + what + ": " + errnoText(n < 0 ? errno : EIO));
        bytes.remove_prefix(static_cast<std::size_t>(n));
    }
}

// Creates the temporary file with every signal held back, so that it is
// watched from the instant it exists.
int createTemporary(Output& out) {
    std::random_device entropy;
    sigset_t all, before;
    sigfillset(&all);
    for (int attempt = 0; attempt < 100; ++attempt) {
        out.temporary = temporaryName(out.target, entropy());
        ::pthread_sigmask(SIG_BLOCK, &all, &before);
        out.watch = std::make_unique<WatchedTemporary>(out.temporary);
        const int fd = ::open(out.temporary.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
        const int code = errno;
        if (fd < 0) out.watch.reset();
        ::pthread_sigmask(SIG_SETMASK, &before, nullptr);
        if (fd >= 0) return fd;
        if (code != EEXIST)
            throw IoError("cannot create a temporary file for " + describe(out.role, out.path) + ": " +
                          errnoText(code));
    }
    throw IoError("cannot find a free temporary name beside " + inQuotes(out.target));
}

void removeTemporary(Output& out) {
    if (!out.watch) return;
    ::unlink(out.temporary.c_str());
    out.watch.reset();
}

}  // namespace

OutputSet::OutputSet() = default;

OutputSet::~OutputSet() {
    for (const auto& out : outputs_) {
        if (!out->committed) removeTemporary(*out);
        if (out->stream && out->fd > STDERR_FILENO) ::close(out->fd);
    }
}

std::size_t OutputSet::add(const std::string& path, const std::string& role, Name name) {
    auto out = std::make_unique<Output>();
    out->path = path;
    out->role = role;
    if (path.empty()) throw UsageError(role + " is an empty file name");
    if (path == "-") {
        inspectStdout(*out);
    } else {
        inspectPath(*out, name);
    }
    refuseSameAs(*out);
    outputs_.push_back(std::move(out));
    return outputs_.size() - 1;
}

void OutputSet::refuseSameAs(const Output& added) const {
    for (const auto& other : outputs_) {
        const bool sameFile = added.exists && other->exists && added.dev == other->dev && added.ino == other->ino;
        const bool sameName = !added.stream && !other->stream && added.normalized == other->normalized;
        if (sameFile || sameName)
            throw UsageError(describe(added.role, added.path) + " and " + describe(other->role, other->path) +
                             " are the same file: give each output its own name");
    }
}

void OutputSet::refuseInput(const std::string& path, const std::string& what) const {
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0) return;  // unreadable: its reader says why
    for (const auto& out : outputs_)
        if (out->exists && out->dev == st.st_dev && out->ino == st.st_ino)
            throw UsageError(describe(out->role, out->path) + " is " + what + " " + inQuotes(path) +
                             ": refusing to overwrite an input (name another output)");
}

bool OutputSet::isStream(std::size_t k) const { return outputs_.at(k)->stream; }

ImageFormat OutputSet::imageFormatOf(std::size_t k, std::optional<ImageFormat> given) const {
    const Output& out = *outputs_.at(k);
    const ImageFormat format = outputFormat(out.path, given, out.stream);
    if (!out.stream && imageFormatFromPath(out.target) != format)
        throw UsageError(describe(out.role, out.path) + " is a link to " + inQuotes(out.target) +
                         ", whose name says another format: name the link like its target");
    return format;
}

void OutputSet::stage(std::size_t k, std::string_view bytes) {
    stage(k, [bytes](const ByteSink& sink) { sink(bytes); });
}

namespace {

// Blocks for the `size` bytes about to be written to `fd`, its size left as
// it is (so a wrong size changes no byte). ext4 writes out a file's delayed
// blocks before renaming it over another (its auto_da_alloc, against empty
// files after a crash), which makes the rename wait for the disk; a file
// whose blocks are reserved has none delayed (docs/PERFORMANCE.md). A file
// system that cannot reserve them writes as before.
void reserveBlocks(int fd, std::size_t size) {
#ifdef FALLOC_FL_KEEP_SIZE
    (void)::fallocate(fd, FALLOC_FL_KEEP_SIZE, 0, static_cast<off_t>(size));
#else
    (void)fd, (void)size;
#endif
}

}  // namespace

void OutputSet::stage(std::size_t k, const std::function<void(const ByteSink&)>& write,
                      std::optional<std::size_t> size) {
    Output& out = *outputs_.at(k);
    if (out.stream) {
        out.pending.clear();
        write([&out](std::string_view piece) { out.pending.append(piece); });
        return;
    }
    const int fd = createTemporary(out);
    try {
        // A replaced file keeps its permissions.
        if (out.exists && ::fchmod(fd, out.mode & 07777) != 0)
            throw IoError("cannot set the permissions of " + inQuotes(out.temporary) + ": " + errnoText(errno));
        if (out.exists && size) reserveBlocks(fd, *size);
        const std::string what = inQuotes(out.temporary) + " (for " + describe(out.role, out.path) + ")";
        write([fd, &what](std::string_view piece) { writeAll(fd, piece, what); });
    } catch (...) {
        ::close(fd);
        removeTemporary(out);
        throw;
    }
    if (::close(fd) != 0) {
        const int code = errno;
        removeTemporary(out);
        throw IoError("cannot write " + inQuotes(out.temporary) + ": " + errnoText(code));
    }
}

void OutputSet::commit() {
    for (const auto& out : outputs_)
        if (out->stream) {
            writeAll(out->fd, out->pending, describe(out->role, out->path));
            out->pending = {};
            out->committed = true;
        }
    std::vector<Output*> renames;
    for (const bool replacing : {true, false})
        for (const auto& out : outputs_)
            if (!out->stream && out->exists == replacing) renames.push_back(out.get());
    std::string done;
    for (Output* out : renames) {
        if (::rename(out->temporary.c_str(), out->target.c_str()) != 0) {
            const int code = errno;
            throw IoError("cannot replace " + describe(out->role, out->path) + ": " + errnoText(code) +
                          (done.empty() ? " (no file was replaced)" : " (already replaced:" + done + ")"));
        }
        out->watch.reset();
        out->committed = true;
        done += " " + inQuotes(out->path);
    }
}

}  // namespace raycast
