#include "raycast/io/parse_number.h"

#include <charconv>
#include <cstdlib>
#include <string>
#include <cmath>
#include <limits>

namespace raycast {

namespace {

std::string_view withoutPlus(std::string_view text) {
    if (text.size() > 1 && text[0] == '+' && text[1] != '-' && text[1] != '+') text.remove_prefix(1);
    return text;
}

}  // namespace

bool parseReal(std::string_view text, Real& value) {
    text = withoutPlus(text);
    const char* end = text.data() + text.size();
    double parsed = 0;
    auto [ptr, ec] = std::from_chars(text.data(), end, parsed, std::chars_format::general);
    // Out of range either way: a number too small for a double is one
    // (1e-400 rounds to 0, as strtod rounds it), one too large is not.
    if (ec == std::errc::result_out_of_range && ptr == end) {
        const std::string copy(text);
        const double rounded = std::strtod(copy.c_str(), nullptr);  // ("C" locale: raycast never sets one)
        if (std::abs(rounded) < 1) parsed = rounded, ec = std::errc();
    }
    if (text.empty() || ec != std::errc() || ptr != end || !std::isfinite(parsed)) return false;
    if (std::abs(parsed) > std::numeric_limits<Real>::max()) return false;
    value = static_cast<Real>(parsed);
    return true;
}

bool parseInt(std::string_view text, int& value) {
    text = withoutPlus(text);
    const char* end = text.data() + text.size();
    const auto [ptr, ec] = std::from_chars(text.data(), end, value);
    return !text.empty() && ec == std::errc() && ptr == end;
}

bool parseWhole(std::string_view text, std::uint64_t& value) {
    text = withoutPlus(text);
    const char* end = text.data() + text.size();
    const auto [ptr, ec] = std::from_chars(text.data(), end, value);
    return !text.empty() && ec == std::errc() && ptr == end;
}

}  // namespace raycast
