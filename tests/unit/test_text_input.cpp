// Reading scene and OBJ text: files read in chunks give exactly what the same
// text in memory gives (words and lines cut by a chunk boundary, a CRLF split
// between two chunks), LF/CR/CRLF line ends, the byte-order mark, input words
// in messages (quoteForMessage), and files that are not regular files.
#include <sys/stat.h>

#include <chrono>
#include <cstdio>
#include <functional>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "raycast/core/error.h"
#include "raycast/core/file_reader.h"
#include "raycast/io/obj_loader.h"
#include "raycast/io/tokenizer.h"
#include "unit_helpers.h"

using namespace raycast;
namespace fs = std::filesystem;

namespace {

constexpr std::size_t kChunk = FileReader::kChunkSize;

// A folder of its own under the system's temporary folder, removed at the end.
class TempDir {
public:
    TempDir() {
        const auto stamp = std::chrono::steady_clock::now().time_since_epoch().count();
        path_ = fs::temp_directory_path() / ("raycast_text_" + std::to_string(stamp));
        fs::create_directories(path_);
    }
    ~TempDir() {
        std::error_code ec;
        fs::remove_all(path_, ec);
    }
    std::string write(const std::string& name, const std::string& bytes) const {
        const fs::path file = path_ / name;
        std::ofstream(file, std::ios::binary) << bytes;
        return file.string();
    }
    const fs::path& path() const { return path_; }

private:
    fs::path path_;
};

std::string what(const std::function<void()>& body) {
    try {
        body();
    } catch (const Error& e) {
        return e.what();
    }
    return "(no error)";
}

std::vector<Token> allTokens(Tokenizer& tokens) {
    std::vector<Token> out;
    while (!tokens.atEnd()) out.push_back(tokens.next());
    return out;
}

bool sameTokens(const std::vector<Token>& a, const std::vector<Token>& b) {
    if (a.size() != b.size()) return false;
    for (std::size_t i = 0; i < a.size(); ++i)
        if (a[i].text != b[i].text || a[i].loc.line != b[i].loc.line || a[i].loc.column != b[i].loc.column)
            return false;
    return true;
}

// `text` with `piece` placed so that it starts at offset `at` (padded with blanks).
std::string placedAt(std::string text, std::size_t at, const std::string& piece) {
    text.resize(at, ' ');
    return text + piece;
}

}  // namespace

TEST(quote_for_message_cuts_and_escapes) {
    CHECK_EQ(quoteForMessage("Sphere"), std::string("'Sphere'"));
    CHECK_EQ(quoteForMessage(""), std::string("''"));
    const std::string quoted80 = std::string("'").append(80, 'a');
    CHECK_EQ(quoteForMessage(std::string(80, 'a')), quoted80 + "'");
    CHECK_EQ(quoteForMessage(std::string(10'000'000, 'a')), quoted80 + "...' (10000000 characters)");
    CHECK_EQ(quoteForMessage(std::string("a\0b\x1f\x7f", 5)), std::string("'a\\x00b\\x1f\\x7f'"));
    // Not cut inside a UTF-8 sequence: 79 letters and a two-byte e-acute, then more.
    const std::string accented = std::string(79, 'a') + "\xC3\xA9" + "bbbb";
    CHECK_EQ(quoteForMessage(accented), std::string("'").append(79, 'a') + "...' (85 characters)");
}

TEST(tokenizer_counts_lf_cr_and_crlf_lines) {
    for (const std::string end : {"\n", "\r", "\r\n"}) {
        Tokenizer tokens("a" + end + "b" + end + end + "  c # x" + end + "d", "t.txt");
        const auto all = allTokens(tokens);
        CHECK_EQ(all.size(), std::size_t(4));
        CHECK_EQ(all[1].loc.line, 2);
        CHECK_EQ(all[2].loc.line, 4);
        CHECK_EQ(all[2].loc.column, 3);
        CHECK_EQ(all[3].loc.line, 5);
        CHECK_EQ(all[3].loc.column, 1);
    }
    // LF then CR is two line ends, not one.
    Tokenizer tokens("a\n\rb", "t.txt");
    tokens.next();
    CHECK_EQ(tokens.peek().loc.line, 3);
}

