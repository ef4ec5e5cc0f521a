#include "raycast/io/tokenizer.h"

#include <limits>

namespace raycast {

namespace {

bool isSpace(int c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v'; }
bool isBrace(int c) { return c == '{' || c == '}'; }

std::string inQuotes(std::string_view text) {
    if (text.empty()) return "end of file";
    return quoteForMessage(text);
}

constexpr std::string_view kByteOrderMark = "\xEF\xBB\xBF";

}  // namespace

Tokenizer::Tokenizer(std::string source, std::string fileName)
    : buffer_(std::move(source)), fileName_(std::move(fileName)) {
    skipByteOrderMark();
    current_ = scan();
}

Tokenizer::Tokenizer(FileReader file) : file_(std::move(file)), fileName_(file_->path()) {
    refill();
    skipByteOrderMark();
    current_ = scan();
}

bool Tokenizer::refill() {
    if (!file_) return false;
    const std::size_t chunk = file_->chunkSize();
    buffer_.resize(chunk);
    buffer_.resize(file_->read(buffer_.data(), chunk));
    pos_ = 0;
    if (buffer_.size() < chunk) file_.reset();  // a short read is the end
    return !buffer_.empty();
}

// The mark is invisible in an editor; the columns count from after it. (The
// first chunk holds the whole mark: only the file's last read is short.)
void Tokenizer::skipByteOrderMark() {
    if (std::string_view(buffer_).substr(0, kByteOrderMark.size()) == kByteOrderMark) pos_ = kByteOrderMark.size();
}

void Tokenizer::advance(int byte) {
    if (line_ == std::numeric_limits<int>::max() || column_ == std::numeric_limits<int>::max())
        throw InputError(FileLoc{fileName_, line_, column_}, "more lines or columns than positions can count");
    if (byte == '\n' || byte == '\r') {
        if (byte == '\r' || !afterCarriageReturn_) ++line_;
        column_ = 1;
    } else {
        ++column_;
    }
    afterCarriageReturn_ = byte == '\r';
    ++pos_;
}

Token Tokenizer::scan() {
    for (int c = peekByte(); c != kEnd; c = peekByte()) {
        if (isSpace(c)) {
            advance(c);
        } else if (c == '#') {
            for (; c != kEnd && c != '\n' && c != '\r'; c = peekByte()) advance(c);
        } else {
            break;
        }
    }
    Token token{{}, FileLoc{fileName_, line_, column_}};
    int c = peekByte();
    if (c != kEnd && isBrace(c)) {
        token.text.push_back(static_cast<char>(c));
        advance(c);
        return token;
    }
    for (; c != kEnd && !isSpace(c) && !isBrace(c) && c != '#'; c = peekByte()) {
        if (token.text.size() == kMaxTokenLength)
            throw InputError(token.loc, "word of more than " + std::to_string(kMaxTokenLength) + " characters");
        token.text.push_back(static_cast<char>(c));
        advance(c);
    }
    return token;
}

Token Tokenizer::next() {
    Token token = std::move(current_);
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
        if (digits && (text[0] != '+' || text.size() > 1)) {
            // Digits only, so no quotes; a long run is counted, not shown.
            const std::string shown = text.size() <= kQuotedLength ? std::string(text)
                                                                   : "of " + std::to_string(text.size()) + " digits";
            throw InputError(current_.loc, std::string(what) + " " + shown + " is too large (at most " +
                                               std::to_string(std::numeric_limits<int>::max()) + ")");
        }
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
