#include "raycast/scene/camera.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace raycast {

PerspectiveCamera::PerspectiveCamera(const Vec3& center, const Vec3& direction, const Vec3& up, Real angleRadians,
                                     int width, int height)
    : center_(center),
      direction_(direction),
      up_(up),
      angle_(angleRadians),
      w_(normalize(direction)),
      h_(normalize(cross(w_, up))),
      u_(cross(h_, w_)),
      focal_(height / (2 * std::tan(angleRadians / 2))),
      width_(width),
      height_(height) {}

Vec3 PerspectiveCamera::through(Real x, Real y) const {
    const Real px = (x - Real(width_) / 2) / focal_;
    const Real py = (y - Real(height_) / 2) / focal_;
    return h_ * px + u_ * py + w_;
}

template <int N>
void PerspectiveCamera::generateRays(const Real (&x)[N], const Real (&y)[N], Ray (&rays)[N]) const {
    // Separate arrays, so that each loop is one vector operation per step
    // for a packet; one ray is the same code with N = 1.
    Real dx[N], dy[N], dz[N], squared[N];
    for (int k = 0; k < N; ++k) {
        const Vec3 d = through(x[k], y[k]);
        dx[k] = d.x;
        dy[k] = d.y;
        dz[k] = d.z;
        squared[k] = dx[k] * dx[k] + dy[k] * dy[k] + dz[k] * dz[k];
    }
    for (int k = 0; k < N; ++k) {
        const Real norm = std::sqrt(squared[k]);
        dx[k] /= norm;
        dy[k] /= norm;
        dz[k] /= norm;
    }
    for (int k = 0; k < N; ++k) {
        // normalize()'s own division where |d|^2 is in the normal range (the
        // same operations); it rescales elsewhere.
        if (squared[k] >= std::numeric_limits<Real>::min() && squared[k] <= std::numeric_limits<Real>::max())
            rays[k] = {center_, {dx[k], dy[k], dz[k]}};
        else
            rays[k] = {center_, normalize(through(x[k], y[k]))};
    }
}

Ray PerspectiveCamera::generateRay(Real x, Real y) const {
    const Real xs[1] = {x}, ys[1] = {y};
    Ray rays[1];
    generateRays(xs, ys, rays);
    return rays[0];
}

void PerspectiveCamera::generatePacket(const Real (&x)[kPacketSize], const Real (&y)[kPacketSize],
                                       RayPacket& packet) const {
    generateRays(x, y, packet.rays);
}

RayFrustum PerspectiveCamera::frustum(Real x0, Real y0, Real x1, Real y1) const {
    // A direction a h + b u + c w (c > 0) passes through the image-plane point
    // (a / c, b / c) in focal units, so each side is a linear inequality in
    // it. The rays' directions carry rounding (through(): a few products and
    // sums; an orthonormal basis only up to rounding), and so do the sides'
    // normals: a side's dot product with a ray's direction is off by at most
    // a few gamma(n) (1 + |edge|) (1 + |a / c| + |b / c|) (pbrt-v4's error
    // bounds, section 6.8); each side moves out by gamma(64) (1 + extent)^2,
    // well beyond that, where extent bounds every |edge| and point.
    const Real left = focalX(x0), right = focalX(x1), bottom = focalY(y0), top = focalY(y1);
    const Real pad = roundingPad(left, right, bottom, top);
    return {frame(), {left - pad, right + pad, bottom - pad, top + pad}};
}

Real PerspectiveCamera::roundingPad(Real left, Real right, Real bottom, Real top) {
    const Real extent = std::max(std::abs(left), std::abs(right)) + std::max(std::abs(bottom), std::abs(top));
    return gamma(64) * (1 + extent) * (1 + extent);
}

}  // namespace raycast
