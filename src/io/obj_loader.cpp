#include "raycast/io/obj_loader.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <exception>
#include <limits>
#include <new>
#include <optional>
#include <span>
#include <stdexcept>
#include <system_error>
#include <thread>

#include "raycast/core/error.h"
#include "raycast/core/lanes.h"
#include "raycast/core/memory.h"
#include "raycast/core/robust.h"
#include "raycast/io/parse_number.h"

namespace raycast {

namespace {

// The blanks between words, for a byte (true as nonzero) or a register of
// bytes (lanes all ones): one set for the parser and for counting a part.
template <typename Byte>
auto blanksIn(Byte c) {
    return (c == ' ') | (c == '\t') | (c == '\r') | (c == '\f') | (c == '\v');
}
bool isBlank(char c) { return blanksIn(c) != 0; }

// One line of the file, cut into blank-separated words, each with its column.
class LineReader {
public:
    LineReader(std::string_view line, std::string_view file, int lineNumber)
        : line_(line), file_(file), lineNumber_(lineNumber) {}

    // Empty at the end of the line; a comment ends the line.
    std::string_view word() {
        while (pos_ < line_.size() && isBlank(line_[pos_])) ++pos_;
        start_ = pos_;
        if (pos_ < line_.size() && line_[pos_] == '#') return {};
        while (pos_ < line_.size() && !isBlank(line_[pos_])) ++pos_;
        return line_.substr(start_, pos_ - start_);
    }

