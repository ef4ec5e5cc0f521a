#include "raycast/obj_loader.h"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "raycast/error.h"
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

bool isIgnored(std::string_view keyword) {
    return keyword == "vn" || keyword == "vt" || keyword == "g" || keyword == "o" || keyword == "s" ||
           keyword == "usemtl" || keyword == "mtllib";
}

}  // namespace

ObjResult parseObj(std::string_view text, std::string_view fileName) {
    ObjResult result;
    auto& vertices = result.mesh.vertices;
    auto& faces = result.mesh.faces;
    std::vector<int> corners;
    int lineNumber = 0;
    std::size_t lineStart = 0;
    while (lineStart < text.size()) {
        ++lineNumber;
        std::size_t lineEnd = lineStart;
        while (lineEnd < text.size() && text[lineEnd] != '\n' && text[lineEnd] != '\r') ++lineEnd;
        LineReader reader(text.substr(lineStart, lineEnd - lineStart), fileName, lineNumber);
        // "\r\n" is one line end, and so is a lone '\r' or '\n'.
        lineStart = lineEnd + (text.compare(lineEnd, 2, "\r\n") == 0 ? 2 : 1);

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
            for (std::size_t k = 1; k + 1 < corners.size(); ++k) {
                const std::array<int, 3> face{corners[0], corners[k], corners[k + 1]};
                const Vec3 n = cross(vertices[face[1]] - vertices[face[0]], vertices[face[2]] - vertices[face[0]]);
                if (n == Vec3{}) {
                    ++result.degenerateFaces;
                    continue;
                }
                faces.push_back(face);
            }
        } else {
            reader.fail("unknown OBJ statement '" + std::string(keyword) + "'");
        }
    }
    if (faces.empty())
        throw InputError(FileLoc{fileName, lineNumber > 0 ? lineNumber : 1, 1},
                         result.degenerateFaces > 0 ? "mesh has only degenerate (zero-area) faces"
                                                    : "mesh has no faces");
    return result;
}

std::string readFile(const std::string& path) {
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec)) throw IoError("cannot read '" + path + "': it is a folder");
    std::ifstream in(path, std::ios::binary | std::ios::ate);
    if (!in) throw IoError("cannot read '" + path + "': " + std::strerror(errno));
    const std::streamoff size = in.tellg();
    if (size < 0) throw IoError("cannot read '" + path + "': not a regular file");
    std::string content(static_cast<std::size_t>(size), '\0');
    in.seekg(0);
    if (!in.read(content.data(), size)) throw IoError("cannot read '" + path + "'");
    return content;
}

ObjResult loadObj(const std::string& path) { return parseObj(readFile(path), path); }

}  // namespace raycast
