#include "io/huffman.h"

#include <algorithm>
#include <functional>
#include <queue>
#include <utility>

namespace raycast {

namespace {

// Leaf depths of the Huffman tree of `weight` (all > 0), by node merging
// with a min-heap; ties broken by node index so that output is deterministic.
std::vector<int> treeDepths(const std::vector<std::uint64_t>& weight) {
    const int leaves = static_cast<int>(weight.size());
    std::vector<std::uint64_t> nodeWeight(weight);
    std::vector<int> parent(2 * leaves - 1, -1);
    using Entry = std::pair<std::uint64_t, int>;
    std::priority_queue<Entry, std::vector<Entry>, std::greater<>> heap;
    for (int i = 0; i < leaves; ++i) heap.emplace(weight[i], i);
    while (heap.size() > 1) {
        const Entry a = heap.top();
        heap.pop();
        const Entry b = heap.top();
        heap.pop();
        const int node = static_cast<int>(nodeWeight.size());
        nodeWeight.push_back(a.first + b.first);
        parent[a.second] = parent[b.second] = node;
        heap.emplace(a.first + b.first, node);
    }
    // Parents come after their children, so one backward pass gives depths.
    std::vector<int> depth(nodeWeight.size(), 0);
    for (int node = static_cast<int>(nodeWeight.size()) - 2; node >= 0; --node) depth[node] = depth[parent[node]] + 1;
    depth.resize(leaves);
    return depth;
}

}  // namespace

std::vector<std::uint8_t> huffmanLengths(std::span<const std::uint32_t> frequency, int maxBits) {
    std::vector<std::uint8_t> lengths(frequency.size(), 0);
    std::vector<int> symbols;
    std::vector<std::uint64_t> weight;
    for (std::size_t s = 0; s < frequency.size(); ++s)
        if (frequency[s] > 0) {
            symbols.push_back(static_cast<int>(s));
            weight.push_back(frequency[s]);
        }
    if (symbols.size() < 2) {
        lengths[symbols.empty() || symbols[0] != 0 ? 0 : 1] = 1;
        if (!symbols.empty()) lengths[symbols[0]] = 1;
        return lengths;
    }
    for (;;) {
        const std::vector<int> depth = treeDepths(weight);
        if (*std::max_element(depth.begin(), depth.end()) <= maxBits) {
            for (std::size_t i = 0; i < symbols.size(); ++i) lengths[symbols[i]] = static_cast<std::uint8_t>(depth[i]);
            return lengths;
        }
        for (std::uint64_t& w : weight) w = (w + 1) / 2;  // all end at 1: a balanced tree
    }
}

std::vector<std::uint16_t> canonicalCodes(std::span<const std::uint8_t> lengths) {
    constexpr int kMaxLength = 16;
    int count[kMaxLength + 1] = {};
    for (const std::uint8_t len : lengths) ++count[len];
    count[0] = 0;
    int next[kMaxLength + 1] = {};
    for (int len = 1, code = 0; len <= kMaxLength; ++len) {
        code = (code + count[len - 1]) << 1;
        next[len] = code;
    }
    std::vector<std::uint16_t> codes(lengths.size(), 0);
    for (std::size_t s = 0; s < lengths.size(); ++s) {
        const int len = lengths[s];
        if (len == 0) continue;
        const int code = next[len]++;
        int reversed = 0;
        for (int b = 0; b < len; ++b) reversed |= ((code >> b) & 1) << (len - 1 - b);
        codes[s] = static_cast<std::uint16_t>(reversed);
    }
    return codes;
}

}  // namespace raycast