    // At the word read last.
    [[noreturn]] void fail(const std::string& message) const { failAt(static_cast<int>(start_) + 1, message); }
    [[noreturn]] void failAt(int column, const std::string& message) const {
        throw InputError(FileLoc{file_, lineNumber_, column}, message);
    }
    int column() const { return static_cast<int>(start_) + 1; }

private:
    std::string_view line_;
    std::string_view file_;
    int lineNumber_;
    std::size_t pos_ = 0, start_ = 0;
};

// The vertex number of one face corner `i`, `i/j`, `i/j/k` or `i//k`.
int parseCorner(std::string_view word, int vertexCount, const LineReader& reader) {
    // The common case first: a plain positive index, read digit by digit.
    long long plain = 0;
    std::size_t digits = 0;
    while (digits < word.size() && digits < 10 && word[digits] >= '0' && word[digits] <= '9')
        plain = plain * 10 + (word[digits++] - '0');
    if (digits == word.size() && plain > 0 && plain <= vertexCount) return static_cast<int>(plain - 1);

    const std::size_t slash = word.find('/');
    int index = 0;
    if (!parseInt(word.substr(0, slash), index)) reader.fail("malformed face vertex " + quoteForMessage(word));
    if (slash != std::string_view::npos) {
        const std::string_view rest = word.substr(slash + 1);
        const std::size_t second = rest.find('/');
        const std::string_view texture = rest.substr(0, second);
        int ignored = 0;
        const bool textureOk = texture.empty() ? second != std::string_view::npos : parseInt(texture, ignored);
        const bool normalOk = second == std::string_view::npos || parseInt(rest.substr(second + 1), ignored);
        if (!textureOk || !normalOk) reader.fail("malformed face vertex " + quoteForMessage(word));
    }
    // OBJ numbers vertices from 1; negative numbers count back from the last one read.
    const long long resolved = index > 0 ? index - 1LL : static_cast<long long>(vertexCount) + index;
    if (index == 0 || resolved < 0 || resolved >= vertexCount)
        reader.fail("face vertex index " + std::to_string(index) + " out of range (" + std::to_string(vertexCount) +
                    " vertices defined so far)");
    return static_cast<int>(resolved);
}

bool isDigit(char c) { return c >= '0' && c <= '9'; }

// Decimal numbers of at most 19 significant digits and a power of ten within
// 1e-22..1e22, the spelling of nearly every OBJ coordinate, by Clinger's fast
// path ("How to Read Floating Point Numbers Accurately", 1990): the digits and
// the power are exact doubles, so one multiplication or division rounds
// correctly, as std::from_chars would. Anything else returns false.
bool fastReal(const char*& cursor, const char* end, Real& value) {
    static constexpr double kPowers[] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8,  1e9,  1e10, 1e11,
                                         1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};
    const char* p = cursor;
    const bool negative = p < end && *p == '-';
    if (p < end && (*p == '-' || *p == '+')) ++p;
    std::uint64_t mantissa = 0;
    int digits = 0, exponent = 0;
    for (; p < end && isDigit(*p); ++p, ++digits) mantissa = mantissa * 10 + static_cast<unsigned>(*p - '0');
    if (p < end && *p == '.')
        for (++p; p < end && isDigit(*p); ++p, ++digits, --exponent)
            mantissa = mantissa * 10 + static_cast<unsigned>(*p - '0');
    if (digits == 0 || digits > 19) return false;
    if (p < end && (*p == 'e' || *p == 'E')) {
        ++p;
        const bool negativeExponent = p < end && *p == '-';
        if (p < end && (*p == '-' || *p == '+')) ++p;
        int e = 0, exponentDigits = 0;
        for (; p < end && isDigit(*p) && exponentDigits < 4; ++p, ++exponentDigits) e = e * 10 + (*p - '0');
        if (exponentDigits == 0) return false;
        exponent += negativeExponent ? -e : e;
    }
    if (p < end && !isBlank(*p)) return false;
    if (mantissa > (std::uint64_t{1} << 53) || exponent < -22 || exponent > 22) return false;
    const double magnitude = exponent < 0 ? double(mantissa) / kPowers[-exponent] : double(mantissa) * kPowers[exponent];
    value = static_cast<Real>(negative ? -magnitude : magnitude);
    cursor = p;
    return true;
}

void skipBlanks(const char*& p, const char* end) {
    while (p < end && isBlank(*p)) ++p;
}

// `v X Y Z` with plain numbers and nothing after them; false to let the
// general parser read (or reject) the line.
bool fastVertex(const char* p, const char* end, LargeVector<Vec3>& vertices, Real& largest) {
    Real xyz[3];
    for (Real& c : xyz) {
        skipBlanks(p, end);
        if (!fastReal(p, end, c)) return false;
    }
    skipBlanks(p, end);
    if (p != end) return false;
    vertices.push_back({xyz[0], xyz[1], xyz[2]});
    largest = std::max(largest, maxMagnitudeOf(vertices.back()));
    return true;
}

// `f I J K ...` with plain positive indices up to `vertexCount` into `corners`.
bool fastCorners(const char* p, const char* end, long long vertexCount, std::vector<int>& corners) {
    corners.clear();
    for (skipBlanks(p, end); p < end; skipBlanks(p, end)) {
        long long index = 0;
        int digits = 0;
        for (; p < end && isDigit(*p) && digits < 10; ++p, ++digits) index = index * 10 + (*p - '0');
        if (digits == 0 || (p < end && !isBlank(*p)) || index < 1 || index > vertexCount) return false;
        corners.push_back(static_cast<int>(index - 1));
    }
    return corners.size() >= 3;
}

bool isSkipped(std::string_view keyword) {
    for (const std::string_view k : {"vt", "vn", "vp", "o", "g", "s", "usemtl", "mtllib", "l", "p"})
        if (keyword == k) return true;
    return false;
}

void countSkipped(std::string_view keyword, ObjResult& result, long long times = 1) {
    for (auto& [kind, count] : result.skipped)
        if (kind == keyword) {
            count += times;
            return;
        }
    result.skipped.emplace_back(std::string(keyword), times);
}

// Longer lines are refused unread: a text OBJ's lines are short (a polygon of
// 10,000 corners fits many times), and so a file without line ends - a binary
// file, a run of NUL bytes - costs no more than this much memory.
constexpr std::size_t kMaxLineLength = std::size_t{1} << 20;

// Bytes of text a statement takes: the usual (a vertex line "v x y z" with
// decimals, a triangle "f a b c") and the least there can be ("v 0 0 0" and
// its line end; a face's corner and its blank for each triangle of a fan).
// The usual sizes reserve the mesh's arrays once for a whole file; the least
// bound how much a part of a text can add.
constexpr std::uint64_t kUsualVertexLine = 24, kUsualFaceLine = 12;
constexpr std::size_t kLeastVertexLine = 8, kLeastTriangle = 2;

// The statements of one OBJ text, a line at a time, into an ObjResult. A
// parser may also read a later part of a text while another reads the part
// before (startAfter), and hand its result to that one after (append).
// Aligned to whole pairs of cache lines: two parsers side by side, each
// written on every line by its own thread, ran at half speed.
class alignas(128) ObjParser {
public:
    // `sizeHint`: the text's size, for reserving room once the first vertex
    // and face come (not before: a file with none must not cost memory).
    // With `faceLines`, also the line each face came from (raycast explain).
    ObjParser(std::string_view fileName, std::uint64_t sizeHint, std::vector<int>* faceLines = nullptr)
        : fileName_(fileName), sizeHint_(sizeHint), faceLines_(faceLines) {}

