#include "raycast/io/signal_cleanup.h"

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstring>
#include <vector>

#include "raycast/core/error.h"

namespace raycast {

namespace {

// A handler may call only async-signal-safe functions (unlink, sigaction,
// raise): the paths sit in fixed buffers, each behind a flag that is set only
// once its buffer is complete.
constexpr int kSlots = 8;
constexpr std::size_t kPathBytes = 4096;
char paths[kSlots][kPathBytes];
volatile std::sig_atomic_t inUse[kSlots];
struct sigaction previous[NSIG];

bool isFault(int signal) { return signal == SIGSEGV || signal == SIGBUS || signal == SIGILL || signal == SIGFPE; }

extern "C" void removeAndPassOn(int signal, siginfo_t* info, void*) {
    for (int k = 0; k < kSlots; ++k)
        if (inUse[k]) ::unlink(paths[k]);
    ::sigaction(signal, &previous[signal], nullptr);
    // A fault the kernel raised comes back when the instruction runs again,
    // now to the previous action (a sanitizer's report, or the core dump).
    if (isFault(signal) && info && info->si_code > 0) return;
    ::raise(signal);
}

// The signals whose default action ends the process (signal(7)), but for
// SIGKILL and SIGSTOP, which cannot be caught, and SIGPIPE and SIGXFSZ.
std::vector<int> terminatingSignals() {
    std::vector<int> signals = {SIGHUP,  SIGINT,  SIGQUIT, SIGILL,    SIGTRAP, SIGABRT, SIGBUS,
                                SIGFPE,  SIGUSR1, SIGSEGV, SIGUSR2,   SIGALRM, SIGTERM, SIGXCPU,
                                SIGVTALRM, SIGPROF, SIGSYS};
#ifdef SIGSTKFLT
    signals.push_back(SIGSTKFLT);
#endif
#ifdef SIGPOLL
    signals.push_back(SIGPOLL);
#endif
#ifdef SIGPWR
    signals.push_back(SIGPWR);
#endif
#ifdef SIGRTMIN
    for (int s = SIGRTMIN; s <= SIGRTMAX; ++s) signals.push_back(s);
#endif
    return signals;
}

}  // namespace

void installSignalCleanup() {
    std::signal(SIGPIPE, SIG_IGN);
    std::signal(SIGXFSZ, SIG_IGN);
    struct sigaction action {};
    action.sa_sigaction = removeAndPassOn;
    action.sa_flags = SA_SIGINFO;
    sigfillset(&action.sa_mask);
    // One call a signal installs the handler and keeps what it replaces (a
    // testcase's whole run is some 5 ms, and 50 signals' worth of system
    // calls counts); an ignored signal (nohup's SIGHUP) gets its SIG_IGN back.
    for (const int s : terminatingSignals())
        if (::sigaction(s, &action, &previous[s]) == 0 && previous[s].sa_handler == SIG_IGN)
            ::sigaction(s, &previous[s], nullptr);
}

WatchedTemporary::WatchedTemporary(const std::string& path) : slot_(-1) {
    if (path.size() >= kPathBytes) throw IoError("path too long for a temporary file: '" + path + "'");
    for (int k = 0; k < kSlots && slot_ < 0; ++k)
        if (!inUse[k]) slot_ = k;
    if (slot_ < 0) throw IoError("too many temporary files at once");
    std::memcpy(paths[slot_], path.c_str(), path.size() + 1);
    std::atomic_signal_fence(std::memory_order_seq_cst);
    inUse[slot_] = 1;
}

void WatchedTemporary::release() {
    if (slot_ >= 0) inUse[slot_] = 0;
    slot_ = -1;
}

WatchedTemporary::~WatchedTemporary() { release(); }

}  // namespace raycast
