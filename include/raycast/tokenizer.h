#pragma once
#include <array>
#include <string>
#include <string_view>

#include "raycast/error.h"
#include "raycast/parse_number.h"
#include "raycast/vec3.h"

namespace raycast {

struct Token {
    std::string_view text;  // empty at the end of the input
    FileLoc loc;
};

// Splits a scene text into white-space separated words; `{` and `}` are words
// of their own even when glued to others, and `#` comments run to the line end.
// The typed readers throw InputError at the offending token.
class Tokenizer {
public:
    // Longer words are refused: no keyword, number or path needs more.
    static constexpr std::size_t kMaxTokenLength = 4096;

    Tokenizer(std::string source, std::string fileName);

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
    Token scan();

    std::string source_;
    std::string fileName_;
    std::size_t pos_ = 0;
    int line_ = 1;
    int column_ = 1;
    Token current_;
};

}  // namespace raycast