    void parseLine(std::string_view line, int lineNumber) {
        parseStatement(line, lineNumber);
        if (faceLines_) faceLines_->resize(result_.mesh.faces.size(), lineNumber);
    }
    ObjResult finish(int lineCount);

    // Starts over on the part of a text after one that another parser reads
    // meanwhile: the vertices `earlier` (read before either part, left
    // unchanged until append) and `pending` more (the other part's) come
    // before this part's own. Faces that use a pending vertex wait for
    // append to learn whether they are degenerate.
    void startAfter(std::span<const Vec3> earlier, std::size_t pending);
    // Room for every vertex and face `bytes` more of text could hold, so that
    // reading them moves neither array.
    void reserveFor(std::size_t bytes);
    const LargeVector<Vec3>& vertices() const { return result_.mesh.vertices; }
    // Takes in what `later` read of the text right after this parser's.
    void append(const ObjParser& later);

private:
    void parseStatement(std::string_view line, int lineNumber);
    void parseGeneral(std::string_view line, int lineNumber);
    // Fan-triangulates corners_, dropping zero-area triangles.
    void addPolygon();

    long long vertexCount() const { return static_cast<long long>(firstOwn_ + result_.mesh.vertices.size()); }
    bool isPending(int v) const {
        const auto i = static_cast<std::size_t>(v);
        return i >= earlier_.size() && i < firstOwn_;
    }
    const Vec3& vertex(int v) const {
        const auto i = static_cast<std::size_t>(v);
        return i >= firstOwn_ ? result_.mesh.vertices[i - firstOwn_] : earlier_[i];
    }
    bool isDegenerate(const std::array<int, 3>& f) const {
        return spansNoArea(vertex(f[1]) - vertex(f[0]), vertex(f[2]) - vertex(f[0]));
    }

