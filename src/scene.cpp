#include "raycast/scene.h"

#include "raycast/mesh.h"
#include "raycast/transform.h"
#include "raycast/triangle.h"

namespace raycast {

PrimitiveCounts countPrimitives(const Object3D& root) {
    PrimitiveCounts counts;
    if (const auto* group = dynamic_cast<const Group*>(&root)) {
        for (const auto& child : group->objects()) {
            const PrimitiveCounts c = countPrimitives(*child);
            counts.objects += c.objects;
            counts.triangles += c.triangles;
        }
    } else if (const auto* transform = dynamic_cast<const Transform*>(&root)) {
        counts = countPrimitives(transform->child());
    } else {
        counts.objects = 1;
        if (const auto* mesh = dynamic_cast<const Mesh*>(&root)) counts.triangles = mesh->data().faces.size();
        if (dynamic_cast<const Triangle*>(&root)) counts.triangles = 1;
    }
    return counts;
}

}  // namespace raycast
