#include "raycast/scene/camera.h"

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

Ray PerspectiveCamera::generateRay(Real x, Real y) const {
    const Real px = (x - Real(width_) / 2) / focal_;
    const Real py = (y - Real(height_) / 2) / focal_;
    return {center_, normalize(h_ * px + u_ * py + w_)};
}

void PerspectiveCamera::generatePacket(const Real (&x)[kPacketSize], const Real (&y)[kPacketSize],
                                       RayPacket& packet) const {
    // Separate arrays, so that each loop is one vector operation per step.
    Real dx[kPacketSize], dy[kPacketSize], dz[kPacketSize], squared[kPacketSize];
    for (int k = 0; k < kPacketSize; ++k) {
        const Real px = (x[k] - Real(width_) / 2) / focal_;
        const Real py = (y[k] - Real(height_) / 2) / focal_;
        dx[k] = h_.x * px + u_.x * py + w_.x;
        dy[k] = h_.y * px + u_.y * py + w_.y;
        dz[k] = h_.z * px + u_.z * py + w_.z;
        squared[k] = dx[k] * dx[k] + dy[k] * dy[k] + dz[k] * dz[k];
    }
    for (int k = 0; k < kPacketSize; ++k) {
        const Real norm = std::sqrt(squared[k]);
        dx[k] /= norm;
        dy[k] /= norm;
        dz[k] /= norm;
    }
    for (int k = 0; k < kPacketSize; ++k) {
        // normalize() rescales where |d|^2 leaves the normal range: that lane as generateRay makes it.
        if (squared[k] >= std::numeric_limits<Real>::min() && squared[k] <= std::numeric_limits<Real>::max())
            packet.rays[k] = {center_, {dx[k], dy[k], dz[k]}};
        else
            packet.rays[k] = generateRay(x[k], y[k]);
    }
}

}  // namespace raycast
