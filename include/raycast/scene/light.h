#pragma once
#include "raycast/core/vec3.h"

namespace raycast {

// The course's two lights; neither casts shadows nor falls off with distance.
class Light {
public:
    explicit Light(const Vec3& color) : color_(color) {}
    virtual ~Light() = default;

    const Vec3& color() const { return color_; }
    // Unit vector from `point` toward the light.
    virtual Vec3 directionFrom(const Vec3& point) const = 0;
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
    const char* kind() const override { return "DirectionalLight"; }

private:
    Vec3 toLight_;
};

class PointLight final : public Light {
public:
    PointLight(const Vec3& position, const Vec3& color) : Light(color), position_(position) {}
    const char* kind() const override { return "PointLight"; }
    // A point exactly at the light has no direction to it; it gets no light.
    Vec3 directionFrom(const Vec3& point) const override {
        const Vec3 d = position_ - point;
        const Real len = length(d);
        return len > 0 ? d / len : Vec3{};
    }

private:
    Vec3 position_;
};

}  // namespace raycast
