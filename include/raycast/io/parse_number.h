#pragma once
#include <cstdint>
#include <string_view>

#include "raycast/core/real.h"

namespace raycast {

// Whole-token number parsing shared by the scene and OBJ readers: locale-free,
// bounded (std::from_chars), and strict: trailing garbage, inf, nan and values
// beyond Real's range are refused. A leading '+' is accepted, as atof does.
bool parseReal(std::string_view text, Real& value);
bool parseInt(std::string_view text, int& value);
bool parseWhole(std::string_view text, std::uint64_t& value);  // 0 .. 2^64 - 1

}  // namespace raycast
