#pragma once
// Small helpers shared by the unit tests (this header is not itself a test:
// tests/CMakeLists.txt only globs unit/*.cpp).
#include <type_traits>

#include "check.h"
#include "raycast/core/vec3.h"

namespace unit {

using raycast::Real;

// Tolerances for comparisons against hand-derived values; looser when the
// project is built with RAYCAST_REAL=float.
inline constexpr bool kFloat = std::is_same_v<Real, float>;
inline constexpr double kTol = kFloat ? 2e-4 : 1e-9;
// A distance that is clearly outside a surface in Real, yet tiny.
inline constexpr Real kTiny = kFloat ? Real(1e-4) : Real(1e-9);

}  // namespace unit

// Componentwise CHECK_NEAR of two Vec3s.
#define CHECK_VEC_NEAR(a, b, tolerance)                  \
    do {                                                 \
        const raycast::Vec3 check_va = (a);              \
        const raycast::Vec3 check_vb = (b);              \
        CHECK_NEAR(check_va.x, check_vb.x, (tolerance)); \
        CHECK_NEAR(check_va.y, check_vb.y, (tolerance)); \
        CHECK_NEAR(check_va.z, check_vb.z, (tolerance)); \
    } while (0)
