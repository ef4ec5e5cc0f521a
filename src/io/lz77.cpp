#include "io/lz77.h"

#include <algorithm>

#include "io/deflate_tables.h"

namespace raycast {

namespace {

using namespace deflate;

constexpr int kHashBits = 15;
constexpr int kMaxChain = 128;
constexpr int kGoodLength = 8;
constexpr int kMaxLazy = 16;
constexpr int kNiceLength = 128;
constexpr int kTooFar = 4096;
constexpr std::size_t kWindowMask = kWindow - 1;

}  // namespace

Lz77::Lz77(std::string_view data) : data_(data), head_(std::size_t(1) << kHashBits, -1), previous_(kWindow, -1) {}

std::uint32_t Lz77::hashAt(std::size_t i) const {
    const auto b = [&](std::size_t k) { return std::uint32_t(static_cast<std::uint8_t>(data_[i + k])); };
    return ((b(0) << 16 | b(1) << 8 | b(2)) * 2654435761u) >> (32 - kHashBits);
}

// Links position i (which has 3 bytes ahead) into its chain; returns the
// chain's previous head.
std::int32_t Lz77::insert(std::size_t i) {
    const std::uint32_t h = hashAt(i);
    const std::int32_t candidate = head_[h];
    previous_[i & kWindowMask] = candidate;
    head_[h] = static_cast<std::int32_t>(i);
    return candidate;
}

Lz77::Match Lz77::longest(std::size_t i, std::int32_t candidate, int atLeast) const {
    const int available = static_cast<int>(std::min<std::size_t>(kMaxMatch, data_.size() - i));
    int chain = atLeast >= kGoodLength ? kMaxChain / 4 : kMaxChain;
    Match best{std::max(atLeast, kMinMatch - 1), 0};
    if (best.length >= available) return {};  // near the end: nothing longer fits
    const char* here = data_.data() + i;
    while (candidate >= 0 && i - candidate <= kWindow && chain-- > 0) {
        const char* there = data_.data() + candidate;
        if (there[best.length] == here[best.length] && there[0] == here[0]) {
            int length = 1;
            while (length < available && there[length] == here[length]) ++length;
            if (length > best.length) {
                best = {length, static_cast<int>(i - candidate)};
                if (length >= kNiceLength || length == available) break;
            }
        }
        const std::int32_t next = previous_[candidate & kWindowMask];
        if (next >= candidate) break;  // the slot was reused by a newer position
        candidate = next;
    }
    if (best.distance == 0 || (best.length == kMinMatch && best.distance > kTooFar)) return {};
    return best;
}

bool Lz77::fill(std::vector<Lz77Token>& tokens, std::size_t limit) {
    const std::size_t n = data_.size();
    const auto literal = [&](std::size_t at) {
        tokens.push_back({static_cast<std::uint8_t>(data_[at]), 0});
    };
    while (pos_ < n && tokens.size() < limit) {
        Match match;
        if (n - pos_ >= kMinMatch) {
            const std::int32_t candidate = insert(pos_);
            if (!pending_ || pendingMatch_.length < kMaxLazy) match = longest(pos_, candidate, pending_ ? pendingMatch_.length : 0);
        }
        if (pending_ && pendingMatch_.length >= kMinMatch && match.length <= pendingMatch_.length) {
            tokens.push_back({static_cast<std::uint16_t>(pendingMatch_.length), static_cast<std::uint16_t>(pendingMatch_.distance)});
            const std::size_t end = pos_ - 1 + pendingMatch_.length;
            for (std::size_t j = pos_ + 1; j < end && n - j >= kMinMatch; ++j) insert(j);
            pos_ = end;
            pending_ = false;
            continue;
        }
        if (pending_) literal(pos_ - 1);
        pending_ = true;
        pendingMatch_ = match;
        ++pos_;
    }
    if (pos_ == n && pending_ && tokens.size() < limit) {
        literal(n - 1);  // a match cannot start this close to the end
        pending_ = false;
    }
    return pos_ < n || pending_;
}

}  // namespace raycast