TEST(tokenizer_skips_a_byte_order_mark) {
    Tokenizer tokens("\xEF\xBB\xBFGroup  {", "t.txt");
    CHECK_EQ(tokens.peek().text, std::string("Group"));
    CHECK_EQ(tokens.peek().loc.column, 1);
    tokens.next();
    CHECK_EQ(tokens.peek().loc.column, 8);
    // Only at the start: elsewhere it is part of a word.
    Tokenizer later("a \xEF\xBB\xBF", "t.txt");
    later.next();
    CHECK_EQ(later.peek().text, std::string("\xEF\xBB\xBF"));
}

TEST(tokenizer_reads_a_file_as_it_reads_the_text) {
    const TempDir dir;
    // A word across the first chunk boundary, a CRLF split by the second, a
    // brace and a comment at the third, and a BOM at the start.
    std::string text = "\xEF\xBB\xBF" "first {\r\n";
    text = placedAt(text, kChunk - 5, "straddling_word}\n");
    text = placedAt(text, 2 * kChunk - 1, "\r\nafter_crlf");
    text = placedAt(text, 3 * kChunk - 1, "{#comment\rlast");
    const std::string path = dir.write("chunks.txt", text);
    Tokenizer inMemory(text, path);
    Tokenizer fromFile{FileReader(path)};
    const auto expected = allTokens(inMemory);
    CHECK(sameTokens(allTokens(fromFile), expected));
    CHECK_EQ(expected.size(), std::size_t(7));
    CHECK_EQ(expected[2].text, std::string("straddling_word"));
    CHECK_EQ(expected[4].loc.line, 4);  // after_crlf: the split CRLF is one line end
    CHECK_EQ(expected[6].text, std::string("last"));
    CHECK_EQ(expected[6].loc.line, 5);
}

TEST(tokenizer_refuses_a_long_word_from_a_file) {
    const TempDir dir;
    const std::string path = dir.write("long.txt", "Group\n  " + std::string(3 * kChunk, 'w'));
    CHECK_EQ(what([&] {
                 Tokenizer tokens{FileReader(path)};
                 tokens.next();
             }),
             path + ":2:3: error: word of more than 4096 characters");
    // Exactly the limit is a word.
    Tokenizer fits(std::string(Tokenizer::kMaxTokenLength, 'w'), "t.txt");
    CHECK_EQ(fits.peek().text.size(), Tokenizer::kMaxTokenLength);
}

TEST(obj_file_read_in_chunks_as_in_memory) {
    const TempDir dir;
    // Vertex and face lines with every line end, CRLFs split by the first and
    // third chunk boundaries, a line cut by the second, then an error after them.
    std::string text = "\xEF\xBB\xBFv 0 0 0\r\nv 1 0 0\rv 0 1 0\n";
    int vertices = 3;
    for (std::size_t boundary = kChunk; boundary <= 3 * kChunk; boundary += kChunk) {
        while (text.size() + 40 < boundary) {
            text += "v " + std::to_string(vertices) + " 1 2\n";
            ++vertices;
            text += "f 1 2 " + std::to_string(vertices) + (vertices % 3 == 0 ? "\r" : "\r\n");
        }
        if (boundary == 2 * kChunk) {  // a vertex line cut by the boundary
            ++vertices;
            text = placedAt(text, boundary - 6, "\nv 1.25 2.5 3.75\nf 1 2 " + std::to_string(vertices) + "\n");
        } else {
            text = placedAt(text, boundary - 1, "\r\nf 1 2 3\n");
        }
    }
    const std::string good = text + "f 1 2 3";
    const std::string goodPath = dir.write("good.obj", good);
    ObjResult fromFile, inMemory;
    CHECK_EQ(what([&] {
                 fromFile = loadObj(goodPath);
                 inMemory = parseObj(good, goodPath);
             }),
             std::string("(no error)"));
    CHECK(fromFile.mesh.vertices == inMemory.mesh.vertices);
    CHECK(fromFile.mesh.faces == inMemory.mesh.faces);
    CHECK_EQ(fromFile.mesh.vertices.size(), std::size_t(vertices));
    CHECK(!fromFile.mesh.faces.empty() && fromFile.mesh.faces.back() == (std::array<int, 3>{0, 1, 2}));

    const std::string bad = text + "f 1 2 x\n";
    const std::string badPath = dir.write("bad.obj", bad);
    const std::string fileError = what([&] { loadObj(badPath); });
    CHECK_EQ(fileError, what([&] { parseObj(bad, badPath); }));
    CHECK(fileError.find("malformed face vertex 'x'") != std::string::npos);
}

