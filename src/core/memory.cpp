#include "raycast/core/memory.h"

#include <cstdint>
#include <cstdlib>

#if defined(__linux__)
#include <sys/mman.h>
#include <unistd.h>
#endif

namespace raycast {

namespace {

constexpr std::size_t kHugePage = std::size_t{2} << 20;
constexpr std::size_t kLargeBlock = std::size_t{1} << 20;
constexpr std::size_t kPopulatedBlock = std::size_t{64} << 10;

bool inHugePages(std::size_t bytes) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    return bytes >= kLargeBlock;
#else
    (void)bytes;
    return false;
#endif
}

// Blocks from 64 KiB up to huge-page size have their pages faulted in by one
// system call, where their first touches would fault each 4 KiB page alone
// (a course testcase's image and its encoded file are 30 pages each). They
// stay plain operator new blocks: mapping them apart would make each free a
// munmap, as dear here as the faults it saves.
bool populated(std::size_t bytes) {
#if defined(__linux__) && defined(MADV_POPULATE_WRITE)
    return bytes >= kPopulatedBlock && bytes < kLargeBlock;
#else
    (void)bytes;
    return false;
#endif
}

void populate(void* block, std::size_t bytes) {
#if defined(__linux__) && defined(MADV_POPULATE_WRITE)
    // The pages the block touches: its first and last may hold other blocks
    // too, which populating leaves as they are.
    const auto page = static_cast<std::uintptr_t>(::sysconf(_SC_PAGESIZE));
    const std::uintptr_t start = reinterpret_cast<std::uintptr_t>(block) / page * page;
    const std::uintptr_t end = (reinterpret_cast<std::uintptr_t>(block) + bytes + page - 1) / page * page;
    ::madvise(reinterpret_cast<void*>(start), end - start, MADV_POPULATE_WRITE);  // advice: faults as they come if it fails
#else
    (void)block, (void)bytes;
#endif
}

}  // namespace

void* allocateLarge(std::size_t bytes) {
    if (populated(bytes)) {
        void* block = ::operator new(bytes);
        populate(block, bytes);
        return block;
    }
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
