#include "render/adaptive_tracer.h"

#include <cmath>

namespace raycast {

namespace {

Real clamp01(Real v) { return std::clamp(v, Real(0), Real(1)); }

// Half the width, in levels, of [mean - error, mean + error] clamped to [0, 1].
Real clampedHalfWidth(Real mean, Real error) {
    return Real(255) * (clamp01(mean + error) - clamp01(mean - error)) / 2;
}

}  // namespace

Real PixelEstimate::errorLevels() const {
    if (count < 2) return 0;
    const Real n = count;
    const Real scale = std::pow(n, Real(0.75));
    const auto error = [n, scale](Real squared) { return std::sqrt(squared / (n - 1)) / scale; };
    return std::max({clampedHalfWidth(mean.x, error(squares.x)),
                     clampedHalfWidth(mean.y, error(squares.y)),
                     clampedHalfWidth(mean.z, error(squares.z))});
}

Real contrastLevels(const Vec3& a, const Vec3& b) {
    return Real(255) * std::max({std::abs(clamp01(a.x) - clamp01(b.x)), std::abs(clamp01(a.y) - clamp01(b.y)),
                                 std::abs(clamp01(a.z) - clamp01(b.z))});
}

}  // namespace raycast
