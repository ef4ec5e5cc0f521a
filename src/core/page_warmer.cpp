#include "raycast/core/page_warmer.h"

#include <system_error>

#include "raycast/core/memory.h"

namespace raycast {

PageWarmer::PageWarmer(bool enabled) {
    if (!enabled) return;
    try {
        thread_ = std::jthread([this](const std::stop_token& stop) { run(stop); });
    } catch (const std::system_error&) {
        // No thread to be had (a process limit): the writer faults its pages in itself.
    }
}

void PageWarmer::follow(const void* block, std::size_t written, std::size_t capacity) {
    if (!thread_.joinable()) return;
    {
        const std::lock_guard lock(mutex_);
        front_ = {static_cast<const char*>(block), written, capacity};
    }
    moved_.notify_one();
}

void PageWarmer::run(const std::stop_token& stop) {
    // A huge page at a time, so that the writer's reports are heard between.
    constexpr std::size_t kStep = std::size_t{2} << 20;
    const char* block = nullptr;
    std::size_t warmed = 0;  // bytes of `block` known to be in memory
    std::unique_lock lock(mutex_);
    while (!stop.stop_requested()) {
        if (front_.block != block) block = front_.block, warmed = front_.written;
        warmed = std::max(warmed, front_.written);
        if (block == nullptr || warmed >= front_.goal()) {
            moved_.wait(lock, stop, [&] { return front_.block != block || front_.goal() > warmed; });
            continue;
        }
        const std::size_t bytes = std::min(front_.goal() - warmed, kStep);
        char* const at = const_cast<char*>(block) + warmed;
        lock.unlock();
        populatePages(at, bytes);
        lock.lock();
        warmed += bytes;
    }
}

}  // namespace raycast
