#include "raycast/io/obj_loader.h"

#include <cstdint>
#include <cstring>
#include <limits>
#include <new>

#include "raycast/core/error.h"
#include "raycast/core/memory.h"
#include "raycast/core/page_warmer.h"
#include "raycast/io/parse_number.h"

namespace raycast {

namespace {

bool isBlank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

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
    if (!parseInt(word.substr(0, slash), index)) reader.fail("malformed face vertex '" + std::string(word) + "'");
    if (slash != std::string_view::npos) {
        const std::string_view rest = word.substr(slash + 1);
        const std::size_t second = rest.find('/');
        const std::string_view texture = rest.substr(0, second);
        int ignored = 0;
        const bool textureOk = texture.empty() ? second != std::string_view::npos : parseInt(texture, ignored);
        const bool normalOk = second == std::string_view::npos || parseInt(rest.substr(second + 1), ignored);
        if (!textureOk || !normalOk) reader.fail("malformed face vertex '" + std::string(word) + "'");
    }
    // OBJ numbers vertices from 1; negative numbers count back from the last one read.
    const long long resolved = index > 0 ? index - 1LL : static_cast<long long>(vertexCount) + index;
    if (index == 0 || resolved < 0 || resolved >= vertexCount)
        reader.fail("face vertex index " + std::to_string(index) + " out of range (" + std::to_string(vertexCount) +
                    " vertices defined so far)");
    return static_cast<int>(resolved);
}

// Fan-triangulates a polygon of vertex indices, dropping zero-area triangles.
void addPolygon(const std::vector<int>& corners, ObjResult& result) {
    const auto& v = result.mesh.vertices;
    for (std::size_t k = 1; k + 1 < corners.size(); ++k) {
        const std::array<int, 3> face{corners[0], corners[k], corners[k + 1]};
        if (cross(v[face[1]] - v[face[0]], v[face[2]] - v[face[0]]) == Vec3{}) {
            ++result.degenerateFaces;
            continue;
        }
        result.mesh.faces.push_back(face);
    }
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
bool fastVertex(const char* p, const char* end, LargeVector<Vec3>& vertices) {
    Real xyz[3];
    for (Real& c : xyz) {
        skipBlanks(p, end);
        if (!fastReal(p, end, c)) return false;
    }
    skipBlanks(p, end);
    if (p != end) return false;
    vertices.push_back({xyz[0], xyz[1], xyz[2]});
    return true;
}

// `f I J K ...` with plain positive indices in range.
bool fastFace(const char* p, const char* end, std::vector<int>& corners, ObjResult& result) {
    const auto vertexCount = static_cast<long long>(result.mesh.vertices.size());
    corners.clear();
    for (skipBlanks(p, end); p < end; skipBlanks(p, end)) {
        long long index = 0;
        int digits = 0;
        for (; p < end && isDigit(*p) && digits < 10; ++p, ++digits) index = index * 10 + (*p - '0');
        if (digits == 0 || (p < end && !isBlank(*p)) || index < 1 || index > vertexCount) return false;
        corners.push_back(static_cast<int>(index - 1));
    }
    if (corners.size() < 3) return false;
    addPolygon(corners, result);
    return true;
}

bool isSkipped(std::string_view keyword) {
    for (const std::string_view k : {"vt", "vn", "vp", "o", "g", "s", "usemtl", "mtllib", "l", "p"})
        if (keyword == k) return true;
    return false;
}

void countSkipped(std::string_view keyword, ObjResult& result) {
    for (auto& [kind, count] : result.skipped)
        if (kind == keyword) {
            ++count;
            return;
        }
    result.skipped.emplace_back(std::string(keyword), 1);
}

// Longer lines are refused unread: a text OBJ's lines are short (a polygon of
// 10,000 corners fits many times), and so a file without line ends - a binary
// file, a run of NUL bytes - costs no more than this much memory.
constexpr std::size_t kMaxLineLength = std::size_t{1} << 20;

// The statements of one OBJ text, a line at a time, into an ObjResult.
class ObjParser {
public:
    // `sizeHint`: the text's size, for reserving room once the first vertex
    // and face come (not before: a file with none must not cost memory).
    // With `faceLines`, also the line each face came from (raycast explain).
    // With `warmer`, the vertices' and faces' pages are faulted in ahead of
    // the parse, on another core.
    ObjParser(std::string_view fileName, std::uint64_t sizeHint, std::vector<int>* faceLines = nullptr,
              PageWarmer* warmer = nullptr)
        : fileName_(fileName), sizeHint_(sizeHint), faceLines_(faceLines), warmer_(warmer) {}

    void parseLine(std::string_view line, int lineNumber) {
        parseStatement(line, lineNumber);
        if (faceLines_) faceLines_->resize(result_.mesh.faces.size(), lineNumber);
        if (warmer_) tellWarmer();
    }
    ObjResult finish(int lineCount);

private:
    void parseStatement(std::string_view line, int lineNumber);
    void parseGeneral(std::string_view line, int lineNumber);
    // Every so many vertices or faces, how far the array being filled is.
    void tellWarmer();

    std::string_view fileName_;
    std::uint64_t sizeHint_;
    std::vector<int>* faceLines_;
    PageWarmer* warmer_;
    std::size_t toldVertices_ = 0, toldFaces_ = 0;  // the sizes last told
    ObjResult result_;
    std::vector<int> corners_;
};

void ObjParser::tellWarmer() {
    // A report a MiB or so: cheap beside the parse, close enough for kAhead.
    constexpr std::size_t kEvery = 65536;
    const auto& vertices = result_.mesh.vertices;
    const auto& faces = result_.mesh.faces;
    if (faces.size() >= toldFaces_ + kEvery || (faces.size() > 0 && toldFaces_ == 0)) {
        toldFaces_ = faces.size();
        warmer_->follow(faces.data(), faces.size() * sizeof(faces[0]), faces.capacity() * sizeof(faces[0]));
    } else if (vertices.size() >= toldVertices_ + kEvery || (vertices.size() > 0 && toldVertices_ == 0)) {
        toldVertices_ = vertices.size();
        warmer_->follow(vertices.data(), vertices.size() * sizeof(Vec3), vertices.capacity() * sizeof(Vec3));
    }
}

void ObjParser::parseStatement(std::string_view line, int lineNumber) {
    auto& vertices = result_.mesh.vertices;
    auto& faces = result_.mesh.faces;
    // Room for the usual line lengths (a vertex line of 24 bytes or more, a
    // face of 12 or more) at once: reallocating and copying a large mesh costs
    // more than parsing it, and capacity never touched costs no memory.
    if (line.size() > 2 && isBlank(line[1])) {
        const char* body = line.data() + 2;
        const char* bodyEnd = line.data() + line.size();
        if (line[0] == 'v') {
            if (vertices.empty()) vertices.reserve(static_cast<std::size_t>(sizeHint_ / 24));
            if (fastVertex(body, bodyEnd, vertices)) return;
        } else if (line[0] == 'f') {
            if (faces.empty()) faces.reserve(static_cast<std::size_t>(sizeHint_ / 12));
            if (fastFace(body, bodyEnd, corners_, result_)) return;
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
    } else if (keyword == "f") {
        corners_.clear();
        for (std::string_view word = reader.word(); !word.empty(); word = reader.word())
            corners_.push_back(parseCorner(word, static_cast<int>(vertices.size()), reader));
        if (corners_.size() < 3) reader.failAt(keywordColumn, "a face needs at least 3 vertices");
        addPolygon(corners_, result_);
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

    // Hands every whole line of `text` to parser.parseLine and returns how
    // many bytes were used: the rest is an unfinished line, to be given again
    // with more bytes after it. At the end of the input every line is whole.
    std::size_t feed(std::string_view text, bool atEnd, ObjParser& parser);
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

std::size_t LineSplitter::feed(std::string_view text, bool atEnd, ObjParser& parser) {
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
        parser.parseLine(text.substr(lineStart, lineEnd - lineStart), ++lineCount_);
        if (lineEnd == text.size()) return lineEnd;
        if (text[lineEnd] == '\r' && lineEnd + 1 == text.size()) afterCarriageReturn_ = true;
        lineStart = lineEnd + (text.compare(lineEnd, 2, "\r\n") == 0 ? 2 : 1);
    }
    return lineStart;
}

}  // namespace

ObjResult parseObj(std::string_view text, std::string_view fileName, std::vector<int>* faceLines) {
    ObjParser parser(fileName, text.size(), faceLines);
    LineSplitter lines(fileName);
    lines.feed(text, true, parser);
    return parser.finish(lines.lineCount());
}

// A piece at a time, never the whole file: memory for the mesh and for one
// piece plus the line it cuts, whatever the file holds.
ObjResult loadObj(const std::string& path, int threads) {
    FileReader file(path);
    try {
        // Below this size the mesh's pages cost less than starting a thread.
        constexpr std::uint64_t kWarmFrom = std::uint64_t{16} << 20;
        PageWarmer warmer(threads > 1 && file.size() >= kWarmFrom);
        ObjParser parser(path, file.size(), nullptr, &warmer);
        LineSplitter lines(path);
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