    std::string_view fileName_;
    std::uint64_t sizeHint_;
    std::vector<int>* faceLines_;
    ObjResult result_;
    std::vector<int> corners_;
    // Vertex numbers below earlier_.size() are earlier_'s, those from
    // firstOwn_ on result_'s; the ones between are pending.
    std::span<const Vec3> earlier_;
    std::size_t firstOwn_ = 0;
    std::vector<std::size_t> waiting_;  // faces (positions in result_) with a pending vertex
};

void ObjParser::startAfter(std::span<const Vec3> earlier, std::size_t pending) {
    earlier_ = earlier;
    firstOwn_ = earlier.size() + pending;
    result_.mesh.vertices.clear();
    result_.mesh.faces.clear();
    result_.degenerateFaces = 0;
    result_.largestCoordinate = 0;
    result_.skipped.clear();
    waiting_.clear();
}

// Grows `v` to hold `count`, at least doubling, as push_back would.
template <typename Vector>
void reserveAtLeast(Vector& v, std::size_t count) {
    if (count > v.capacity()) v.reserve(std::max(count, 2 * v.capacity()));
}

void ObjParser::reserveFor(std::size_t bytes) {
    auto& vertices = result_.mesh.vertices;
    auto& faces = result_.mesh.faces;
    reserveAtLeast(vertices, std::max<std::size_t>(sizeHint_ / kUsualVertexLine,
                                                   vertices.size() + bytes / kLeastVertexLine + 1));
    reserveAtLeast(faces, std::max<std::size_t>(sizeHint_ / kUsualFaceLine, faces.size() + bytes / kLeastTriangle + 1));
}

void ObjParser::append(const ObjParser& later) {
    auto& vertices = result_.mesh.vertices;
    auto& faces = result_.mesh.faces;
    if (firstOwn_ != 0 || later.firstOwn_ != vertices.size())
        throw std::logic_error("OBJ parts joined out of order");
    vertices.insert(vertices.end(), later.vertices().begin(), later.vertices().end());
    const auto& laterFaces = later.result_.mesh.faces;
    std::size_t from = 0;
    for (const std::size_t waiting : later.waiting_) {
        faces.insert(faces.end(), laterFaces.begin() + from, laterFaces.begin() + waiting);
        if (isDegenerate(laterFaces[waiting])) {
            ++result_.degenerateFaces;
        } else {
            faces.push_back(laterFaces[waiting]);
        }
        from = waiting + 1;
    }
    faces.insert(faces.end(), laterFaces.begin() + from, laterFaces.end());
    result_.degenerateFaces += later.result_.degenerateFaces;
    result_.largestCoordinate = std::max(result_.largestCoordinate, later.result_.largestCoordinate);
    for (const auto& [kind, count] : later.result_.skipped) countSkipped(kind, result_, count);
}

void ObjParser::addPolygon() {
    auto& faces = result_.mesh.faces;
    for (std::size_t k = 1; k + 1 < corners_.size(); ++k) {
        const std::array<int, 3> face{corners_[0], corners_[k], corners_[k + 1]};
        if (isPending(face[0]) || isPending(face[1]) || isPending(face[2])) {
            waiting_.push_back(faces.size());
        } else if (isDegenerate(face)) {
            ++result_.degenerateFaces;
            continue;
        }
        faces.push_back(face);
    }
}

void ObjParser::parseStatement(std::string_view line, int lineNumber) {
    auto& vertices = result_.mesh.vertices;
    auto& faces = result_.mesh.faces;
    // Room for the usual line lengths at once: reallocating and copying a
    // large mesh costs more than parsing it, and capacity never touched costs
    // no memory.
    if (line.size() > 2 && isBlank(line[1])) {
        const char* body = line.data() + 2;
        const char* bodyEnd = line.data() + line.size();
        if (line[0] == 'v') {
            if (vertices.empty()) vertices.reserve(static_cast<std::size_t>(sizeHint_ / kUsualVertexLine));
            if (fastVertex(body, bodyEnd, vertices, result_.largestCoordinate)) return;
        } else if (line[0] == 'f') {
            if (faces.empty()) faces.reserve(static_cast<std::size_t>(sizeHint_ / kUsualFaceLine));
            if (fastCorners(body, bodyEnd, vertexCount(), corners_)) {
                addPolygon();
                return;
            }
        }
    }
    parseGeneral(line, lineNumber);
}

void ObjParser::parseGeneral(std::string_view line, int lineNumber) {
    auto& vertices = result_.mesh.vertices;
    LineReader reader(line, fileName_, lineNumber);
    const std::string_view keyword = reader.word();
    const int keywordColumn = reader.column();
    if (keyword.empty()) return;
    if (isSkipped(keyword)) {
        countSkipped(keyword, result_);
        return;
    }
    if (keyword == "v") {
        Real xyz[3];
        for (Real& c : xyz) {
            const std::string_view word = reader.word();
            if (word.empty()) reader.failAt(keywordColumn, "a vertex needs 3 coordinates");
            if (!parseReal(word, c)) reader.fail("expected a finite vertex coordinate, found " + quoteForMessage(word));
        }
        // An optional w (or trailing vertex colour) does not move the point.
        for (std::string_view extra = reader.word(); !extra.empty(); extra = reader.word()) {
            Real ignored = 0;
            if (!parseReal(extra, ignored)) reader.fail("unexpected " + quoteForMessage(extra) + " after vertex");
        }
        vertices.push_back({xyz[0], xyz[1], xyz[2]});
        result_.largestCoordinate = std::max(result_.largestCoordinate, maxMagnitudeOf(vertices.back()));
    } else if (keyword == "f") {
        corners_.clear();
        for (std::string_view word = reader.word(); !word.empty(); word = reader.word())
            corners_.push_back(parseCorner(word, static_cast<int>(vertexCount()), reader));
        if (corners_.size() < 3) reader.failAt(keywordColumn, "a face needs at least 3 vertices");
        addPolygon();
    } else {
        reader.fail("unknown OBJ statement " + quoteForMessage(keyword));
    }
}

ObjResult ObjParser::finish(int lineCount) {
    if (result_.mesh.faces.empty())
        throw InputError(FileLoc{fileName_, lineCount > 0 ? lineCount : 1, 1},
                         result_.degenerateFaces > 0 ? "mesh has only degenerate (zero-area) faces"
                                                     : "mesh has no faces");
    return std::move(result_);
}

// Cuts a text that arrives in pieces into lines, each without its end: LF,
// CR and CRLF each end one, also when a CRLF is split between two pieces. A
// UTF-8 byte-order mark at the start is skipped (columns count from after it).
class LineSplitter {
public:
    explicit LineSplitter(std::string_view fileName) : fileName_(fileName) {}

    // Hands every whole line of `text` to sink.parseLine(line, number) and
    // returns how many bytes were used: the rest is an unfinished line, to be
    // given again with more bytes after it. At the end of the input every
    // line is whole. (A copy goes on where the original stopped.)
    template <typename Sink>
    std::size_t feed(std::string_view text, bool atEnd, Sink& sink);
    // Goes past `text`, whole lines, adding to `vertices` the lines whose
    // first word is `v`, as feed() with a VertexCounter would; a register of
    // bytes at a time, for text without carriage returns or a line that
    // starts with a blank, after the start of the input. False, and nothing
    // done, for any other text.
    bool skipCounting(std::string_view text, std::size_t& vertices);
    int lineCount() const { return lineCount_; }

private:
    [[noreturn]] void failTooLong() const {
        throw InputError(FileLoc{fileName_, lineCount_ + 1, 1},
                         "line of more than " + std::to_string(kMaxLineLength) + " characters (not a text OBJ file?)");
    }
    [[noreturn]] void failTooManyLines() const {
        throw InputError(FileLoc{fileName_, lineCount_, 1}, "more lines than positions can count");
    }

