#include "raycast/core/error.h"

#include <algorithm>

namespace raycast {

std::string FileLoc::str() const {
    std::string out(file);
    out.append(":").append(std::to_string(line)).append(":").append(std::to_string(column));
    return out;
}

std::string quoteForMessage(std::string_view word) {
    std::size_t shown = std::min(word.size(), kQuotedLength);
    // Not into the middle of a UTF-8 sequence: back to its first byte.
    if (shown < word.size())
        while (shown > 0 && (static_cast<unsigned char>(word[shown]) & 0xC0) == 0x80) --shown;
    static constexpr char kHex[] = "0123456789abcdef";
    std::string out = "'";
    for (const char c : word.substr(0, shown)) {
        const auto byte = static_cast<unsigned char>(c);
        if (byte < 0x20 || byte == 0x7F)
            out.append("\\x").append(1, kHex[byte >> 4]).append(1, kHex[byte & 15]);
        else
            out.push_back(c);
    }
    if (shown < word.size()) return out + "...' (" + std::to_string(word.size()) + " characters)";
    return out + "'";
}

}  // namespace raycast
