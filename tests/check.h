#pragma once
// A minimal test harness (the project uses nothing beyond the standard
// library): TEST(name) { CHECK(...); } and a main() that runs them all.
#include <cmath>
#include <functional>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

namespace check {

struct Case {
    const char* name;
    std::function<void()> body;
};

inline std::vector<Case>& cases() {
    static std::vector<Case> all;
    return all;
}

inline int& failures() {
    static int count = 0;
    return count;
}

struct Register {
    Register(const char* name, std::function<void()> body) { cases().push_back({name, std::move(body)}); }
};

inline void fail(const char* file, int line, const std::string& what) {
    ++failures();
    std::cerr << file << ":" << line << ": check failed: " << what << '\n';
}

}  // namespace check

#define CHECK_CONCAT2(a, b) a##b
#define CHECK_CONCAT(a, b) CHECK_CONCAT2(a, b)
#define TEST(name)                                                        \
    static void name();                                                   \
    static const check::Register CHECK_CONCAT(register_, name)(#name, name); \
    static void name()

#define CHECK(cond)                                                 \
    do {                                                            \
        if (!(cond)) check::fail(__FILE__, __LINE__, #cond);        \
    } while (0)

#define CHECK_EQ(a, b)                                                                      \
    do {                                                                                    \
        const auto& check_a = (a);                                                          \
        const auto& check_b = (b);                                                          \
        if (!(check_a == check_b)) {                                                        \
            std::ostringstream check_out;                                                   \
            check_out << #a " == " #b " (" << check_a << " vs " << check_b << ")";          \
            check::fail(__FILE__, __LINE__, check_out.str());                               \
        }                                                                                   \
    } while (0)

#define CHECK_NEAR(a, b, tolerance)                                                           \
    do {                                                                                      \
        const double check_a = (a), check_b = (b);                                            \
        if (!(std::abs(check_a - check_b) <= (tolerance))) {                                  \
            std::ostringstream check_out;                                                     \
            check_out.precision(17);                                                          \
            check_out << #a " ~ " #b " (" << check_a << " vs " << check_b << ", tolerance "   \
                      << (tolerance) << ")";                                                  \
            check::fail(__FILE__, __LINE__, check_out.str());                                 \
        }                                                                                     \
    } while (0)

// Checks that `expr` throws an exception of `Type` whose what() contains `text`.
#define CHECK_THROWS(expr, Type, text)                                                             \
    do {                                                                                           \
        bool check_thrown = false;                                                                 \
        try {                                                                                      \
            (void)(expr);                                                                          \
        } catch (const Type& e) {                                                                  \
            check_thrown = true;                                                                   \
            if (std::string(e.what()).find(text) == std::string::npos)                             \
                check::fail(__FILE__, __LINE__,                                                    \
                            std::string(#expr " threw '") + e.what() + "', expected '" + (text) + "'"); \
        }                                                                                          \
        if (!check_thrown) check::fail(__FILE__, __LINE__, #expr " did not throw " #Type);         \
    } while (0)

#define CHECK_MAIN()                                                             \
    int main() {                                                                 \
        for (const auto& c : check::cases()) {                                   \
            const int before = check::failures();                                \
            c.body();                                                            \
            std::cout << (check::failures() == before ? "ok   " : "FAIL ") << c.name << '\n'; \
        }                                                                        \
        std::cout << check::cases().size() << " tests, " << check::failures() << " failed checks\n"; \
        return check::failures() == 0 && !check::cases().empty() ? 0 : 1;       \
    }
