#include "raycast/obj_loader.h"

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "raycast/error.h"
#include "raycast/memory.h"
#include "raycast/parse_number.h"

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

bool isIgnored(std::string_view keyword) {
    return keyword == "vn" || keyword == "vt" || keyword == "g" || keyword == "o" || keyword == "s" ||
           keyword == "usemtl" || keyword == "mtllib";
}

}  // namespace

ObjResult parseObj(std::string_view text, std::string_view fileName, std::vector<int>* faceLines) {
    ObjResult result;
    auto& vertices = result.mesh.vertices;
    auto& faces = result.mesh.faces;
    // Room for the usual line lengths (a vertex line of 24 bytes or more, a
    // face of 12 or more) at once: reallocating and copying a large mesh costs
    // more than parsing it, and capacity never touched costs no memory.
    vertices.reserve(text.size() / 24);
    faces.reserve(text.size() / 12);
    std::vector<int> corners;
    int lineNumber = 0;
    std::size_t lineStart = 0;
    // Without any '\r' a line ends at the next '\n', which memchr finds fast.
    const bool hasCarriageReturns = text.find('\r') != std::string_view::npos;
    while (lineStart < text.size()) {
        ++lineNumber;
        std::size_t lineEnd = lineStart;
        if (!hasCarriageReturns) {
            const void* newline = std::memchr(text.data() + lineStart, '\n', text.size() - lineStart);
            lineEnd = newline ? static_cast<std::size_t>(static_cast<const char*>(newline) - text.data()) : text.size();
        } else {
            while (lineEnd < text.size() && text[lineEnd] != '\n' && text[lineEnd] != '\r') ++lineEnd;
        }
        const std::string_view line = text.substr(lineStart, lineEnd - lineStart);
        if (faceLines) faceLines->resize(faces.size(), lineNumber - 1);
        // "\r\n" is one line end, and so is a lone '\r' or '\n'.
        lineStart = lineEnd + (text.compare(lineEnd, 2, "\r\n") == 0 ? 2 : 1);

        if (line.size() > 2 && isBlank(line[1])) {
            const char* body = line.data() + 2;
            const char* bodyEnd = line.data() + line.size();
            if (line[0] == 'v' && fastVertex(body, bodyEnd, vertices)) continue;
            if (line[0] == 'f' && fastFace(body, bodyEnd, corners, result)) continue;
        }
        LineReader reader(line, fileName, lineNumber);

        const std::string_view keyword = reader.word();
        const int keywordColumn = reader.column();
        if (keyword.empty() || isIgnored(keyword)) continue;
        if (keyword == "v") {
            Real xyz[3];
            for (Real& c : xyz) {
                const std::string_view word = reader.word();
                if (word.empty()) reader.failAt(keywordColumn, "a vertex needs 3 coordinates");
                if (!parseReal(word, c))
                    reader.fail("expected a finite vertex coordinate, found '" + std::string(word) + "'");
            }
            // An optional w (or trailing vertex colour) does not move the point.
            for (std::string_view extra = reader.word(); !extra.empty(); extra = reader.word()) {
                Real ignored = 0;
                if (!parseReal(extra, ignored)) reader.fail("unexpected '" + std::string(extra) + "' after vertex");
            }
            vertices.push_back({xyz[0], xyz[1], xyz[2]});
        } else if (keyword == "f") {
            corners.clear();
            for (std::string_view word = reader.word(); !word.empty(); word = reader.word())
                corners.push_back(parseCorner(word, static_cast<int>(vertices.size()), reader));
            if (corners.size() < 3) reader.failAt(keywordColumn, "a face needs at least 3 vertices");
            addPolygon(corners, result);
        } else {
            reader.fail("unknown OBJ statement '" + std::string(keyword) + "'");
        }
    }
    if (faceLines) faceLines->resize(faces.size(), lineNumber);
    if (faces.empty())
        throw InputError(FileLoc{fileName, lineNumber > 0 ? lineNumber : 1, 1},
                         result.degenerateFaces > 0 ? "mesh has only degenerate (zero-area) faces"
                                                    : "mesh has no faces");
    return result;
}

template <typename Text>
Text readFile(const std::string& path) {
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec)) throw IoError("cannot read '" + path + "': it is a folder");
    std::ifstream in(path, std::ios::binary | std::ios::ate);
    if (!in) throw IoError("cannot read '" + path + "': " + std::strerror(errno));
    const std::streamoff size = in.tellg();
    if (size < 0) throw IoError("cannot read '" + path + "': not a regular file");
    Text content;
    content.resize(static_cast<std::size_t>(size));
    in.seekg(0);
    if (!in.read(content.data(), size)) throw IoError("cannot read '" + path + "'");
    return content;
}

template std::string readFile<std::string>(const std::string&);
template LargeString readFile<LargeString>(const std::string&);

ObjResult loadObj(const std::string& path) { return parseObj(readFile<LargeString>(path), path); }

}  // namespace raycast
