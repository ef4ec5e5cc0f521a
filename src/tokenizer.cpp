#include "raycast/tokenizer.h"

#include <limits>


namespace raycast {

namespace {

bool isSpace(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v'; }
bool isBrace(char c) { return c == '{' || c == '}'; }

std::string inQuotes(std::string_view text) {
    if (text.empty()) return "end of file";
    return "'" + std::string(text) + "'";
}

}  // namespace

Tokenizer::Tokenizer(std::string source, std::string fileName)
    : source_(std::move(source)), fileName_(std::move(fileName)) {
    current_ = scan();
}

Token Tokenizer::scan() {
    auto advance = [&] {
        if (source_[pos_] == '\n') {
            ++line_;
            column_ = 1;
        } else {
            ++column_;
        }
        ++pos_;
    };
    while (pos_ < source_.size()) {
        const char c = source_[pos_];
        if (isSpace(c)) {
            advance();
        } else if (c == '#') {
            while (pos_ < source_.size() && source_[pos_] != '\n') advance();
        } else {
            break;
        }
    }
    Token token{{}, FileLoc{fileName_, line_, column_}};
    const std::size_t start = pos_;
    if (pos_ < source_.size()) {
        if (isBrace(source_[pos_])) {
            advance();
        } else {
            while (pos_ < source_.size() && !isSpace(source_[pos_]) && !isBrace(source_[pos_]) &&
                   source_[pos_] != '#')
                advance();
        }
    }
    token.text = std::string_view(source_).substr(start, pos_ - start);
    if (token.text.size() > kMaxTokenLength)
        throw InputError(token.loc, "word of " + std::to_string(token.text.size()) + " characters (at most " +
                                        std::to_string(kMaxTokenLength) + ")");
    return token;
}

Token Tokenizer::next() {
    Token token = current_;
    current_ = scan();
    return token;
}

void Tokenizer::expect(std::string_view word) {
    if (current_.text != word)
        throw InputError(current_.loc, "expected '" + std::string(word) + "', found " + inQuotes(current_.text));
    next();
}

Token Tokenizer::readWord(std::string_view what) {
    if (atEnd() || isBrace(current_.text[0]))
        throw InputError(current_.loc, "expected " + std::string(what) + ", found " + inQuotes(current_.text));
    return next();
}

Real Tokenizer::readReal(std::string_view what) {
    Real value = 0;
    if (!parseReal(current_.text, value))
        throw InputError(current_.loc,
                         "expected a finite number for " + std::string(what) + ", found " + inQuotes(current_.text));
    next();
    return value;
}

int Tokenizer::readCount(std::string_view what) {
    const std::string_view text = current_.text;
    int value = 0;
    if (!parseInt(text, value) || value < 0) {
        const bool digits = !text.empty() && text.find_first_not_of("+0123456789") == std::string_view::npos;
        if (digits && (text[0] != '+' || text.size() > 1))
            throw InputError(current_.loc, std::string(what) + " " + std::string(text) + " is too large (at most " +
                                               std::to_string(std::numeric_limits<int>::max()) + ")");
        throw InputError(current_.loc, "expected a non-negative integer for " + std::string(what) + ", found " +
                                           inQuotes(text));
    }
    next();
    return value;
}

Vec3 Tokenizer::readVec3(std::string_view what) {
    const Real x = readReal(what);
    const Real y = readReal(what);
    const Real z = readReal(what);
    return {x, y, z};
}

}  // namespace raycast
