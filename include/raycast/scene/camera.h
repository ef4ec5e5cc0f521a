#pragma once
#include "raycast/core/frustum.h"
#include "raycast/core/ray_packet.h"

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
    // generateRay for every lane (x[k], y[k]): the same code (generateRays),
    // lane by lane in the vector unit, so the very same bits.
    void generatePacket(const Real (&x)[kPacketSize], const Real (&y)[kPacketSize], RayPacket& packet) const;

    // The region that holds every ray generateRay(x, y) makes for
    // x0 <= x <= x1, y0 <= y <= y1, rounding and all: the camera's frame and
    // the window of those image-plane points in focal units, moved out by a
    // bound on the rounding (its sides: the planes through the centre and the
    // window's edges, and the plane facing w).
    RayFrustum frustum(Real x0, Real y0, Real x1, Real y1) const;
    // The parts of frustum(): the image-plane point (x, y) in focal units,
    // and how far a window spanning [left, right] x [bottom, top] (focal
    // units) is moved out; the pad grows with the window's extent.
    Real focalX(Real x) const { return (x - Real(width_) / 2) / focal_; }
    Real focalY(Real y) const { return (y - Real(height_) / 2) / focal_; }
    static Real roundingPad(Real left, Real right, Real bottom, Real top);

    // The basis and focal length the rays are made of (camera.h's header).
    const Vec3& center() const { return center_; }
    const Vec3& w() const { return w_; }
    const Vec3& h() const { return h_; }
    const Vec3& u() const { return u_; }
    Real focal() const { return focal_; }
    PinholeFrame frame() const { return {center_, h_, u_, w_}; }

    int width() const { return width_; }
    int height() const { return height_; }

    // The same camera at another resolution, keeping its vertical field of
    // view: exactly the camera a scene file with that width and height makes.
    PerspectiveCamera withResolution(int width, int height) const {
        return PerspectiveCamera(center_, direction_, up_, angle_, width, height);
    }

private:
    // The rays through (x[k], y[k]), written once for one ray and for a packet.
    template <int N>
    void generateRays(const Real (&x)[N], const Real (&y)[N], Ray (&rays)[N]) const;
    // The unnormalized direction through (x, y).
    Vec3 through(Real x, Real y) const;

    Vec3 center_, direction_, up_;
    Real angle_;
    Vec3 w_, h_, u_;
    Real focal_;
    int width_, height_;
};

}  // namespace raycast
