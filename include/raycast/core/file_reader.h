#pragma once
#include <cstddef>
#include <cstdint>
#include <string>

namespace raycast {

// A regular file open for reading, piece by piece. Anything else is refused
// before a byte is read, with IoError "cannot read 'PATH': not a regular file
// (a FIFO)": a FIFO would block the run until some writer came, /dev/zero or
// /dev/urandom would never end, a folder has no bytes. The check is made on
// the path (so that a socket, which cannot be opened, is named as such) and
// again on what was opened, which is opened non-blocking so that a FIFO put
// in the path's place in between cannot block either.
class FileReader {
public:
    // Files are read in pieces of this size: enough to make the system calls
    // cheap, small beside any mesh worth reading.
    static constexpr std::size_t kChunkSize = std::size_t{1} << 20;

    explicit FileReader(const std::string& path);
    FileReader(FileReader&& other) noexcept;
    FileReader& operator=(FileReader&& other) noexcept;
    FileReader(const FileReader&) = delete;
    FileReader& operator=(const FileReader&) = delete;
    ~FileReader();

    // Fills `buffer` with up to `capacity` bytes, fewer only at the end of the
    // file; returns how many (0: the end). IoError naming the path on failure.
    std::size_t read(char* buffer, std::size_t capacity);
    // The size when opened: a hint for reserving memory, not a bound.
    std::uint64_t size() const { return size_; }
    // kChunkSize, or less for a smaller file: one byte more than it holds, so
    // that the first read, short, already tells the end. (Every fresh page of
    // a buffer costs a fault: a small scene must not pay for a MiB.)
    std::size_t chunkSize() const { return size_ < kChunkSize ? static_cast<std::size_t>(size_) + 1 : kChunkSize; }
    const std::string& path() const { return path_; }

private:
    std::string path_;
    int fd_ = -1;
    std::uint64_t size_ = 0;
};

// The whole content of a regular file (images and tiles, which are decoded
// whole); IoError naming `path` when it cannot be read or is not a regular file.
// (Text: std::string, or LargeString for large ones.)
template <typename Text = std::string>
Text readFile(const std::string& path);

}  // namespace raycast
