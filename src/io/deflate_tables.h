#pragma once
#include <array>
#include <cstdint>

// The constants of DEFLATE (RFC 1951 section 3.2.5-3.2.7), shared by the
// encoder and the inflater.
namespace raycast::deflate {

constexpr int kMaxBits = 15;            // longest literal/length or distance code
constexpr int kMaxCodeLengthBits = 7;   // longest code of the code-length alphabet
constexpr int kLitLenCodes = 286;       // 0..255 literals, 256 end of block, 257..285 lengths
constexpr int kDistCodes = 30;
constexpr int kCodeLengthCodes = 19;
constexpr int kEndOfBlock = 256;
constexpr int kMinMatch = 3;
constexpr int kMaxMatch = 258;
constexpr int kWindow = 32768;

// Lengths 3..258 for codes 257..285: base and extra bits.
constexpr std::array<std::uint16_t, 29> kLengthBase = {3,  4,  5,  6,  7,  8,  9,  10, 11,  13,  15,  17,  19,  23, 27,
                                                       31, 35, 43, 51, 59, 67, 83, 99, 115, 131, 163, 195, 227, 258};
constexpr std::array<std::uint8_t, 29> kLengthExtra = {0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2,
                                                       2, 3, 3, 3, 3, 4, 4, 4, 4, 5, 5, 5, 5, 0};
// Distances 1..32768 for codes 0..29.
constexpr std::array<std::uint16_t, 30> kDistBase = {1,   2,   3,   4,   5,   7,    9,    13,   17,   25,
                                                     33,  49,  65,  97,  129, 193,  257,  385,  513,  769,
                                                     1025, 1537, 2049, 3073, 4097, 6145, 8193, 12289, 16385, 24577};
constexpr std::array<std::uint8_t, 30> kDistExtra = {0, 0, 0, 0, 1, 1, 2, 2,  3,  3,  4,  4,  5,  5,  6,
                                                     6, 7, 7, 8, 8, 9, 9, 10, 10, 11, 11, 12, 12, 13, 13};
// The order in which a dynamic block lists its code-length code lengths.
constexpr std::array<std::uint8_t, 19> kCodeLengthOrder = {16, 17, 18, 0, 8, 7, 9, 6, 10, 5,
                                                           11, 4, 12, 3, 13, 2, 14, 1, 15};

// The fixed literal/length code lengths of block type 1 (all 288 symbols,
// 286 and 287 never occur), and its distance lengths (all 5).
constexpr std::array<std::uint8_t, 288> fixedLitLenLengths() {
    std::array<std::uint8_t, 288> lengths{};
    for (int s = 0; s < 288; ++s) lengths[s] = s < 144 ? 8 : s < 256 ? 9 : s < 280 ? 7 : 8;
    return lengths;
}
constexpr int kFixedDistLength = 5;

}  // namespace raycast::deflate