// Whether two results hold the same mesh, drop counts, skipped statements and
// largest coordinate.
bool sameResult(const ObjResult& a, const ObjResult& b) {
    return a.mesh.vertices == b.mesh.vertices && a.mesh.faces == b.mesh.faces &&
           a.degenerateFaces == b.degenerateFaces && a.skipped == b.skipped &&
           a.largestCoordinate == b.largestCoordinate;
}

// OBJ texts for reading in two parts: vertices first and faces after (the
// usual layout, where a part's faces use the part before's vertices), both
// interleaved with negative indices, every face form and line end, leading
// blanks, comments, skipped statements, degenerate faces on both sides of
// where vertices end (a face of the other part's vertices is judged when
// both are read), a byte-order mark, and a last line without its end.
std::vector<std::string> textsForTwoParts() {
    std::string grid = "\xEF\xBB\xBF# a grid\nvn 0 0 1\n";
    for (int y = 0; y < 6; ++y)
        for (int x = 0; x < 6; ++x)
            grid += std::string(x == 2 ? "  v " : "v ") + std::to_string(x) + " " + std::to_string(y) +
                    std::string(y == 3 ? " 0.5\r\n" : " 0\n");
    grid += "f 1 1 2\nvt 0 0\nf 1 2 8 7\n\tf 2/1 3/1 9/1\nf 3//1 4//1 10//1\n# half way\ng part\n";
    for (int k = 4; k < 30; ++k)
        grid += "f " + std::to_string(k) + " " + std::to_string(k + 1) + " " + std::to_string(k + 7) +
                std::string(k % 4 ? "\n" : "\r\n");
    grid += "f 5 5 5\nusemtl m\nf 29 30 36 35\nf -1 -2 -8\nvn 1 0 0\ns off\n\nf 1 7 13";
    std::string mixed = "o mixed\n";
    for (int k = 0; k < 40; ++k) {
        mixed += "v " + std::to_string(k % 7) + " " + std::to_string(k / 7) + " " + std::to_string(k % 3) + "\n";
        if (k >= 2) mixed += std::string(k % 5 ? "f -1 -2 -3\n" : "f -1 -1 -2\n");  // every fifth degenerate
        if (k % 9 == 0) mixed += "vt 0.5 0.5\r\n";
    }
    // Without carriage returns or leading blanks (the second thread counts
    // such a first part a register of bytes at a time): every spelling of a
    // line the count must tell a vertex from, faces by negative indices
    // (a miscount moves them), lines longer than a register.
    std::string plain = "# v not a vertex\nvt 1 1\n";
    for (int k = 0; k < 60; ++k) {
        const std::string xyz = std::to_string(k % 5) + " " + std::to_string(k % 11) + " " + std::to_string(k % 3);
        plain += k % 4 == 0 ? "v\t" + xyz + "\n" : k % 4 == 1 ? "v " + xyz + "  # v 1 2 3\n" : "v " + xyz + "\n";
        if (k % 7 == 0) plain += "vn 0 0 1\n\ng v\n" + std::string(70, '#') + " v\n";
        if (k >= 2) plain += k % 6 ? "f -1 -2 -3\n" : "f -3 -2 -1 " + std::to_string(k) + "\n";
    }
    return {grid, mixed, plain};
}

