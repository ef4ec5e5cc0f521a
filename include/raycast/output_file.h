#pragma once
#include <string>
#include <string_view>

namespace raycast {

// Writes `bytes` to a temporary file beside `path` and renames it over `path`
// only once complete, so a failed run never leaves a partial file and never
// destroys an existing one. IoError on failure (the temporary file removed).
void writeFileAtomically(const std::string& path, std::string_view bytes);

// Throws UsageError unless `path` names a file in an existing folder.
void checkOutputPath(const std::string& path);

}  // namespace raycast
