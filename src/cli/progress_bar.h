#pragma once
#include <chrono>
#include <cstdio>
#include <string>

namespace raycast::cli {

// A bar on a terminal's stderr, shown only once a render has run a second.
class ProgressBar {
public:
    using Clock = std::chrono::steady_clock;
    ProgressBar() : start_(Clock::now()) {}
    void update(double done) {
        const double elapsed = std::chrono::duration<double>(Clock::now() - start_).count();
        if (elapsed < 1 || (done >= 1 && !shown_)) return;
        shown_ = true;
        constexpr int kWidth = 40;
        const int filled = static_cast<int>(done * kWidth);
        const double remaining = done > 0 ? elapsed * (1 - done) / done : 0;
        std::fprintf(stderr, "\r[%s%s] %3d%%  %.0f s left ", std::string(filled, '#').c_str(),
                     std::string(kWidth - filled, ' ').c_str(), static_cast<int>(done * 100), remaining);
        if (done >= 1) std::fputc('\n', stderr);
        std::fflush(stderr);
    }

private:
    Clock::time_point start_;
    bool shown_ = false;
};

}  // namespace raycast::cli
