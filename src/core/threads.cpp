#include "raycast/core/threads.h"

#if defined(__linux__)
#include <pthread.h>
#include <sched.h>
#endif

namespace raycast {

#if defined(__linux__)
namespace {

std::vector<int> cpusOfThisThread() {
    cpu_set_t set;
    CPU_ZERO(&set);
    std::vector<int> cpus;
    if (pthread_getaffinity_np(pthread_self(), sizeof set, &set) != 0) return cpus;
    for (int c = 0; c < CPU_SETSIZE; ++c)
        if (CPU_ISSET(c, &set)) cpus.push_back(c);
    return cpus;
}

void pinThisThread(const std::vector<int>& cpus) {
    cpu_set_t set;
    CPU_ZERO(&set);
    for (const int c : cpus) CPU_SET(c, &set);
    pthread_setaffinity_np(pthread_self(), sizeof set, &set);  // advice: where it fails, the tasks run anywhere
}

}  // namespace

CpuPlacement::CpuPlacement(int tasks, Spread spread) {
    if (spread == Spread::kAnywhere || tasks < 2) return;
    callerCpus_ = cpusOfThisThread();
    if (static_cast<int>(callerCpus_.size()) == tasks) cpus_ = callerCpus_;
}

CpuPlacement::~CpuPlacement() {
    if (!cpus_.empty()) pinThisThread(callerCpus_);
}

void CpuPlacement::place(int task) const {
    if (!cpus_.empty()) pinThisThread({cpus_[static_cast<std::size_t>(task)]});
}
#else
CpuPlacement::CpuPlacement(int, Spread) {}
CpuPlacement::~CpuPlacement() = default;
void CpuPlacement::place(int) const {}
#endif

}  // namespace raycast
