#pragma once
// Floating-point error bounds, after pbrt-v4 (Pharr, Jakob, Humphreys,
// "Physically Based Rendering", 4th ed., section 6.8): gamma(n) bounds the
// relative error of n chained roundings, and boxes are rounded outward when
// stored in lower precision, so that acceleration structures only ever cull
// what exact arithmetic would cull.

#include <cmath>
#include <limits>

#include "raycast/real.h"

namespace raycast {

inline constexpr Real gamma(int n) {
    constexpr Real unitRoundoff = std::numeric_limits<Real>::epsilon() / 2;
    return (n * unitRoundoff) / (1 - n * unitRoundoff);
}

// The largest float not above x, one ulp lower still: a box corner stored this
// way lies strictly outside the exact one (and its rounding error in Real).
inline float floatBelow(Real x) {
    float f = static_cast<float>(x);
    if (f > x) f = std::nextafter(f, -std::numeric_limits<float>::infinity());
    return std::nextafter(f, -std::numeric_limits<float>::infinity());
}
inline float floatAbove(Real x) {
    float f = static_cast<float>(x);
    if (f < x) f = std::nextafter(f, std::numeric_limits<float>::infinity());
    return std::nextafter(f, std::numeric_limits<float>::infinity());
}

// The next Real above t: bounds an inclusive search (t' <= t) with the
// strict one (t' < bound) that the intersection routines take.
inline Real nextUp(Real t) { return std::nextafter(t, std::numeric_limits<Real>::infinity()); }

}  // namespace raycast
