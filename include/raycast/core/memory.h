#pragma once
#include <cstddef>
#include <limits>
#include <new>
#include <string>
#include <vector>

namespace raycast {

// Memory for large buffers (meshes, trees, images), in whole 2 MiB huge pages.
// On a virtual machine the first touch of a 4 KiB page costs some 10 us, so a
// mesh of millions of triangles, or one frame's image, would spend more time
// faulting pages in than computing. Blocks of 1 MiB and more are therefore
// 2 MiB-aligned, rounded up to whole huge pages and advised as such (Linux's
// transparent huge pages in "madvise" mode); blocks from 64 KiB have their
// pages populated on arrival, one system call for all their faults; smaller
// ones, and other systems, get plain operator new. Throws std::bad_alloc.
void* allocateLarge(std::size_t bytes);
void freeLarge(void* block, std::size_t bytes) noexcept;

template <typename T>
struct LargeAllocator {
    using value_type = T;
    LargeAllocator() = default;
    template <typename U>
    LargeAllocator(const LargeAllocator<U>&) noexcept {}
    T* allocate(std::size_t n) {
        if (n > std::numeric_limits<std::size_t>::max() / sizeof(T)) throw std::bad_array_new_length();
        return static_cast<T*>(allocateLarge(n * sizeof(T)));
    }
    void deallocate(T* block, std::size_t n) noexcept { freeLarge(block, n * sizeof(T)); }
    template <typename U>
    bool operator==(const LargeAllocator<U>&) const noexcept {
        return true;
    }
};

template <typename T>
using LargeVector = std::vector<T, LargeAllocator<T>>;
using LargeString = std::basic_string<char, std::char_traits<char>, LargeAllocator<char>>;

}  // namespace raycast
