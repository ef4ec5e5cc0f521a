#include "io/inflate.h"

#include <algorithm>
#include <array>
#include <cstdint>
#include <string>

#include "io/checksum.h"
#include "io/deflate_tables.h"
#include "raycast/core/error.h"

namespace raycast {

namespace {

using namespace deflate;

IoError corrupt(const std::string& why) { return IoError("corrupt zlib data: " + why); }

// Reads bits least significant first; holds fewer than 8 unread bits between
// calls, so that a stored block can continue on the next whole byte.
class BitReader {
public:
    explicit BitReader(std::string_view bytes, std::size_t start) : bytes_(bytes), pos_(start) {}

    std::uint32_t bits(int n) {
        while (count_ < n) {
            if (pos_ >= bytes_.size()) throw corrupt("the stream ends early");
            buffer_ |= std::uint64_t(static_cast<std::uint8_t>(bytes_[pos_++])) << count_;
            count_ += 8;
        }
        const auto value = static_cast<std::uint32_t>(buffer_ & ((std::uint64_t(1) << n) - 1));
        buffer_ >>= n;
        count_ -= n;
        return value;
    }
    void skipToByte() {
        buffer_ = 0;
        count_ = 0;
    }
    std::string_view takeBytes(std::size_t n) {
        if (n > bytes_.size() - pos_) throw corrupt("the stream ends early");
        const std::string_view out = bytes_.substr(pos_, n);
        pos_ += n;
        return out;
    }
    std::size_t position() const { return pos_; }

private:
    std::string_view bytes_;
    std::size_t pos_;
    std::uint64_t buffer_ = 0;
    int count_ = 0;
};

// A canonical Huffman code as counts per length and symbols in code order,
// decoded a bit at a time (after Mark Adler's puff.c, zlib/contrib/puff).
struct Huffman {
    std::array<std::uint16_t, kMaxBits + 1> count{};
    std::array<std::uint16_t, 288> symbol{};
    int used = 0;  // symbols with a code

    // Returns 0 for a complete code, > 0 for an incomplete one, < 0 for an
    // over-subscribed one (which no data can be decoded with).
    int build(const std::uint8_t* lengths, int n) {
        count.fill(0);
        for (int s = 0; s < n; ++s) ++count[lengths[s]];
        used = n - count[0];
        int left = 1;
        for (int len = 1; len <= kMaxBits; ++len) {
            left = 2 * left - count[len];
            if (left < 0) return left;
        }
        std::array<std::uint16_t, kMaxBits + 1> offset{};
        for (int len = 1; len < kMaxBits; ++len) offset[len + 1] = offset[len] + count[len];
        for (int s = 0; s < n; ++s)
            if (lengths[s] != 0) symbol[offset[lengths[s]]++] = static_cast<std::uint16_t>(s);
        return left;
    }

    int decode(BitReader& in) const {
        int code = 0, first = 0, index = 0;
        for (int len = 1; len <= kMaxBits; ++len) {
            code |= static_cast<int>(in.bits(1));
            const int n = count[len];
            if (code - n < first) return symbol[index + (code - first)];
            index += n;
            first = (first + n) << 1;
            code <<= 1;
        }
        throw corrupt("a code that is not in the block's Huffman table");
    }
};

// The output, never longer than the size the caller expects.
class Output {
public:
    Output(std::size_t expected, std::size_t bound) : expected_(expected) { bytes_.resize(std::min(expected, bound)); }

