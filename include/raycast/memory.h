#pragma once
#include <cstddef>
#include <vector>

namespace raycast {

// Asks the kernel to back [data, data + bytes) with huge pages where it can
// (Linux's transparent huge pages in "madvise" mode; nothing elsewhere). On a
// virtual machine a page fault costs microseconds: a mesh of millions of
// triangles touches hundreds of megabytes, and 2 MiB pages make 512 times
// fewer faults. Call it before the memory is first written.
void adviseHugePages(const void* data, std::size_t bytes);

// Reserves room for `count` elements, advised as above.
template <typename T, typename Allocator>
void reserveLarge(std::vector<T, Allocator>& v, std::size_t count) {
    v.reserve(count);
    adviseHugePages(v.data(), v.capacity() * sizeof(T));
}

}  // namespace raycast
