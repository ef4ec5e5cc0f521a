#include "raycast/output_file.h"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

#include "raycast/error.h"

namespace raycast {

namespace fs = std::filesystem;

namespace {

fs::path folderOf(const std::string& path) {
    const fs::path parent = fs::path(path).parent_path();
    return parent.empty() ? fs::path(".") : parent;
}

}  // namespace

void checkOutputPath(const std::string& path) {
    std::error_code ec;
    if (path.empty()) throw UsageError("empty output file name");
    if (!fs::is_directory(folderOf(path), ec))
        throw UsageError("output folder '" + folderOf(path).string() + "' does not exist");
    if (fs::is_directory(path, ec)) throw UsageError("output '" + path + "' is a folder");
}

void writeFileAtomically(const std::string& path, std::string_view bytes) {
    // A random suffix keeps concurrent renders into one folder apart.
    std::random_device entropy;
    const fs::path target(path);
    std::string name = ".";
    name.append(target.filename().string()).append(".tmp-").append(std::to_string(entropy()));
    const fs::path temporary = folderOf(path) / name;
    std::error_code ec;
    {
        std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
        if (!out) throw IoError("cannot create '" + temporary.string() + "': " + std::strerror(errno));
        out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
        out.close();
        if (!out) {
            fs::remove(temporary, ec);
            throw IoError("cannot write '" + temporary.string() + "'");
        }
    }
    fs::rename(temporary, target, ec);
    if (ec) {
        fs::remove(temporary, ec);
        throw IoError("cannot replace '" + path + "': " + ec.message());
    }
}

}  // namespace raycast