    std::string_view fileName_;
    int lineCount_ = 0;
    bool atStart_ = true;
    bool afterCarriageReturn_ = false;  // a '\n' first in the next piece ends no line
};

template <typename Sink>
std::size_t LineSplitter::feed(std::string_view text, bool atEnd, Sink& sink) {
    std::size_t lineStart = 0;
    if (atStart_) {
        if (text.size() < 3 && !atEnd) return 0;  // not yet enough to tell
        atStart_ = false;
        if (text.substr(0, 3) == "\xEF\xBB\xBF") lineStart = 3;
    }
    if (afterCarriageReturn_ && !text.empty()) {
        afterCarriageReturn_ = false;
        if (text[0] == '\n') lineStart = 1;
    }
    // Without any '\r' a line ends at the next '\n', which memchr finds fast.
    const bool hasCarriageReturns = text.find('\r', lineStart) != std::string_view::npos;
    while (lineStart < text.size()) {
        std::size_t lineEnd = lineStart;
        if (!hasCarriageReturns) {
            const void* newline = std::memchr(text.data() + lineStart, '\n', text.size() - lineStart);
            lineEnd = newline ? static_cast<std::size_t>(static_cast<const char*>(newline) - text.data()) : text.size();
        } else {
            while (lineEnd < text.size() && text[lineEnd] != '\n' && text[lineEnd] != '\r') ++lineEnd;
        }
        if (lineEnd - lineStart > kMaxLineLength) failTooLong();
        if (lineEnd == text.size() && !atEnd) break;  // unfinished
        if (lineCount_ == std::numeric_limits<int>::max()) failTooManyLines();
        sink.parseLine(text.substr(lineStart, lineEnd - lineStart), ++lineCount_);
        if (lineEnd == text.size()) return lineEnd;
        if (text[lineEnd] == '\r' && lineEnd + 1 == text.size()) afterCarriageReturn_ = true;
        lineStart = lineEnd + (text.compare(lineEnd, 2, "\r\n") == 0 ? 2 : 1);
    }
    return lineStart;
}

bool LineSplitter::skipCounting(std::string_view text, std::size_t& vertices) {
    if (atStart_ || afterCarriageReturn_ || text.empty() || text.back() != '\n' ||
        text.find('\r') != std::string_view::npos)
        return false;
    using Bytes = Lanes<unsigned char, kVectorBytes>;  // also counts, at most 255 a lane
    const auto ones = [](auto matches) { return Bytes{} - reinterpret_cast<Bytes>(matches); };
    const char* const data = text.data();
    // A word's end: a blank or the line's ('\r' is not in the text).
    const auto isEnd = [](auto c) { return blanksIn(c) | (c == '\n'); };
    std::size_t lines = 0, found = 0;
    bool blankFirst = false;
    // Byte i starts a line where byte i - 1 is a line end (or i is 0).
    const auto one = [&](std::size_t i) {
        lines += data[i] == '\n';
        if (i > 0 && data[i - 1] != '\n') return;
        blankFirst = blankFirst || isBlank(data[i]);
        found += data[i] == 'v' && isEnd(data[i + 1]);
    };
    one(0);
    std::size_t i = 1;
    const auto load = [&](std::size_t at) {
        Bytes b;
        std::memcpy(&b, data + at, sizeof b);
        return b;
    };
    while (i + sizeof(Bytes) + 1 <= text.size()) {
        Bytes newlines{}, starts{}, blanks{};
        for (int round = 0; round < 255 && i + sizeof(Bytes) + 1 <= text.size(); ++round, i += sizeof(Bytes)) {
            const Bytes before = load(i - 1), at = load(i), after = load(i + 1);
            const auto start = before == '\n';
            newlines += ones(at == '\n');
            starts += ones(start & (at == 'v') & isEnd(after));
            blanks |= ones(start & blanksIn(at));
        }
        for (std::size_t l = 0; l < sizeof(Bytes); ++l) {
            lines += newlines[l];
            found += starts[l];
            blankFirst = blankFirst || blanks[l] != 0;
        }
    }
    for (; i + 1 < text.size(); ++i) one(i);
    lines += 1;  // the last byte, the text's final line end (no line starts after it)
    if (blankFirst || lines > static_cast<std::size_t>(std::numeric_limits<int>::max() - lineCount_)) return false;
    lineCount_ += static_cast<int>(lines);
    vertices += found;
    return true;
}

// Counts the lines that ObjParser reads a vertex from: those whose first
// word is `v` (the others add none, or fail).
struct VertexCounter {
    std::size_t vertices = 0;
    void parseLine(std::string_view line, int) {
        std::size_t i = 0;
        while (i < line.size() && isBlank(line[i])) ++i;
        if (i < line.size() && line[i] == 'v' && (i + 1 == line.size() || isBlank(line[i + 1]))) ++vertices;
    }
};

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point start) {
    return std::chrono::duration<double>(Clock::now() - start).count();
}

