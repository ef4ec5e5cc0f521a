#pragma once
#include <memory>
#include <vector>

#include "raycast/scene/object3d.h"

namespace raycast {

class Group final : public Object3D {
public:
    explicit Group(std::vector<std::unique_ptr<Object3D>> objects) : objects_(std::move(objects)) {}
    bool intersect(const Ray& ray, Hit& hit) const override;
    void handOver(PrimitiveSink& sink) const override;
    const char* kind() const override { return "Group"; }

    const std::vector<std::unique_ptr<Object3D>>& objects() const { return objects_; }

private:
    std::vector<std::unique_ptr<Object3D>> objects_;
};

}  // namespace raycast