// loadObj on two threads (ObjSplit) cuts pieces of the file in two and
// joins what each part read: for pieces from a few bytes (cuts at every
// line) to the whole file, the result is the one thread's, in memory;
// cut at a fixed share (every cut met in turn) or where the times put it.
TEST(obj_file_read_in_two_parts_gives_what_one_thread_gives) {
    const TempDir dir;
    const std::vector<std::string> texts = textsForTwoParts();
    for (std::size_t t = 0; t < texts.size(); ++t) {
        const std::string path = dir.write("two" + std::to_string(t) + ".obj", texts[t]);
        const ObjResult one = parseObj(texts[t], path);
        CHECK(one.degenerateFaces > 0);
        bool same = true;
        for (const bool balanced : {false, true})
            for (std::size_t block = 1; block <= texts[t].size() + 1; block += block < 64 ? 1 : 37) {
                const ObjResult two = loadObj(path, 2, ObjSplit{0, block, balanced});
                if (!sameResult(two, one)) {
                    std::printf("  text %zu, pieces of %zu bytes%s: not the one thread's result\n", t, block,
                                balanced ? ", balanced" : "");
                    same = false;
                }
            }
        CHECK(same);
    }
}

// An error in either part, or in both, is the one a single thread reading
// in order meets first, at the same line and column.
TEST(obj_file_read_in_two_parts_fails_where_one_thread_fails) {
    const TempDir dir;
    std::string head;
    for (int k = 0; k < 30; ++k) head += "v " + std::to_string(k) + " " + std::to_string(k * k % 7) + " 1\n";
    for (int k = 1; k < 20; ++k)
        head += "f " + std::to_string(k) + " " + std::to_string(k + 1) + " " + std::to_string(k + 2) + "\n";
    const std::vector<std::string> bad = {
        head + "f 1 2 31\n" + head,                    // an index past the vertices so far
        head + "v 1 2 x\n" + head,                    // a coordinate that is no number
        head + "f 1 2 3\nwhat 1\n" + head + "f 0 1 2\n",  // an unknown statement, then a zero index
        head + head + "f -61 1 2\n",                     // a negative index before the first vertex
        // Two errors a few lines apart, for pieces cut between them: the first is told.
        head + "f 1 2\nv 1 1 1\nv 2 2 2\nf 1 2 3\nf 9 9 999\n" + head,
    };
    for (std::size_t b = 0; b < bad.size(); ++b) {
        const std::string path = dir.write("bad" + std::to_string(b) + ".obj", bad[b]);
        const std::string expected = what([&] { parseObj(bad[b], path); });
        CHECK(expected.find(": error: ") != std::string::npos);
        bool same = true;
        for (std::size_t block = 5; block <= bad[b].size() + 1; block += block < 80 ? 3 : 101)
            if (what([&] { loadObj(path, 2, ObjSplit{0, block, false}); }) != expected) {
                std::printf("  file %zu, pieces of %zu bytes: %s\n", b, block,
                            what([&] { loadObj(path, 2, ObjSplit{0, block, false}); }).c_str());
                same = false;
            }
        CHECK(same);
    }
}

