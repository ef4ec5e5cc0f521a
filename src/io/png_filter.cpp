#include "io/png_filter.h"

#include <cstdlib>
#include <vector>

namespace raycast {

namespace {

inline int paeth(int a, int b, int c) {
    const int p = a + b - c;
    const int pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
    if (pa <= pb && pa <= pc) return a;
    return pb <= pc ? b : c;
}

// The predictor of byte i: a is the byte one pixel left, b above, c above-left.
inline int predict(PngFilter filter, int a, int b, int c) {
    switch (filter) {
        case PngFilter::None: return 0;
        case PngFilter::Sub: return a;
        case PngFilter::Up: return b;
        case PngFilter::Average: return (a + b) / 2;
        case PngFilter::Paeth: return paeth(a, b, c);
    }
    return 0;
}

// Filters the row into `out` (rowBytes) and returns its signed-absolute sum.
// A template per filter, so that the compiler hoists the choice out of the loop.
template <PngFilter filter>
std::uint64_t filterRowWith(const std::uint8_t* row, const std::uint8_t* previous, std::size_t rowBytes, int bpp,
                            std::uint8_t* out) {
    std::uint64_t sum = 0;
    for (std::size_t i = 0; i < rowBytes; ++i) {
        const int a = i >= std::size_t(bpp) ? row[i - bpp] : 0;
        const int b = previous ? previous[i] : 0;
        const int c = previous && i >= std::size_t(bpp) ? previous[i - bpp] : 0;
        const auto value = static_cast<std::uint8_t>(row[i] - predict(filter, a, b, c));
        out[i] = value;
        sum += value < 128 ? value : 256 - value;
    }
    return sum;
}

std::uint64_t filterRow(PngFilter filter, const std::uint8_t* row, const std::uint8_t* previous, std::size_t rowBytes,
                        int bpp, std::uint8_t* out) {
    switch (filter) {
        case PngFilter::None: return filterRowWith<PngFilter::None>(row, previous, rowBytes, bpp, out);
        case PngFilter::Sub: return filterRowWith<PngFilter::Sub>(row, previous, rowBytes, bpp, out);
        case PngFilter::Up: return filterRowWith<PngFilter::Up>(row, previous, rowBytes, bpp, out);
        case PngFilter::Average: return filterRowWith<PngFilter::Average>(row, previous, rowBytes, bpp, out);
        case PngFilter::Paeth: return filterRowWith<PngFilter::Paeth>(row, previous, rowBytes, bpp, out);
    }
    return 0;
}

}  // namespace

PngFilter appendFilteredRow(LargeString& out, const std::uint8_t* row, const std::uint8_t* previous, std::size_t rowBytes,
                            int bpp, const PngFilter* force) {
    const std::size_t start = out.size();
    out.resize(start + 1 + rowBytes);
    auto* target = reinterpret_cast<std::uint8_t*>(out.data() + start + 1);
    PngFilter best = force ? *force : PngFilter::None;
    if (!force) {
        std::vector<std::uint8_t> trial(rowBytes);
        std::uint64_t bestSum = UINT64_MAX;
        for (int f = 0; f <= 4; ++f) {
            const auto filter = static_cast<PngFilter>(f);
            const std::uint64_t sum = filterRow(filter, row, previous, rowBytes, bpp, trial.data());
            if (sum < bestSum) {
                bestSum = sum;
                best = filter;
            }
        }
    }
    filterRow(best, row, previous, rowBytes, bpp, target);
    out[start] = static_cast<char>(best);
    return best;
}

bool unfilterRows(char* data, std::size_t rows, std::size_t rowBytes, int bpp) {
    std::uint8_t* previous = nullptr;
    for (std::size_t r = 0; r < rows; ++r) {
        auto* line = reinterpret_cast<std::uint8_t*>(data + r * (rowBytes + 1));
        if (line[0] > 4) return false;
        const auto filter = static_cast<PngFilter>(line[0]);
        std::uint8_t* row = line + 1;
        for (std::size_t i = 0; i < rowBytes; ++i) {
            const int a = i >= std::size_t(bpp) ? row[i - bpp] : 0;
            const int b = previous ? previous[i] : 0;
            const int c = previous && i >= std::size_t(bpp) ? previous[i - bpp] : 0;
            row[i] = static_cast<std::uint8_t>(row[i] + predict(filter, a, b, c));
        }
        previous = row;
    }
    return true;
}

}  // namespace raycast