// What one piece cost each of SplitReader's threads: the calling thread
// parses the first part, then reads the next piece; the second counts the
// first part's lines and vertices, parses the rest, then appends it.
struct PieceTimes {
    std::size_t firstBytes = 0, restBytes = 0;
    double first = 0, read = 0;         // the calling thread's, in seconds
    double count = 0, rest = 0, add = 0;  // the second thread's
};

// Where SplitReader cuts each piece in two: at the first line end past a
// share of it. The share that keeps both threads equally long depends on
// the machine of the moment more than on the text: the two virtual CPUs of
// a busy host run at different speeds from second to second, and fresh
// memory costs whichever thread first writes a huge page of the mesh, every
// few pieces. So each share is the one at which the pieces before would
// have kept both equally long, from running averages of their per-byte
// times. Where the cut falls changes no result.
class CutShare {
public:
    explicit CutShare(bool balanced) : balanced_(balanced) {}
    std::size_t from(std::size_t size) const { return static_cast<std::size_t>(double(size) * share_); }
    void learn(const PieceTimes& t) {
        if (!balanced_ || t.firstBytes == 0 || t.restBytes == 0) return;
        const double bytes = double(t.firstBytes + t.restBytes);
        const Costs now{t.first / double(t.firstBytes), t.count / double(t.firstBytes), t.rest / double(t.restBytes),
                        t.read / bytes, t.add / bytes};
        mean_ = learned_ ? mean_.movedTowards(now) : now;
        learned_ = true;
        // The calling thread takes first * s + read, the second count * s +
        // rest * (1 - s) + add, for a share s of the bytes.
        const double perShare = mean_.first - mean_.count + mean_.rest;
        if (perShare > 0) share_ = std::clamp((mean_.rest + mean_.add - mean_.read) / perShare, kLeast, kMost);
    }

private:
    struct Costs {
        double first, count, rest, read, add;  // seconds a byte (of the part, or of the piece)
        Costs movedTowards(const Costs& c) const {
            const auto m = [](double from, double to) { return from + (to - from) * kWeight; };
            return {m(first, c.first), m(count, c.count), m(rest, c.rest), m(read, c.read), m(add, c.add)};
        }
    };
    // The first share (the second thread also counts the first part's
    // lines), the bounds of any, and the weight of a piece in the averages.
    static constexpr double kFirst = 0.58, kLeast = 0.25, kMost = 0.8, kWeight = 0.25;
    bool balanced_;
    bool learned_ = false;
    Costs mean_{};
    double share_ = kFirst;
};

// Waits until `turn` reaches `target` (it only grows): first by yielding for
// a while (an idle virtual CPU that halts can take milliseconds to wake
// again, longer than a piece's hand-over), then asleep.
void awaitTurn(const std::atomic<std::uint32_t>& turn, std::uint32_t target) {
    const auto until = Clock::now() + std::chrono::milliseconds(2);
    std::uint32_t now = turn.load(std::memory_order_acquire);
    while (now < target && Clock::now() < until) {
        std::this_thread::yield();
        now = turn.load(std::memory_order_acquire);
    }
    for (; now < target; now = turn.load(std::memory_order_acquire)) turn.wait(now, std::memory_order_acquire);
}

// Reads an OBJ file on two threads, a piece (`block` bytes and the line the
// piece before cut) at a time. Each piece is cut at a line end: the calling
// thread parses the first part into `parser`; a second thread counts the
// first part's lines and vertices (to know where its own numbers start) and
// parses the rest into a parser of its own. When both are done, the second
// thread adds its vertices and faces to `parser`'s (touching the memory they
// go to, its first touch, on its own core) while the first reads the next
// piece into the other of two buffers. The first part's error, if any, is
// the one thrown: a single thread reading in order would meet it first.
class SplitReader {
public:
    SplitReader(FileReader& file, std::string_view fileName, std::size_t block, bool balanced)
        : file_(file), block_(block), later_(fileName, block), share_(balanced) {}
    ~SplitReader() {
        if (!worker_.joinable()) return;
        quit_ = true;
        advance(turn_.load(std::memory_order_relaxed) + 1);
    }
    SplitReader(const SplitReader&) = delete;
    SplitReader& operator=(const SplitReader&) = delete;

