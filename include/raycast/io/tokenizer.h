#pragma once
#include <array>
#include <optional>
#include <string>
#include <string_view>

#include "raycast/core/error.h"
#include "raycast/core/file_reader.h"
#include "raycast/io/parse_number.h"
#include "raycast/core/vec3.h"

namespace raycast {

struct Token {
    std::string text;  // empty at the end of the input
    FileLoc loc;
};

// Splits a scene text into white-space separated words; `{` and `}` are words
// of their own even when glued to others, and `#` comments run to the line end.
// LF, CR and CRLF each end a line; a UTF-8 byte-order mark at the start is
// skipped. The typed readers throw InputError at the offending token.
class Tokenizer {
public:
    // Longer words are refused: no keyword, number or path needs more.
    static constexpr std::size_t kMaxTokenLength = 4096;

    // A text in memory.
    Tokenizer(std::string source, std::string fileName);
    // A file, read a FileReader::kChunkSize piece at a time (never whole), so
    // that a hostile word is refused after at most kMaxTokenLength + 1 bytes of it.
    explicit Tokenizer(FileReader file);

    const Token& peek() const { return current_; }
    Token next();
    bool atEnd() const { return current_.text.empty(); }

    void expect(std::string_view word);
    Token readWord(std::string_view what);
    Real readReal(std::string_view what);
    // A count or an index: a non-negative integer that fits in an int.
    int readCount(std::string_view what);
    Vec3 readVec3(std::string_view what);

    std::string_view fileName() const { return fileName_; }

private:
    static constexpr int kEnd = -1;
    // The byte at the read position (refilling the buffer when it is used up), or kEnd.
    int peekByte() {
        if (pos_ == buffer_.size() && !refill()) return kEnd;
        return static_cast<unsigned char>(buffer_[pos_]);
    }
    bool refill();
    void skipByteOrderMark();
    // Past the byte at the read position, counting lines and columns.
    void advance(int byte);
    Token scan();

    std::optional<FileReader> file_;
    std::string buffer_;
    std::string fileName_;
    std::size_t pos_ = 0;
    int line_ = 1;
    int column_ = 1;
    bool afterCarriageReturn_ = false;  // a '\n' right after it ends no second line
    Token current_;
};

}  // namespace raycast