// A file large enough to be read on two threads as a render does (loadObj
// with two threads, from 16 MiB, pieces of 3 MiB): the same mesh as one
// thread and as the text in memory, vertices first and faces after, then
// both interleaved.
TEST(obj_large_file_read_on_two_threads_gives_the_same_mesh) {
    const TempDir dir;
    std::string text;
    text.reserve(std::size_t{18} << 20);
    int vertices = 0;
    for (; text.size() < (std::size_t{9} << 20); ++vertices)
        text += "v " + std::to_string(vertices % 1000) + ".25 " + std::to_string(vertices / 1000) + ".5 -1.125\n";
    // Corners a, a + 1 and the one below a + 1 in the grid of 1000 a row.
    for (int f = 0; text.size() < (std::size_t{14} << 20); ++f) {
        const int a = f % (vertices - 1002) + 1;
        text += "f " + std::to_string(a) + " " + std::to_string(a + 1) + " " + std::to_string(a + 1001) + "\n";
    }
    for (int k = 0; text.size() < (std::size_t{17} << 20); ++k) {
        text += "v " + std::to_string(k) + " 7 " + std::to_string(k % 17) + "\n";
        text += "f -1 1 2\n";
    }
    const std::string path = dir.write("large.obj", text);
    const ObjResult one = loadObj(path, 1), two = loadObj(path, 2), inMemory = parseObj(text, path);
    CHECK(sameResult(two, one));
    CHECK(sameResult(two, inMemory));
    CHECK(two.mesh.faces.size() > std::size_t{300000});
}

TEST(obj_lines_are_bounded_and_words_cut) {
    const TempDir dir;
    const std::string head = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
    const std::string longLine = dir.write("long.obj", head + "f 1 2 3 " + std::string(3 * kChunk, '4') + "\n");
    CHECK_EQ(what([&] { loadObj(longLine); }),
             longLine + ":4:1: error: line of more than 1048576 characters (not a text OBJ file?)");
    CHECK_THROWS(parseObj(head + std::string(kChunk + 1, 'x'), "m.obj"), InputError, "m.obj:4:1: error: line of more");
    // A line of exactly the bound is read.
    CHECK_EQ(parseObj(head + "f 1 2 3" + std::string(kChunk - 7, ' ') + "\n", "m.obj").mesh.faces.size(), std::size_t(1));
    CHECK_EQ(what([&] { parseObj(head + std::string(500, 'k') + " 1\n", "m.obj"); }),
             "m.obj:4:1: error: unknown OBJ statement '" + std::string(80, 'k') + "...' (500 characters)");
    CHECK_EQ(what([&] { parseObj(std::string("\0\0\0", 3), "m.obj"); }),
             "m.obj:1:1: error: unknown OBJ statement '\\x00\\x00\\x00'");
    // A face's corner likewise, in both of its messages.
    CHECK_EQ(what([&] { parseObj(head + "f 1 2 3" + std::string(500, 'x') + "\n", "m.obj"); }),
             "m.obj:4:7: error: malformed face vertex '3" + std::string(79, 'x') + "...' (501 characters)");
    CHECK_EQ(what([&] { parseObj(head + "f 1 2 3/\x1b]0;t\x07/" + std::string(1, '\0') + "\n", "m.obj"); }),
             "m.obj:4:7: error: malformed face vertex '3/\\x1b]0;t\\x07/\\x00'");
}

TEST(files_that_are_not_regular_are_refused) {
    const TempDir dir;
    const std::string fifo = (dir.path() / "fifo").string();
    CHECK_EQ(::mkfifo(fifo.c_str(), 0600), 0);
    // Refused at once, not waited on: reading would block until a writer came.
    CHECK_EQ(what([&] { FileReader{fifo}; }), "error: cannot read '" + fifo + "': not a regular file (a FIFO)");
    CHECK_EQ(what([&] { loadObj(fifo); }), "error: cannot read '" + fifo + "': not a regular file (a FIFO)");
    const std::string folder = dir.path().string();
    CHECK_EQ(what([&] { readFile(folder); }), "error: cannot read '" + folder + "': not a regular file (a folder)");
    if (fs::exists("/dev/zero"))
        CHECK_EQ(what([&] { loadObj("/dev/zero"); }),
                 "error: cannot read '/dev/zero': not a regular file (a character device)");
    const std::string missing = (dir.path() / "missing").string();
    CHECK_EQ(what([&] { FileReader{missing}; }), "error: cannot read '" + missing + "': No such file or directory");
    // A regular file is read whole, also when larger than a chunk.
    const std::string big(kChunk + 17, 'b');
    CHECK(readFile(dir.write("big", big)) == big);
}

CHECK_MAIN()