    // Parses the whole file into `parser`, its lines counted by `lines`.
    void run(LineSplitter& lines, ObjParser& parser);

private:
    // A piece's turns: kPosted (the second part is the worker's), kFirstDone
    // (the first part is parsed: the worker may add its part to the
    // parser's), kJoined (the worker is done with the piece).
    enum Turn : std::uint32_t { kPosted = 1, kFirstDone = 2, kJoined = 3, kTurns = 3 };

    // What the worker is given of a piece, and what it leaves.
    struct Piece {
        std::string_view text;
        std::size_t cut = 0;
        bool atEnd = false;
        ObjParser* parser = nullptr;
        std::span<const Vec3> earlier;  // the parser's vertices before the piece (it moves none of them)
        LineSplitter lines;        // at the start of the piece; at the end of its text, after
        bool firstFailed = false;  // the first part threw: nothing to add
        char* tailEnd = nullptr;   // the worker copies the unfinished last line to end here
        std::size_t tail = 0;
        std::exception_ptr failure;
        PieceTimes times;  // the worker's
    };

    void advance(std::uint32_t to) {
        turn_.store(to, std::memory_order_release);
        turn_.notify_one();
    }
    bool startWorker();
    void work();
    void doPiece(Piece& piece, std::uint32_t base);
    // The bytes after the room left for an unfinished line.
    char* fresh(int buffer) { return buffers_[buffer].data() + kMaxLineLength; }
    std::size_t fill(int buffer, bool& atEnd) {
        const std::size_t got = file_.read(fresh(buffer), block_);
        atEnd = got < block_;
        return got;
    }

    FileReader& file_;
    std::size_t block_;
    // Written before they are read (memory.h's LargeArray): no first pass
    // that zeroes them on one thread.
    LargeArray<char> buffers_[2] = {LargeArray<char>(kMaxLineLength + block_),
                                    LargeArray<char>(kMaxLineLength + block_)};
    ObjParser later_;  // (on lines of its own: ObjParser's alignment)
    CutShare share_;
    std::optional<Piece> piece_;
    bool quit_ = false;
    bool alone_ = false;  // no second thread could be started
    alignas(128) std::atomic<std::uint32_t> turn_{0};  // (apart from what the threads write as they parse)
    std::jthread worker_;  // last: stopped first
};

bool SplitReader::startWorker() {
    if (worker_.joinable() || alone_) return !alone_;
    try {
        worker_ = std::jthread([this] { work(); });
    } catch (const std::system_error&) {
        alone_ = true;  // no second thread to be had (a process limit): one reads it all
    }
    return !alone_;
}

void SplitReader::work() {
    for (std::uint32_t base = 0;; base += kTurns) {
        awaitTurn(turn_, base + kPosted);
        if (quit_) return;
        doPiece(*piece_, base);
        advance(base + kJoined);
    }
}

void SplitReader::doPiece(Piece& piece, std::uint32_t base) {
    try {
        const std::string_view first = piece.text.substr(0, piece.cut), rest = piece.text.substr(piece.cut);
        LineSplitter lines = piece.lines;  // on this thread's stack: the other thread writes beside the original
        VertexCounter counter;
        const Clock::time_point start = Clock::now();
        if (!lines.skipCounting(first, counter.vertices)) lines.feed(first, false, counter);
        piece.times.count = secondsSince(start);
        later_.startAfter(piece.earlier, counter.vertices);
        const std::string_view unfinished = rest.substr(lines.feed(rest, piece.atEnd, later_));
        piece.times.rest = secondsSince(start) - piece.times.count;
        piece.lines = lines;
        piece.tail = unfinished.size();  // at most kMaxLineLength, or feed would have refused it
        std::memcpy(piece.tailEnd - piece.tail, unfinished.data(), piece.tail);
    } catch (...) {
        piece.failure = std::current_exception();
    }
    awaitTurn(turn_, base + kFirstDone);
    if (piece.failure || piece.firstFailed) return;
    try {
        const Clock::time_point start = Clock::now();
        piece.parser->append(later_);
        piece.times.add = secondsSince(start);
    } catch (...) {
        piece.failure = std::current_exception();
    }
}

