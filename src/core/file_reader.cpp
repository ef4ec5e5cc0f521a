#include "raycast/core/file_reader.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <utility>

#include "raycast/core/error.h"
#include "raycast/core/memory.h"

namespace raycast {

namespace {

std::string kindOf(mode_t mode) {
    if (S_ISDIR(mode)) return "a folder";
    if (S_ISFIFO(mode)) return "a FIFO";
    if (S_ISCHR(mode)) return "a character device";
    if (S_ISBLK(mode)) return "a block device";
    if (S_ISSOCK(mode)) return "a socket";
    return "not a plain file";
}

[[noreturn]] void refuse(const std::string& path, mode_t mode) {
    throw IoError("cannot read '" + path + "': not a regular file (" + kindOf(mode) + ")");
}

[[noreturn]] void failWithErrno(const std::string& path) {
    throw IoError("cannot read '" + path + "': " + std::strerror(errno));
}

}  // namespace

FileReader::FileReader(const std::string& path) : path_(path) {
    struct stat status {};
    if (::stat(path.c_str(), &status) == 0 && !S_ISREG(status.st_mode)) refuse(path, status.st_mode);
    fd_ = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd_ < 0) failWithErrno(path);
    if (::fstat(fd_, &status) != 0) {
        const int error = errno;
        ::close(fd_);
        errno = error;
        failWithErrno(path);
    }
    if (!S_ISREG(status.st_mode)) {
        ::close(fd_);
        refuse(path, status.st_mode);
    }
    size_ = static_cast<std::uint64_t>(status.st_size);
}

FileReader::FileReader(FileReader&& other) noexcept
    : path_(std::move(other.path_)), fd_(std::exchange(other.fd_, -1)), size_(other.size_) {}

FileReader& FileReader::operator=(FileReader&& other) noexcept {
    if (this != &other) {
        if (fd_ >= 0) ::close(fd_);
        path_ = std::move(other.path_);
        fd_ = std::exchange(other.fd_, -1);
        size_ = other.size_;
    }
    return *this;
}

FileReader::~FileReader() {
    if (fd_ >= 0) ::close(fd_);
}

std::size_t FileReader::read(char* buffer, std::size_t capacity) {
    std::size_t filled = 0;
    while (filled < capacity) {
        const ssize_t got = ::read(fd_, buffer + filled, capacity - filled);
        if (got == 0) break;
        if (got < 0) {
            if (errno == EINTR) continue;
            failWithErrno(path_);
        }
        filled += static_cast<std::size_t>(got);
    }
    return filled;
}

template <typename Text>
Text readFile(const std::string& path) {
    FileReader file(path);
    Text content;
    content.resize(static_cast<std::size_t>(file.size()));
    content.resize(file.read(content.data(), content.size()));
    return content;
}

template std::string readFile<std::string>(const std::string&);
template LargeString readFile<LargeString>(const std::string&);

}  // namespace raycast
