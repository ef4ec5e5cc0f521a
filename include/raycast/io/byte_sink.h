#pragma once
// Where an encoder's bytes go, a piece at a time and in order: an output's
// temporary file as it is written (OutputSet::stage), or one string.
#include <algorithm>
#include <cstddef>
#include <functional>
#include <string_view>
#include <vector>

#include "raycast/core/memory.h"

namespace raycast {

using ByteSink = std::function<void(std::string_view)>;

// Gathers bytes into pieces for a sink, so that a file of any size is
// written through this much memory and not through a copy of all of it (at
// 1920x1080 a BMP is 6 MB of fresh pages, which cost more to touch than to
// fill). Every piece but the last is a whole number of kPieceSize bytes, so
// that each write to a file starts and ends on a page boundary: a write
// that ends inside a page leaves the next one to fill it again, and the
// kernel's page cache takes whole, large pieces fastest.
class PieceWriter {
public:
    static constexpr std::size_t kPieceSize = std::size_t{64} << 10;

    explicit PieceWriter(const ByteSink& sink) : sink_(sink) { buffer_.reserve(2 * kPieceSize); }
    PieceWriter(const PieceWriter&) = delete;
    PieceWriter& operator=(const PieceWriter&) = delete;

    // Room for `n` bytes in a row, zeroed (the buffer holds less than
    // kPieceSize bytes besides it).
    char* room(std::size_t n) {
        if (buffer_.size() >= kPieceSize) handOverWholePieces();
        const std::size_t at = buffer_.size();
        buffer_.resize(at + n);
        return buffer_.data() + at;
    }
    void append(std::string_view bytes) { std::copy(bytes.begin(), bytes.end(), room(bytes.size())); }
    // Hands what is gathered to the sink; call it once the bytes are all in.
    void flush() {
        if (!buffer_.empty()) sink_(std::string_view(buffer_.data(), buffer_.size()));
        buffer_.clear();
    }

private:
    // The gathered bytes up to the last multiple of kPieceSize go to the
    // sink; the rest (less than a piece) moves to the front.
    void handOverWholePieces() {
        const std::size_t whole = buffer_.size() / kPieceSize * kPieceSize;
        sink_(std::string_view(buffer_.data(), whole));
        buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(whole));
    }

    const ByteSink& sink_;
    std::vector<char> buffer_;
};

// All that `write` hands its sink, in one string.
template <typename Write>
LargeString collectBytes(Write&& write) {
    LargeString out;
    write(ByteSink([&out](std::string_view bytes) { out.append(bytes.data(), bytes.size()); }));
    return out;
}

}  // namespace raycast
