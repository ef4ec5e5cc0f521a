#pragma once
#include <cstddef>
#include <string>

namespace raycast {

// A regular file opened for reading, never waited on: a FIFO, device, socket
// or folder is refused (IoError "... is not a regular file") before a byte is
// read, as is a file that cannot be opened (with the system's reason).
class InputFile {
public:
    explicit InputFile(const std::string& path);
    ~InputFile();
    InputFile(const InputFile&) = delete;
    InputFile& operator=(const InputFile&) = delete;

    std::size_t size() const { return size_; }
    // Reads up to `count` bytes at `offset`; returns how many (fewer only at
    // the end of the file). IoError on a read error.
    std::size_t readAt(std::size_t offset, void* into, std::size_t count) const;
    const std::string& path() const { return path_; }

private:
    std::string path_;
    int fd_ = -1;
    std::size_t size_ = 0;
};

}  // namespace raycast
