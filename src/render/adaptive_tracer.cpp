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
    const Real scale = std::sqrt(n * std::sqrt(n));  // n^(3/4)
    const auto error = [n, scale](Real squared) { return std::sqrt(squared / (n - 1)) / scale; };
    return std::max({clampedHalfWidth(mean.x, error(squares.x)),
                     clampedHalfWidth(mean.y, error(squares.y)),
                     clampedHalfWidth(mean.z, error(squares.z))});
}

Vec3 clampedColour(const Vec3& c) { return {clamp01(c.x), clamp01(c.y), clamp01(c.z)}; }

Real contrastOfClamped(const Vec3& a, const Vec3& b) {
    return Real(255) * std::max({std::abs(a.x - b.x), std::abs(a.y - b.y), std::abs(a.z - b.z)});
}

}  // namespace raycast
