#pragma once
#include <cstddef>
#include <limits>
#include <memory>
#include <new>
#include <span>
#include <string>
#include <type_traits>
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

// A fixed number of Ts in large-block memory, left uninitialized: for arrays
// that their maker writes whole before anything reads them, in chunks on all
// threads. A value-initialized vector would first fault every page in on one
// thread (on a virtual machine whose host takes freed memory back, about 1 ms
// a MiB) and write it twice. T must need no constructor or destructor.
template <typename T>
class LargeArray {
    static_assert(std::is_trivially_copyable_v<T> && std::is_trivially_destructible_v<T>);

public:
    LargeArray() = default;
    explicit LargeArray(std::size_t count) : block_(allocate(count), Free{count}) {}
    // A moved-from array is empty.
    LargeArray(LargeArray&& other) noexcept : block_(std::move(other.block_)) { other.block_.get_deleter().count = 0; }
    LargeArray& operator=(LargeArray&& other) noexcept {
        if (this != &other) {
            block_ = std::move(other.block_);
            other.block_.get_deleter().count = 0;
        }
        return *this;
    }

    std::size_t size() const { return block_.get_deleter().count; }
    T* data() { return block_.get(); }
    const T* data() const { return block_.get(); }
    T& operator[](std::size_t i) { return block_[i]; }
    const T& operator[](std::size_t i) const { return block_[i]; }
    T* begin() { return data(); }
    T* end() { return data() + size(); }
    const T* begin() const { return data(); }
    const T* end() const { return data() + size(); }
    std::span<T> span() { return {data(), size()}; }
    std::span<const T> span() const { return {data(), size()}; }

private:
    struct Free {
        std::size_t count = 0;
        void operator()(T* block) const noexcept { freeLarge(block, count * sizeof(T)); }
    };
    static T* allocate(std::size_t count) {
        if (count == 0) return nullptr;
        if (count > std::numeric_limits<std::size_t>::max() / sizeof(T)) throw std::bad_array_new_length();
        return static_cast<T*>(allocateLarge(count * sizeof(T)));
    }
    std::unique_ptr<T[], Free> block_;
};
using LargeString = std::basic_string<char, std::char_traits<char>, LargeAllocator<char>>;

}  // namespace raycast
