#pragma once
// The one family of SIMD values: N values of a type side by side, by the
// GCC/Clang vector extension (no intrinsics headers; the compiler emits
// AVX-512, AVX2, SSE, NEON or scalar code alike). Code written once for a
// Real (one ray) and for lanes of Reals computes the very same bits lane by
// lane. The target's register width is the root of every other width: the
// packet of rays (ray_packet.h) holds a float lane per ray of one register.
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <type_traits>
#include <utility>

#include "raycast/core/real.h"

namespace raycast {

// The bytes of one vector register of the target.
#if defined(__AVX512F__)
constexpr int kVectorBytes = 64;
#elif defined(__AVX2__)
constexpr int kVectorBytes = 32;
#else
constexpr int kVectorBytes = 16;
#endif

template <typename T, int N>
struct LaneVector {
    typedef T type __attribute__((vector_size(sizeof(T) * N)));
};
// N lanes of T (N a power of two); a comparison of two gives lanes of all
// ones or zero, of the integer type of T's size.
template <typename T, int N>
using Lanes = typename LaneVector<T, N>::type;

// A register of Reals, and the floats and masks that go with them.
constexpr int kRealLanes = kVectorBytes / sizeof(Real);
using RealLanes = Lanes<Real, kRealLanes>;
using FloatLanes = Lanes<float, kRealLanes>;
// A comparison's result: all ones or zero per lane (bool for one Real).
using MaskLanes = decltype(RealLanes{} < RealLanes{});

inline float toFloat(Real x) { return static_cast<float>(x); }
inline FloatLanes toFloat(RealLanes x) { return __builtin_convertvector(x, FloatLanes); }
inline Real toReal(float x) { return x; }
inline RealLanes toReal(FloatLanes x) { return __builtin_convertvector(x, RealLanes); }
// A Real's sign bit, in a lane of MaskLanes.
constexpr auto kRealSignBit = static_cast<decltype(MaskLanes{}[0])>(1) << (8 * sizeof(Real) - 1);
// |x|, by clearing the sign bit as std::abs does.
inline Real magnitudeOf(Real x) { return std::abs(x); }
inline RealLanes magnitudeOf(RealLanes x) {
    return reinterpret_cast<RealLanes>(reinterpret_cast<MaskLanes>(x) & ~kRealSignBit);
}
// The larger, as std::max: `a` unless a < b.
inline Real larger(Real a, Real b) { return a < b ? b : a; }
inline RealLanes larger(RealLanes a, RealLanes b) { return a < b ? b : a; }
// The largest of three magnitudes (R = Real or RealLanes).
template <typename R>
inline R largestMagnitude(R x, R y, R z) {
    return larger(larger(magnitudeOf(x), magnitudeOf(y)), magnitudeOf(z));
}
// The square root, lane by lane (the loop becomes one instruction).
inline Real squareRootOf(Real x) { return std::sqrt(x); }
inline RealLanes squareRootOf(RealLanes x) {
    RealLanes r;
    for (int l = 0; l < kRealLanes; ++l) r[l] = std::sqrt(x[l]);
    return r;
}
// |x| with the sign of s, as std::copysign.
inline Real withSignOf(Real x, Real s) { return std::copysign(x, s); }
inline RealLanes withSignOf(RealLanes x, RealLanes s) {
    return reinterpret_cast<RealLanes>((reinterpret_cast<MaskLanes>(x) & ~kRealSignBit) |
                                       (reinterpret_cast<MaskLanes>(s) & kRealSignBit));
}
// The lanes whose lane l is laneValue(l), put together in registers: a
// register written a lane at a time in memory and then read whole waits
// for each of those stores (store forwarding fails on the wider load).
template <typename LaneValue, std::size_t... I>
RealLanes lanesOf(const LaneValue& laneValue, std::index_sequence<I...>) {
    return RealLanes{laneValue(static_cast<int>(I))...};
}
template <typename LaneValue>
RealLanes lanesOf(const LaneValue& laneValue) {
    return lanesOf(laneValue, std::make_index_sequence<kRealLanes>{});
}

// Lane selection: `yes` where the flag is set.
inline Real select(bool flag, Real yes, Real no) { return flag ? yes : no; }
inline RealLanes select(MaskLanes flag, RealLanes yes, RealLanes no) { return flag ? yes : no; }
// Bit l set when lane l of `flag` (a comparison's result, lanes all ones or
// zero) is set, for any mask vector: one instruction where the target has it
// (vpmovq2m / vpmovd2m, folded into the compare that made the flag;
// vmovmskpd / vmovmskps / movmskps), else lane by lane. (A template, so that
// the builtins for other widths are never instantiated.)
template <typename Mask>
inline unsigned laneBitsOf(const Mask& flag) {
    constexpr std::size_t kBytes = sizeof(Mask), kLane = sizeof(flag[0]);
#if defined(__AVX512DQ__)
    if constexpr (kBytes == 64 && kLane == 8) {
        using Int64s = long long __attribute__((vector_size(64)));
        return __builtin_ia32_cvtq2mask512(reinterpret_cast<Int64s>(flag));
    } else if constexpr (kBytes == 64 && kLane == 4) {
        using Int32s = int __attribute__((vector_size(64)));
        return __builtin_ia32_cvtd2mask512(reinterpret_cast<Int32s>(flag));
    }
#endif
#if defined(__AVX__)
    if constexpr (kBytes == 32 && kLane == 8) {
        using Doubles = double __attribute__((vector_size(32)));
        return __builtin_ia32_movmskpd256(reinterpret_cast<Doubles>(flag));
    } else if constexpr (kBytes == 32 && kLane == 4) {
        using Floats = float __attribute__((vector_size(32)));
        return __builtin_ia32_movmskps256(reinterpret_cast<Floats>(flag));
    }
#endif
#if defined(__SSE__)
    if constexpr (kBytes == 16 && kLane == 4) {
        using Floats = float __attribute__((vector_size(16)));
        return static_cast<unsigned>(__builtin_ia32_movmskps(reinterpret_cast<Floats>(flag)));
    }
#endif
    unsigned bits = 0;
    for (std::size_t l = 0; l < kBytes / kLane; ++l) bits |= (flag[l] ? 1u : 0u) << l;
    return bits;
}
// Which lanes a flag sets, as bits (bit 0 for one Real).
inline unsigned laneBitsOf(bool flag) { return flag ? 1u : 0u; }
// The converse: a flag (bool, or a mask vector) set in the lanes of `bits`.
template <typename Mask>
inline Mask laneFlagsOf(unsigned bits) {
    if constexpr (std::is_same_v<Mask, bool>) {
        return (bits & 1u) != 0;
    } else {
        Mask flags{};
        for (std::size_t l = 0; l < sizeof(Mask) / sizeof(flags[0]); ++l) flags[l] = (bits >> l) & 1u ? -1 : 0;
        return flags;
    }
}
inline bool noLane(bool flag) { return !flag; }
inline bool noLane(MaskLanes flag) { return laneBitsOf(flag) == 0; }

}  // namespace raycast
