#pragma once
// pow(base, exponent) for the specular lobe, a register of lanes at a time,
// with pow's very bits.
//
// The library's pow is a call a lane, and was the largest part of a light's
// cost. For the exponents scenes use (a whole shininess, 1 to kMostExponent)
// and a positive base (a cosine), base^n is computed instead by squaring in
// double-double arithmetic, each product of high parts split exactly by a
// fused multiply-add (Dekker's product; Muller et al., "Handbook of
// Floating-Point Arithmetic", 2nd ed., 4.4 and 14.3). The terms it leaves out
// are below n^2 2^-104 of the result (a low part holds at most m 2^-52 of a
// power base^m, and the squarings double earlier errors): 2^-80 at
// kMostExponent, some 2^-28 of an ulp. So where the low part of the sum lies
// within kSafeTie of an ulp of its high part (and the high part is no power
// of two, so that an ulp is the spacing on both sides), the exact power lies
// that close to the high part, and every other double at least 1 - kSafeTie
// ulp from it: a pow within that (glibc documents 0.54 ulp for its pow)
// returns the high part. Every other lane (a tie too close to call, another
// exponent or base, a power of two, a result near underflow or past
// overflow) calls pow itself; so do the float build and targets without FMA.

#include <bit>
#include <cmath>
#include <cstdint>
#include <type_traits>

#include "raycast/core/lanes.h"

namespace raycast {

namespace power_detail {

#if defined(__FMA__) || defined(__aarch64__)
inline constexpr bool kFused = std::is_same_v<Real, double>;
#else
inline constexpr bool kFused = false;
#endif

// How far from its high part (in ulps) the exact power may lie and still be
// taken: the library's pow may err by less than 1 - kSafeTie ulp.
inline constexpr double kSafeTie = 0.45;
// The largest exponent squared here (the error bound above grows as n^2).
inline constexpr double kMostExponent = 4096;
// Results below this may have lost bits of low parts to underflow (every
// power the squaring passes through is at least the result's, for a base
// below 1, or at least 1).
inline constexpr double kLeastPower = 0x1p-900;

inline Real fused(Real a, Real b, Real c) { return std::fma(a, b, c); }
inline RealLanes fused(RealLanes a, RealLanes b, RealLanes c) {
    RealLanes r;
    for (int l = 0; l < kRealLanes; ++l) r[l] = std::fma(a[l], b[l], c[l]);
    return r;
}

// The integers of a Real's width, one per lane.
template <typename T>
using Integers = std::conditional_t<std::is_same_v<T, Real>, std::int64_t, MaskLanes>;
// Adding 2^52 rounds a Real in [0, 2^51] to a whole number and leaves that
// number in the low bits of the sum (no conversion instruction is needed,
// which AVX2 lacks for 64-bit integers).
inline constexpr double kWholeShift = 0x1p52;
inline void setPower(Real& to, int, Real base, Real exponent) { to = std::pow(base, exponent); }
inline void setPower(RealLanes& to, int l, RealLanes base, RealLanes exponent) {
    to[l] = std::pow(base[l], exponent[l]);
}

// hi + lo, lo much smaller than hi.
template <typename T>
struct Pair {
    T hi, lo;
};

// a * b, hi the product of the high parts and lo the rest (not normalized:
// the low parts grow as the products chain). Left out: the product of the
// low parts, and two roundings in lo (Dekker's product with FMA).
template <typename T>
[[gnu::always_inline]] inline Pair<T> product(const Pair<T>& a, const Pair<T>& b) {
    const T hi = a.hi * b.hi;
    const T error = fused(a.hi, b.hi, -hi);  // exact: hi + error = a.hi * b.hi
    return {hi, error + fused(a.lo, b.hi, a.hi * b.lo)};
}

// base^n for whole n >= 0 (lanes of n = 0 give 1), right to left by bits,
// normalized at the end: hi is the sum rounded, lo what it left.
template <typename T>
[[gnu::always_inline]] inline Pair<T> wholePower(const T& base, Integers<T> n) {
    Pair<T> result{T{} + 1, T{}}, square{base, T{}};
    for (;;) {
        const auto odd = (n & 1) != 0;
        if (laneBitsOf(odd) != 0) {
            const Pair<T> p = product(result, square);
            result = {odd ? p.hi : result.hi, odd ? p.lo : result.lo};
        }
        n >>= 1;
        if (laneBitsOf(n != 0) == 0) break;
        square = product(square, square);
    }
    const T hi = result.hi + result.lo;
    return {hi, result.lo - (hi - result.hi)};
}

}  // namespace power_detail

// pow(base, exponent) in the lanes of `lanes` (bit l for lane l), 0
// elsewhere; the same bits as std::pow (see above).
template <typename T>
T powerIn(unsigned lanes, const T& base, const T& exponent) {
    namespace d = power_detail;
    T power{};
    if (lanes == 0) return power;
    if constexpr (d::kFused) {
        using Flag = decltype(T{} < T{});
        using Int = d::Integers<T>;
        const T shifted = exponent + d::kWholeShift;
        const Flag whole = Flag((exponent >= 1) & (exponent <= d::kMostExponent) & (base > 0) &
                                (shifted - d::kWholeShift == exponent));
        // n in the whole lanes, 0 in the others (whose bits, subtracted,
        // could overflow).
        const T wholeShifted = whole ? shifted : T{} + d::kWholeShift;
        const Int n = std::bit_cast<Int>(wholeShifted) - std::bit_cast<std::int64_t>(d::kWholeShift);
        const d::Pair<T> p = d::wholePower(base, n);
        const Int bits = std::bit_cast<Int>(p.hi);
        const T ulp = std::bit_cast<T>(bits & 0x7ff0000000000000) * 0x1p-52;
        const Flag taken = Flag(laneFlagsOf<Flag>(lanes) & whole & ((bits & 0x000fffffffffffff) != 0) &
                                (p.hi >= d::kLeastPower) & (magnitudeOf(p.lo) <= d::kSafeTie * ulp));
        power = taken ? p.hi : T{};
        lanes &= ~laneBitsOf(taken);
    }
    for (; lanes != 0; lanes &= lanes - 1) d::setPower(power, std::countr_zero(lanes), base, exponent);
    return power;
}

}  // namespace raycast
