#pragma once
#include <exception>
#include <system_error>
#include <thread>
#include <vector>

namespace raycast {

// Where the tasks of one runOnThreads call run. kAnywhere: where the system
// puts them (tasks that start runOnThreads of their own need that: their
// threads would inherit one CPU). kOwnCpus, the default, for tasks that
// start none (the renderer's blocks, the builds' and the bins' chunks):
// task k on the k-th CPU the calling thread may use, when the tasks are exactly as many as
// those CPUs, so that no two of them wait for one CPU while another idles,
// as they were seen to for tens of milliseconds (a system may put a new
// thread beside its creator and move it only later); with fewer tasks than
// CPUs (other processes may be running beside this one) or more, anywhere.
// The calling thread gets back the CPUs it had when the tasks are done
// (threads.cpp).
enum class Spread { kAnywhere, kOwnCpus };

class CpuPlacement {
public:
    CpuPlacement(int tasks, Spread spread);
    ~CpuPlacement();
    CpuPlacement(const CpuPlacement&) = delete;
    CpuPlacement& operator=(const CpuPlacement&) = delete;

    // Moves the calling thread to task k's CPU (nothing if none is set).
    void place(int task) const;

private:
    std::vector<int> cpus_;       // the CPUs of tasks 0, 1, ...; empty: no placement
    std::vector<int> callerCpus_;  // the calling thread's CPUs before
};

// Runs task(0) .. task(count - 1): task 0 on the calling thread, the others
// on threads of their own where the system can start them, placed by
// `spread` (CpuPlacement). A task whose
// thread cannot be started (EAGAIN: a process or memory limit) runs on the
// calling thread after task 0, so a run under tight limits is slower, never
// aborted; callers give tasks that do not depend on running side by side.
// Each helper thread holds its own copy of `task`. What a task throws (an
// InputError, std::bad_alloc) is thrown on the calling thread once every
// task has ended: task 0's first, else the lowest-numbered helper's; an
// exception left on a helper thread would end the process.
template <typename Task>
void runOnThreads(int count, const Task& task, Spread spread = Spread::kOwnCpus) {
    const CpuPlacement placement(count, spread);
    std::vector<std::exception_ptr> failures(count > 1 ? static_cast<std::size_t>(count) : 0);
    {
        std::vector<std::jthread> helpers;  // joined at the block's end, and when a task throws
        helpers.reserve(count > 1 ? static_cast<std::size_t>(count - 1) : 0);
        int next = 1;
        for (; next < count; ++next) {
            try {
                helpers.emplace_back(
                    [&placement, &failures](const Task& own, int k) {
                        try {
                            placement.place(k);
                            own(k);
                        } catch (...) {
                            failures[static_cast<std::size_t>(k)] = std::current_exception();
                        }
                    },
                    task, next);
            } catch (const std::system_error&) {
                break;
            }
        }
        placement.place(0);
        task(0);
        for (; next < count; ++next) task(next);
    }
    for (const std::exception_ptr& failure : failures)
        if (failure) std::rethrow_exception(failure);
}

}  // namespace raycast