void SplitReader::run(LineSplitter& lines, ObjParser& parser) {
    bool atEnd = false;
    std::string_view text(fresh(0), fill(0, atEnd));
    for (int current = 0;; current ^= 1) {
        const int next = current ^ 1;
        const std::size_t cut = text.find('\n', share_.from(text.size()));
        std::size_t tail = 0;
        bool nextAtEnd = false;
        std::size_t got = 0;
        // (A first part of fewer than 3 bytes at the file's start would not
        // be read whole: the splitter waits for 3 to tell a byte-order mark.)
        if (cut == std::string_view::npos || cut + 1 < 3 || !startWorker()) {
            const std::size_t used = lines.feed(text, atEnd, parser);
            if (atEnd) return;
            tail = text.size() - used;  // at most kMaxLineLength, or feed would have refused it
            std::memcpy(fresh(next) - tail, text.data() + used, tail);
            got = fill(next, nextAtEnd);
        } else {
            parser.reserveFor(cut + 1);
            const std::uint32_t base = turn_.load(std::memory_order_relaxed);
            const std::span<const Vec3> earlier(parser.vertices().data(), parser.vertices().size());
            piece_.emplace(Piece{text, cut + 1, atEnd, &parser, earlier, lines, false, fresh(next), 0, {}, {}});
            advance(base + kPosted);
            std::exception_ptr failure;
            const Clock::time_point start = Clock::now();
            try {
                lines.feed(text.substr(0, cut + 1), false, parser);  // all of it: it ends with a line end
            } catch (...) {
                failure = std::current_exception();
                piece_->firstFailed = true;
            }
            advance(base + kFirstDone);
            const double first = secondsSince(start);
            std::exception_ptr readFailure;  // thrown after the errors of the text before
            try {
                if (!atEnd && !failure) got = fill(next, nextAtEnd);
            } catch (...) {
                readFailure = std::current_exception();
            }
            const double read = secondsSince(start) - first;
            awaitTurn(turn_, base + kJoined);
            for (const std::exception_ptr& f : {failure, piece_->failure, readFailure})
                if (f) std::rethrow_exception(f);
            PieceTimes& times = piece_->times;
            times.firstBytes = cut + 1, times.restBytes = text.size() - (cut + 1);
            times.first = first, times.read = read;
            share_.learn(times);
            lines = piece_->lines;
            if (atEnd) return;
            tail = piece_->tail;
        }
        text = std::string_view(fresh(next) - tail, tail + got);
        atEnd = nextAtEnd;
    }
}

}  // namespace

ObjResult parseObj(std::string_view text, std::string_view fileName, std::vector<int>* faceLines) {
    ObjParser parser(fileName, text.size(), faceLines);
    LineSplitter lines(fileName);
    lines.feed(text, true, parser);
    return parser.finish(lines.lineCount());
}

// A piece at a time, never the whole file: memory for the mesh and for one
// piece plus the line it cuts (two of each when in two), whatever the file holds.
ObjResult loadObj(const std::string& path, int threads, const ObjSplit& split) {
    FileReader file(path);
    try {
        ObjParser parser(path, file.size());
        LineSplitter lines(path);
        if (threads > 1 && file.size() >= split.from && split.block > 0) {
            // Four pieces at least, so that a piece's share of a smaller file
            // does not keep one thread waiting for the other long.
            const std::size_t piece =
                std::min<std::uint64_t>(split.block, std::max<std::uint64_t>(file.size() / 4, split.block / 4));
            SplitReader(file, path, piece, split.balanced).run(lines, parser);
            return parser.finish(lines.lineCount());
        }
        const std::size_t chunk = file.chunkSize();
        // In huge pages (memory.h) when large: faulting in 4 KiB pages would cost more than the parse.
        // Room for the unfinished line only when there can be one: a small file comes in one read.
        LargeVector<char> buffer(chunk < FileReader::kChunkSize ? chunk : kMaxLineLength + chunk);
        std::size_t kept = 0;  // the unfinished line at the buffer's start
        for (;;) {
            if (buffer.size() < kept + chunk) buffer.resize(kMaxLineLength + chunk);  // a small file that grew
            const std::size_t got = file.read(buffer.data() + kept, chunk);
            const bool atEnd = got < chunk;
            const std::string_view text(buffer.data(), kept + got);
            const std::size_t used = lines.feed(text, atEnd, parser);
            if (atEnd) break;
            kept = text.size() - used;  // at most kMaxLineLength, or feed would have refused it
            std::memmove(buffer.data(), buffer.data() + used, kept);
        }
        return parser.finish(lines.lineCount());
    } catch (const std::bad_alloc&) {
        throw OutOfMemoryError("parsing '" + path + "'");
    }
}

}  // namespace raycast
