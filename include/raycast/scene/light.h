#pragma once
#include "raycast/core/vec3.h"
#include "raycast/core/vec3_lanes.h"

namespace raycast {

// The course's two lights; neither casts shadows nor falls off with distance.
class Light {
public:
    explicit Light(const Vec3& color) : color_(color) {}
    virtual ~Light() = default;

    const Vec3& color() const { return color_; }
    // Unit vector from `point` toward the light: for one point, and for a
    // register of points (each lane's the bits of its own point's).
    virtual Vec3 directionFrom(const Vec3& point) const = 0;
    virtual Vec3Lanes directionFrom(const Vec3Lanes& points) const = 0;
    // The scene file's keyword for it.
    virtual const char* kind() const = 0;

private:
    Vec3 color_;
};

class DirectionalLight final : public Light {
public:
    // `direction` is where the light travels; the parser refuses a zero one.
    DirectionalLight(const Vec3& direction, const Vec3& color) : Light(color), toLight_(-normalize(direction)) {}
    Vec3 directionFrom(const Vec3&) const override { return toLight_; }
    Vec3Lanes directionFrom(const Vec3Lanes&) const override { return Vec3Lanes(toLight_); }
    const char* kind() const override { return "DirectionalLight"; }

private:
    Vec3 toLight_;
};

class PointLight final : public Light {
public:
    PointLight(const Vec3& position, const Vec3& color) : Light(color), position_(position) {}
    const char* kind() const override { return "PointLight"; }
    Vec3 directionFrom(const Vec3& point) const override { return towardLight(point); }
    Vec3Lanes directionFrom(const Vec3Lanes& points) const override { return towardLight(points); }

private:
    // d / |d| for d = position - point, by normalize(), which scales first
    // where d . d leaves the normal range (a light 1e154 away or 1e-162 near,
    // where the plain quotient is 0); a point exactly at the light has no
    // direction to it and gets no light.
    template <typename V>
    V towardLight(const V& point) const {
        const V d = V(position_) - point;
        const auto atLight = (d.x == 0) & (d.y == 0) & (d.z == 0);
        return select(atLight, V{}, normalize(d));
    }

    Vec3 position_;
};

}  // namespace raycast
