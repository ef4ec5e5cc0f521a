#include "raycast/camera.h"

#include <cmath>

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

}  // namespace raycast
