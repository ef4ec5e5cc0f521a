#pragma once
#include <algorithm>
#include <condition_variable>
#include <cstddef>
#include <mutex>
#include <stop_token>
#include <thread>

namespace raycast {

// Faults in, on a thread of its own, the pages that one writer is about to
// fill in a block, ahead of it: where the host takes freed memory back, the
// first touch of fresh memory costs about 1 ms a MiB, which a serial writer
// (the OBJ parser) would pay itself while the other cores idle. The warmer
// keeps at most kAhead bytes beyond what the writer reports, never past the
// block's capacity. Populating never changes what memory holds, so a page the
// writer reaches first, or a block freed meanwhile, comes to no harm (the
// advice then does nothing, or fails).
class PageWarmer {
public:
    static constexpr std::size_t kAhead = std::size_t{2} << 20;

    // A thread only when `enabled` (and the system can start one); follow()
    // is then a few stores a call, else nothing.
    explicit PageWarmer(bool enabled);
    ~PageWarmer() = default;  // the thread is stopped and joined first (declared last)
    PageWarmer(const PageWarmer&) = delete;
    PageWarmer& operator=(const PageWarmer&) = delete;

    // The writer has filled `written` of the `capacity` bytes from `block`.
    void follow(const void* block, std::size_t written, std::size_t capacity);

private:
    struct Front {
        const char* block = nullptr;
        std::size_t written = 0, capacity = 0;
        std::size_t goal() const { return std::min(capacity, written + kAhead); }
    };
    void run(const std::stop_token& stop);

    std::mutex mutex_;
    std::condition_variable_any moved_;
    Front front_;
    std::jthread thread_;
};

}  // namespace raycast
