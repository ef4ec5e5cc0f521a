#pragma once
#include <cstddef>
#include <cstdint>
#include <string_view>
#include <vector>

namespace raycast {

// One DEFLATE symbol before Huffman coding: a literal byte (distance 0) or a
// match of `length` 3..258 bytes `distance` 1..32768 bytes back.
struct Lz77Token {
    std::uint16_t length = 0;  // the literal byte when distance is 0
    std::uint16_t distance = 0;
    std::size_t bytes() const { return distance == 0 ? 1 : length; }
};

// Finds matches in `data` the way zlib does at its default level 6: hash
// chains over 3-byte prefixes in a 32 KiB window, at most 128 candidates per
// position (32 once a match of 8 is in hand), lazy evaluation (a match is
// deferred by one byte when the next position may start a longer one, up to
// 16), a search ended at 128 matching bytes, and 3-byte matches farther than
// 4096 bytes dropped (they cost more than their literals).
class Lz77 {
public:
    explicit Lz77(std::string_view data);
    // Appends tokens until `limit` are in `tokens` or the data is used up;
    // false once every byte has been covered by some token.
    bool fill(std::vector<Lz77Token>& tokens, std::size_t limit);

private:
    struct Match {
        int length = 0;
        int distance = 0;
    };
    std::uint32_t hashAt(std::size_t i) const;
    std::int32_t insert(std::size_t i);
    Match longest(std::size_t i, std::int32_t candidate, int atLeast) const;

    std::string_view data_;
    std::vector<std::int32_t> head_;
    std::vector<std::int32_t> previous_;
    std::size_t pos_ = 0;
    bool pending_ = false;  // a literal or match found at pos_ - 1, not yet emitted
    Match pendingMatch_;
};

}  // namespace raycast
