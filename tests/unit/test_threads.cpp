// runOnThreads (core/threads.h): every task runs once, and Spread::kOwnCpus
// gives each task a CPU of its own exactly when the tasks are as many as
// the calling thread's CPUs, and hands the caller its own CPUs back.
#include <atomic>
#include <cstdio>
#include <mutex>
#include <vector>

#include "check.h"
#include "raycast/core/threads.h"

#if defined(__linux__)
#include <pthread.h>
#include <sched.h>
#endif

using namespace raycast;

namespace {

// The CPUs the calling thread may use, read with sched_getaffinity (pid 0:
// this thread), not the library's own call (empty where unknown).
std::vector<int> cpusOfThisThread() {
    std::vector<int> cpus;
#if defined(__linux__)
    cpu_set_t set;
    if (sched_getaffinity(0, sizeof set, &set) == 0)
        for (int c = 0; c < CPU_SETSIZE; ++c) {
            if (CPU_ISSET(c, &set)) cpus.push_back(c);
        }
#endif
    return cpus;
}

}  // namespace

TEST(every_task_runs_once) {
    const std::vector<int> mine = cpusOfThisThread();
    for (const Spread spread : {Spread::kAnywhere, Spread::kOwnCpus})
        for (int count = 1; count <= 5; ++count) {
            std::vector<std::atomic<int>> runs(static_cast<std::size_t>(count));
            runOnThreads(count, [&](int k) { ++runs[static_cast<std::size_t>(k)]; }, spread);
            for (const auto& r : runs) CHECK_EQ(r.load(), 1);
            CHECK(cpusOfThisThread() == mine);  // the caller's CPUs back
        }
}

#if defined(__linux__)
namespace {

// Each task's CPUs, as the task sees them.
std::vector<std::vector<int>> cpusOfTasks(int count, Spread spread) {
    std::vector<std::vector<int>> seen(static_cast<std::size_t>(count));
    std::mutex m;
    runOnThreads(
        count,
        [&](int k) {
            const std::vector<int> cpus = cpusOfThisThread();
            const std::lock_guard lock(m);
            seen[static_cast<std::size_t>(k)] = cpus;
        },
        spread);
    return seen;
}

}  // namespace

TEST(own_cpus_when_the_tasks_are_as_many_as_the_cpus) {
    const std::vector<int> mine = cpusOfThisThread();
    const int n = static_cast<int>(mine.size());
    if (n < 2) {
        std::printf("skipped: this thread may use %d CPU\n", n);
        return;
    }
    const std::vector<std::vector<int>> seen = cpusOfTasks(n, Spread::kOwnCpus);
    for (int k = 0; k < n; ++k) CHECK(seen[static_cast<std::size_t>(k)] == std::vector<int>{mine[static_cast<std::size_t>(k)]});
    CHECK(cpusOfThisThread() == mine);  // the caller's CPUs back
}

TEST(anywhere_with_other_counts_or_when_asked) {
    const std::vector<int> mine = cpusOfThisThread();
    const int n = static_cast<int>(mine.size());
    for (const int count : {n - 1, n + 1})
        if (count >= 2)
            for (const auto& cpus : cpusOfTasks(count, Spread::kOwnCpus)) CHECK(cpus == mine);
    for (const auto& cpus : cpusOfTasks(n, Spread::kAnywhere)) CHECK(cpus == mine);
    CHECK(cpusOfThisThread() == mine);
}
#endif

CHECK_MAIN()
