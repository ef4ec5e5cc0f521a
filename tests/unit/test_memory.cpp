// Large blocks (core/memory.h): every size class keeps what is written to
// it, and the mid-sized ones arrive with their pages already in memory.
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <utility>
#include <vector>

#include "check.h"
#include "raycast/core/memory.h"

#if defined(__linux__)
#include <sys/mman.h>
#include <unistd.h>
#endif

using namespace raycast;

namespace {

// Sizes on both sides of each class's bounds (plain, populated, huge pages).
const std::vector<std::size_t> kSizes = {
    1, 4095, (std::size_t{64} << 10) - 1, std::size_t{64} << 10, 300000, (std::size_t{1} << 20) - 1,
    std::size_t{1} << 20, std::size_t{3} << 20};

std::uint8_t patternAt(std::size_t i, std::size_t size) { return static_cast<std::uint8_t>(i * 31 + size); }

}  // namespace

#if defined(__linux__) && defined(MADV_POPULATE_WRITE)
// Whether this kernel populates pages on request (Linux 5.14 on): older ones
// refuse the advice, and the blocks are then faulted in as they are touched.
bool kernelPopulates() {
    const std::size_t page = static_cast<std::size_t>(::sysconf(_SC_PAGESIZE));
    void* probe = ::mmap(nullptr, page, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (probe == MAP_FAILED) return false;
    const bool populates = ::madvise(probe, page, MADV_POPULATE_WRITE) == 0;
    ::munmap(probe, page);
    return populates;
}

TEST(mid_sized_blocks_arrive_with_every_page_in_memory) {
    // A fresh 4 KiB page costs a fault at its first touch; these blocks are
    // faulted in by the allocation, all at once. (First in the file, largest
    // first: a plain malloc would map the largest afresh, its pages out.)
    if (!kernelPopulates()) {
        std::printf("skipped: this kernel does not populate pages on request\n");
        return;
    }
    const std::size_t page = static_cast<std::size_t>(::sysconf(_SC_PAGESIZE));
    for (const std::size_t size : {(std::size_t{1} << 20) - 1, std::size_t{200000}, std::size_t{64} << 10}) {
        void* block = allocateLarge(size);
        const std::uintptr_t start = reinterpret_cast<std::uintptr_t>(block) / page * page;
        const std::size_t pages = (reinterpret_cast<std::uintptr_t>(block) + size - start + page - 1) / page;
        std::vector<unsigned char> resident(pages);
        CHECK_EQ(::mincore(reinterpret_cast<void*>(start), pages * page, resident.data()), 0);
        std::size_t in = 0;
        for (const unsigned char r : resident) in += r & 1u;
        CHECK_EQ(in, pages);
        freeLarge(block, size);
    }
}
#endif

TEST(blocks_of_every_size_class_keep_their_bytes_as_they_grow_and_shrink) {
    for (const std::size_t size : kSizes) {
        LargeVector<std::uint8_t> block(size);
        for (std::size_t i = 0; i < size; ++i) block[i] = patternAt(i, size);
        // Growing and shrinking moves the bytes into blocks of other classes.
        for (const std::size_t other : kSizes) {
            LargeVector<std::uint8_t> moved = block;
            moved.resize(other);
            moved.shrink_to_fit();
            bool same = true;
            for (std::size_t i = 0; i < std::min(size, other); ++i) same = same && moved[i] == patternAt(i, size);
            CHECK(same);
        }
    }
}

TEST(large_arrays_hold_what_is_written_and_move_whole) {
    for (const std::size_t size : kSizes) {
        LargeArray<std::uint8_t> array(size);
        CHECK_EQ(array.size(), size);
        for (std::size_t i = 0; i < size; ++i) array[i] = patternAt(i, size);
        const std::uint8_t* block = array.data();
        LargeArray<std::uint8_t> moved(std::move(array));
        CHECK(moved.data() == block);
        CHECK_EQ(array.size(), std::size_t{0});  // NOLINT(bugprone-use-after-move): a moved-from array is empty
        CHECK(array.begin() == array.end());
        LargeArray<std::uint8_t> assigned;
        assigned = std::move(moved);
        CHECK_EQ(assigned.size(), size);
        CHECK_EQ(moved.size(), std::size_t{0});  // NOLINT(bugprone-use-after-move)
        bool same = true;
        for (std::size_t i = 0; i < size; ++i) same = same && assigned[i] == patternAt(i, size);
        CHECK(same);
        CHECK_EQ(assigned.span().size(), size);
    }
    const LargeArray<double> none(0);
    CHECK_EQ(none.size(), std::size_t{0});
    CHECK(none.data() == nullptr);
}

CHECK_MAIN()
