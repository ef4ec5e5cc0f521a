#pragma once
#include "raycast/ray.h"

namespace raycast {

// The course's pinhole camera. `angle` is the full vertical field of view.
// Basis: w = normalize(direction), h = normalize(cross(w, up)), u = cross(h, w);
// the image plane sits at distance f = height / (2 tan(angle / 2)) in pixels.
class PerspectiveCamera {
public:
    PerspectiveCamera(const Vec3& center, const Vec3& direction, const Vec3& up, Real angleRadians, int width,
                      int height);

    // The ray through image-plane point (x, y) in pixels, y = 0 the bottom row;
    // the course samples pixel (i, j) at exactly (i, j). Unit direction.
    Ray generateRay(Real x, Real y) const;

    int width() const { return width_; }
    int height() const { return height_; }

private:
    Vec3 center_, w_, h_, u_;
    Real focal_;
    int width_, height_;
};

}  // namespace raycast
