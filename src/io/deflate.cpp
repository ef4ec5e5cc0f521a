#include "io/deflate.h"

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "io/checksum.h"
#include "io/deflate_tables.h"
#include "io/huffman.h"
#include "io/lz77.h"

namespace raycast {

namespace {

using namespace deflate;

// zlib's level 6 buffers as many symbols per block (lit_bufsize).
constexpr std::size_t kBlockTokens = 16384;
constexpr std::size_t kMaxStored = 65535;

class BitWriter {
public:
    explicit BitWriter(LargeString& out) : out_(out) {}
    void put(std::uint32_t value, int bits) {
        buffer_ |= std::uint64_t(value) << count_;
        count_ += bits;
        while (count_ >= 8) {
            out_.push_back(static_cast<char>(buffer_ & 0xff));
            buffer_ >>= 8;
            count_ -= 8;
        }
    }
    void alignToByte() {
        if (count_ > 0) put(0, 8 - count_);
    }
    int pendingBits() const { return count_; }

private:
    LargeString& out_;
    std::uint64_t buffer_ = 0;
    int count_ = 0;
};

struct SymbolCodes {
    int lengthCode[kMaxMatch + 1];  // 0..28 for lengths 3..258
    int distCodeLow[257];           // distances 1..256
    int distCodeHigh[256];          // distances 257..32768, by (distance - 1) >> 7
};

constexpr SymbolCodes makeSymbolCodes() {
    SymbolCodes c{};
    for (int code = 0; code < 29; ++code)
        for (int len = kLengthBase[code]; len < kLengthBase[code] + (1 << kLengthExtra[code]) && len <= kMaxMatch; ++len)
            c.lengthCode[len] = code;
    c.lengthCode[kMaxMatch] = 28;  // 258 has a code of its own, not 284's 227 + 31
    for (int code = 0; code < kDistCodes; ++code)
        for (int d = kDistBase[code]; d < kDistBase[code] + (1 << kDistExtra[code]); ++d) {
            if (d <= 256) c.distCodeLow[d] = code;
            else c.distCodeHigh[(d - 1) >> 7] = code;
        }
    return c;
}
constexpr SymbolCodes kCodes = makeSymbolCodes();

int distCode(int distance) { return distance <= 256 ? kCodes.distCodeLow[distance] : kCodes.distCodeHigh[(distance - 1) >> 7]; }

struct Frequencies {
    std::array<std::uint32_t, kLitLenCodes> litLen{};
    std::array<std::uint32_t, kDistCodes> dist{};
};

Frequencies count(const std::vector<Lz77Token>& tokens) {
    Frequencies f;
    for (const Lz77Token& t : tokens) {
        if (t.distance == 0) {
            ++f.litLen[t.length];
        } else {
            ++f.litLen[kEndOfBlock + 1 + kCodes.lengthCode[t.length]];
            ++f.dist[distCode(t.distance)];
        }
    }
    ++f.litLen[kEndOfBlock];
    return f;
}

// Code lengths of one block's codes, and how a dynamic header writes them.
struct DynamicHeader {
    std::vector<std::uint8_t> litLen, dist;
    int litLenCount = 0, distCount = 0;
    std::vector<std::uint8_t> runs;   // code-length symbols 0..18
    std::vector<std::uint8_t> extra;  // their repeat counts' extra bits (value)
    std::vector<std::uint8_t> codeLengthLengths;
    int codeLengthCount = 0;  // HCLEN + 4
};

// Run-length codes (16: repeat the previous 3-6 times, 17: 3-10 zeros,
// 18: 11-138 zeros) of the concatenated code lengths.
void encodeRuns(const std::vector<std::uint8_t>& lengths, DynamicHeader& h) {
    for (std::size_t i = 0; i < lengths.size();) {
        const std::uint8_t value = lengths[i];
        std::size_t run = 1;
        while (i + run < lengths.size() && lengths[i + run] == value) ++run;
        i += run;
        if (value == 0) {
            for (; run >= 11; run -= std::min<std::size_t>(run, 138)) {
                h.runs.push_back(18);
                h.extra.push_back(static_cast<std::uint8_t>(std::min<std::size_t>(run, 138) - 11));
            }
            if (run >= 3) {
                h.runs.push_back(17);
                h.extra.push_back(static_cast<std::uint8_t>(run - 3));
                run = 0;
            }
        } else {
            h.runs.push_back(value);
            h.extra.push_back(0);
            --run;
            for (; run >= 3; run -= std::min<std::size_t>(run, 6)) {
                h.runs.push_back(16);
                h.extra.push_back(static_cast<std::uint8_t>(std::min<std::size_t>(run, 6) - 3));
            }
        }
        for (; run > 0; --run) {
            h.runs.push_back(value);
            h.extra.push_back(0);
        }
    }
}

constexpr int kRunExtraBits[19] = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 2, 3, 7};

DynamicHeader dynamicHeader(const Frequencies& f) {
    DynamicHeader h;
    h.litLen = huffmanLengths(f.litLen, kMaxBits);
    h.dist = huffmanLengths(f.dist, kMaxBits);
    h.litLenCount = kLitLenCodes;
    while (h.litLenCount > 257 && h.litLen[h.litLenCount - 1] == 0) --h.litLenCount;
    h.distCount = kDistCodes;
    while (h.distCount > 1 && h.dist[h.distCount - 1] == 0) --h.distCount;
    std::vector<std::uint8_t> all(h.litLen.begin(), h.litLen.begin() + h.litLenCount);
    all.insert(all.end(), h.dist.begin(), h.dist.begin() + h.distCount);
    encodeRuns(all, h);
    std::array<std::uint32_t, kCodeLengthCodes> runFrequency{};
    for (const std::uint8_t r : h.runs) ++runFrequency[r];
    h.codeLengthLengths = huffmanLengths(runFrequency, kMaxCodeLengthBits);
    h.codeLengthCount = kCodeLengthCodes;
    while (h.codeLengthCount > 4 && h.codeLengthLengths[kCodeLengthOrder[h.codeLengthCount - 1]] == 0) --h.codeLengthCount;
    return h;
}

// Bits of the block's symbols under the given code lengths, extra bits included.
std::uint64_t symbolBits(const Frequencies& f, const std::uint8_t* litLen, const std::uint8_t* dist) {
    std::uint64_t bits = 0;
    for (int s = 0; s < kLitLenCodes; ++s) {
        const int extra = s > kEndOfBlock ? kLengthExtra[s - kEndOfBlock - 1] : 0;
        bits += std::uint64_t(f.litLen[s]) * (litLen[s] + extra);
    }
    for (int s = 0; s < kDistCodes; ++s) bits += std::uint64_t(f.dist[s]) * (dist[s] + kDistExtra[s]);
    return bits;
}

std::uint64_t headerBits(const DynamicHeader& h) {
    std::uint64_t bits = 5 + 5 + 4 + 3 * std::uint64_t(h.codeLengthCount);
    for (const std::uint8_t r : h.runs) bits += h.codeLengthLengths[r] + kRunExtraBits[r];
    return bits;
}

void writeHeader(BitWriter& out, const DynamicHeader& h) {
    out.put(h.litLenCount - 257, 5);
    out.put(h.distCount - 1, 5);
    out.put(h.codeLengthCount - 4, 4);
    for (int i = 0; i < h.codeLengthCount; ++i) out.put(h.codeLengthLengths[kCodeLengthOrder[i]], 3);
    const std::vector<std::uint16_t> codes = canonicalCodes(h.codeLengthLengths);
    for (std::size_t i = 0; i < h.runs.size(); ++i) {
        const int r = h.runs[i];
        out.put(codes[r], h.codeLengthLengths[r]);
        if (kRunExtraBits[r] > 0) out.put(h.extra[i], kRunExtraBits[r]);
    }
}

// The lengths span the whole alphabet: the fixed code's 288 symbols count
// in the canonical codes though 286 and 287 never occur.
void writeSymbols(BitWriter& out, const std::vector<Lz77Token>& tokens, std::span<const std::uint8_t> litLenLengths,
                  std::span<const std::uint8_t> distLengths) {
    const std::vector<std::uint16_t> litLen = canonicalCodes(litLenLengths);
    const std::vector<std::uint16_t> dist = canonicalCodes(distLengths);
    for (const Lz77Token& t : tokens) {
        if (t.distance == 0) {
            out.put(litLen[t.length], litLenLengths[t.length]);
            continue;
        }
        const int lc = kCodes.lengthCode[t.length];
        out.put(litLen[kEndOfBlock + 1 + lc], litLenLengths[kEndOfBlock + 1 + lc]);
        out.put(t.length - kLengthBase[lc], kLengthExtra[lc]);
        const int dc = distCode(t.distance);
        out.put(dist[dc], distLengths[dc]);
        out.put(t.distance - kDistBase[dc], kDistExtra[dc]);
    }
    out.put(litLen[kEndOfBlock], litLenLengths[kEndOfBlock]);
}

void writeStored(BitWriter& out, std::string_view raw, bool last) {
    do {
        const std::size_t n = std::min(raw.size(), kMaxStored);
        out.put(last && n == raw.size() ? 1 : 0, 1);
        out.put(0, 2);
        out.alignToByte();
        out.put(static_cast<std::uint32_t>(n), 16);
        out.put(static_cast<std::uint32_t>(~n & 0xffff), 16);
        for (std::size_t i = 0; i < n; ++i) out.put(static_cast<std::uint8_t>(raw[i]), 8);
        raw.remove_prefix(n);
    } while (!raw.empty());
}

// One block (or, stored, several) of `tokens`, which cover `raw`.
void writeBlock(BitWriter& out, const std::vector<Lz77Token>& tokens, std::string_view raw, bool last) {
    static constexpr std::array<std::uint8_t, 288> kFixedLitLen = fixedLitLenLengths();
    static constexpr auto kFixedDist = [] {
        std::array<std::uint8_t, kDistCodes> d{};
        d.fill(kFixedDistLength);
        return d;
    }();
    const Frequencies f = count(tokens);
    const DynamicHeader h = dynamicHeader(f);
    const std::uint64_t dynamicBits = 3 + headerBits(h) + symbolBits(f, h.litLen.data(), h.dist.data());
    const std::uint64_t fixedBits = 3 + symbolBits(f, kFixedLitLen.data(), kFixedDist.data());
    const std::uint64_t storedBlocks = std::max<std::uint64_t>(1, (raw.size() + kMaxStored - 1) / kMaxStored);
    const std::uint64_t storedBits = storedBlocks * (3 + 7 + 32) + 8 * std::uint64_t(raw.size());
    if (storedBits < dynamicBits && storedBits < fixedBits) {
        writeStored(out, raw, last);
        return;
    }
    out.put(last ? 1 : 0, 1);
    if (dynamicBits < fixedBits) {
        out.put(2, 2);
        writeHeader(out, h);
        writeSymbols(out, tokens, h.litLen, h.dist);
    } else {
        out.put(1, 2);
        writeSymbols(out, tokens, kFixedLitLen, kFixedDist);
    }
}

}  // namespace

LargeString zlibCompress(std::string_view data) {
    LargeString out;
    out.reserve(data.size() / 4 + 64);
    out.push_back(static_cast<char>(0x78));  // DEFLATE, 32 KiB window
    out.push_back(static_cast<char>(0x9c));  // default level; (0x78 * 256 + 0x9c) % 31 == 0
    BitWriter bits(out);
    Lz77 matcher(data);
    std::vector<Lz77Token> tokens;
    tokens.reserve(kBlockTokens);
    std::size_t start = 0;
    for (bool more = true; more;) {
        tokens.clear();
        more = matcher.fill(tokens, kBlockTokens);
        std::size_t covered = 0;
        for (const Lz77Token& t : tokens) covered += t.bytes();
        writeBlock(bits, tokens, data.substr(start, covered), !more);
        start += covered;
    }
    bits.alignToByte();
    const std::uint32_t check = adler32(data);
    for (int shift = 24; shift >= 0; shift -= 8) out.push_back(static_cast<char>((check >> shift) & 0xff));
    return out;
}

}  // namespace raycast
