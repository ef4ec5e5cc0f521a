// runOnThreads (core/threads.h): every task runs once, and Spread::kOwnCpus
// gives each task a CPU of its own exactly when the tasks are as many as
// the calling thread's CPUs, and hands the caller its own CPUs back.
#include <atomic>
#include <cstdio>
#include <mutex>
#include <new>
#include <stdexcept>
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

// An exception of a task on a helper thread (an allocation failing in a
// tree's build) reaches the caller, as it would from task 0, and only after
// every task has run; with several, task 0's, else the lowest task's.
TEST(a_task_that_throws_throws_on_the_calling_thread) {
    for (int count = 2; count <= 4; ++count)
        for (int thrower = 0; thrower < count; ++thrower) {
            std::vector<std::atomic<int>> runs(static_cast<std::size_t>(count));
            bool caught = false;
            try {
                runOnThreads(count, [&](int k) {
                    ++runs[static_cast<std::size_t>(k)];
                    if (k == thrower) throw std::bad_alloc();
                });
            } catch (const std::bad_alloc&) {
                caught = true;
            }
            CHECK(caught);
            if (thrower == 0) continue;  // then the tasks not yet started on this thread are not run
            for (const auto& r : runs) CHECK_EQ(r.load(), 1);
        }
    const auto throwFrom = [](int k) {
        if (k >= 1) throw std::runtime_error("task " + std::to_string(k));
    };
    CHECK_THROWS(runOnThreads(3, throwFrom), std::runtime_error, "task 1");
    const auto everyTask = [](int k) { throw std::runtime_error("task " + std::to_string(k)); };
    CHECK_THROWS(runOnThreads(3, everyTask), std::runtime_error, "task 0");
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
