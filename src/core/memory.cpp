#include "raycast/core/memory.h"

#include <cstdint>
#include <cstdlib>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace raycast {

namespace {

constexpr std::size_t kHugePage = std::size_t{2} << 20;
constexpr std::size_t kLargeBlock = std::size_t{1} << 20;

bool inHugePages(std::size_t bytes) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    return bytes >= kLargeBlock;
#else
    (void)bytes;
    return false;
#endif
}

}  // namespace

void* allocateLarge(std::size_t bytes) {
    if (!inHugePages(bytes)) return ::operator new(bytes);
    if (bytes > std::numeric_limits<std::size_t>::max() - kHugePage) throw std::bad_alloc();
    const std::size_t rounded = (bytes + kHugePage - 1) / kHugePage * kHugePage;
    void* block = std::aligned_alloc(kHugePage, rounded);
    if (!block) throw std::bad_alloc();
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    ::madvise(block, rounded, MADV_HUGEPAGE);  // advice only: 4 KiB pages if it fails
#endif
    return block;
}

void freeLarge(void* block, std::size_t bytes) noexcept {
    if (!inHugePages(bytes))
        ::operator delete(block);
    else
        std::free(block);
}

}  // namespace raycast
