#pragma once
#include <system_error>
#include <thread>
#include <vector>

namespace raycast {

// Runs task(0) .. task(count - 1): task 0 on the calling thread, the others
// on threads of their own where the system can start them. A task whose
// thread cannot be started (EAGAIN: a process or memory limit) runs on the
// calling thread after task 0, so a run under tight limits is slower, never
// aborted; callers give tasks that do not depend on running side by side.
// Each helper thread holds its own copy of `task`.
template <typename Task>
void runOnThreads(int count, const Task& task) {
    std::vector<std::jthread> helpers;  // joined on return, and when a task throws
    helpers.reserve(count > 1 ? static_cast<std::size_t>(count - 1) : 0);
    int next = 1;
    for (; next < count; ++next) {
        try {
            helpers.emplace_back(task, next);
        } catch (const std::system_error&) {
            break;
        }
    }
    task(0);
    for (; next < count; ++next) task(next);
}

}  // namespace raycast