    void literal(int byte) {
        if (size_ == bytes_.size()) throw tooLong();
        bytes_[size_++] = static_cast<char>(byte);
    }
    void copy(std::size_t length, std::size_t distance) {
        if (distance > size_) throw corrupt("a distance reaches before the start of the data");
        if (length > bytes_.size() - size_) throw tooLong();
        char* out = bytes_.data() + size_;
        const char* from = out - distance;
        for (std::size_t i = 0; i < length; ++i) out[i] = from[i];
        size_ += length;
    }
    void append(std::string_view stored) {
        if (stored.size() > bytes_.size() - size_) throw tooLong();
        std::copy(stored.begin(), stored.end(), bytes_.data() + size_);
        size_ += stored.size();
    }
    LargeString finish() {
        if (size_ != expected_)
            throw corrupt("it holds " + std::to_string(size_) + " bytes, the header claims " + std::to_string(expected_));
        return std::move(bytes_);
    }

private:
    IoError tooLong() const {
        return corrupt("it inflates to more than the " + std::to_string(expected_) + " bytes the header claims");
    }
    LargeString bytes_;
    std::size_t size_ = 0;
    std::size_t expected_;
};

void inflateStored(BitReader& in, Output& out) {
    in.skipToByte();
    const std::string_view header = in.takeBytes(4);
    const auto byte = [&](int i) { return std::uint32_t(static_cast<std::uint8_t>(header[i])); };
    const std::uint32_t length = byte(0) | byte(1) << 8;
    if ((length ^ (byte(2) | byte(3) << 8)) != 0xffff) throw corrupt("a stored block's length check fails");
    out.append(in.takeBytes(length));
}

void inflateCodes(BitReader& in, Output& out, const Huffman& litLen, const Huffman& dist) {
    for (;;) {
        const int symbol = litLen.decode(in);
        if (symbol < kEndOfBlock) {
            out.literal(symbol);
            continue;
        }
        if (symbol == kEndOfBlock) return;
        const int lengthCode = symbol - kEndOfBlock - 1;
        if (lengthCode >= static_cast<int>(kLengthBase.size())) throw corrupt("an invalid length code");
        const std::size_t length = kLengthBase[lengthCode] + in.bits(kLengthExtra[lengthCode]);
        const int distCode = dist.decode(in);
        if (distCode >= kDistCodes) throw corrupt("an invalid distance code");
        out.copy(length, kDistBase[distCode] + in.bits(kDistExtra[distCode]));
    }
}

void inflateFixed(BitReader& in, Output& out) {
    static constexpr std::array<std::uint8_t, 288> kLitLen = fixedLitLenLengths();
    std::array<std::uint8_t, kDistCodes> distLengths;
    distLengths.fill(kFixedDistLength);
    Huffman litLen, dist;
    litLen.build(kLitLen.data(), 288);
    dist.build(distLengths.data(), kDistCodes);
    inflateCodes(in, out, litLen, dist);
}

// Incomplete codes are corrupt data, except a single code of one bit (a block
// with one distance, as zlib writes it).
void buildChecked(Huffman& code, const std::uint8_t* lengths, int n, const char* what) {
    const int left = code.build(lengths, n);
    if (left < 0) throw corrupt(std::string("an over-subscribed ") + what + " code");
    if (left > 0 && code.used != 1) throw corrupt(std::string("an incomplete ") + what + " code");
}

void readCodeLengths(BitReader& in, std::uint8_t* lengths, int n) {
    std::array<std::uint8_t, kCodeLengthCodes> codeLengths{};
    const int count = static_cast<int>(in.bits(4)) + 4;
    for (int i = 0; i < count; ++i) codeLengths[kCodeLengthOrder[i]] = static_cast<std::uint8_t>(in.bits(3));
    Huffman code;
    if (code.build(codeLengths.data(), kCodeLengthCodes) != 0) throw corrupt("an incomplete or over-subscribed code-length code");
    for (int index = 0; index < n;) {
        const int symbol = code.decode(in);
        if (symbol < 16) {
            lengths[index++] = static_cast<std::uint8_t>(symbol);
            continue;
        }
        if (symbol == 16 && index == 0) throw corrupt("a repeat of no previous code length");
        const std::uint8_t value = symbol == 16 ? lengths[index - 1] : 0;
        const int repeat = symbol == 16 ? 3 + in.bits(2) : symbol == 17 ? 3 + in.bits(3) : 11 + in.bits(7);
        if (repeat > n - index) throw corrupt("code lengths repeat past the end of the table");
        std::fill(lengths + index, lengths + index + repeat, value);
        index += repeat;
    }
}

void inflateDynamic(BitReader& in, Output& out) {
    const int litLenCount = static_cast<int>(in.bits(5)) + 257;
    const int distCount = static_cast<int>(in.bits(5)) + 1;
    if (litLenCount > kLitLenCodes || distCount > kDistCodes) throw corrupt("too many length or distance codes");
    std::array<std::uint8_t, kLitLenCodes + kDistCodes> lengths{};
    readCodeLengths(in, lengths.data(), litLenCount + distCount);
    if (lengths[kEndOfBlock] == 0) throw corrupt("a block without an end-of-block code");
    Huffman litLen, dist;
    buildChecked(litLen, lengths.data(), litLenCount, "literal/length");
    buildChecked(dist, lengths.data() + litLenCount, distCount, "distance");
    inflateCodes(in, out, litLen, dist);
}

std::uint32_t bigEndian32(std::string_view b) {
    std::uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v = (v << 8) | static_cast<std::uint8_t>(b[i]);
    return v;
}

}  // namespace

LargeString zlibDecompress(std::string_view stream, std::size_t expectedSize) {
    if (stream.size() < 2) throw corrupt("the stream ends early");
    const auto cmf = static_cast<std::uint8_t>(stream[0]), flg = static_cast<std::uint8_t>(stream[1]);
    if ((cmf & 0x0f) != 8 || (cmf >> 4) > 7) throw corrupt("not DEFLATE with a window of at most 32 KiB");
    if ((cmf * 256 + flg) % 31 != 0) throw corrupt("the header check fails");
    if (flg & 0x20) throw corrupt("a preset dictionary is required");
    // DEFLATE cannot expand by more than 1032:1 (a 258-byte match in 2 bits),
    // so a short stream never gets the buffer of a large claimed size.
    const std::size_t bound = stream.size() < (SIZE_MAX - 1032) / 1032 ? 1032 * stream.size() + 1032 : SIZE_MAX;
    Output out(expectedSize, bound);
    BitReader in(stream, 2);
    for (bool last = false; !last;) {
        last = in.bits(1) != 0;
        switch (in.bits(2)) {
            case 0: inflateStored(in, out); break;
            case 1: inflateFixed(in, out); break;
            case 2: inflateDynamic(in, out); break;
            default: throw corrupt("a block of the reserved type 3");
        }
    }
    LargeString data = out.finish();
    in.skipToByte();
    if (bigEndian32(in.takeBytes(4)) != adler32(std::string_view(data.data(), data.size())))
        throw corrupt("the Adler-32 check fails");
    if (in.position() != stream.size()) throw corrupt("bytes follow the end of the stream");
    return data;
}

}  // namespace raycast
