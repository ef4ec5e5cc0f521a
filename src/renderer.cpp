#include "raycast/renderer.h"

namespace raycast {

Vec3 traceRay(const Scene& scene, const Ray& ray) {
    Hit hit;
    if (!scene.group->intersect(ray, hit)) return scene.background;
    const PhongMaterial& material = scene.materials[hit.material];
    const Vec3 point = ray.at(hit.t);
    const Vec3 toViewer = -normalize(ray.direction);
    Vec3 color;
    for (const auto& light : scene.lights)
        color += material.shade(hit.normal, light->directionFrom(point), toViewer, light->color());
    return color;
}

Image render(const Scene& scene) {
    const PerspectiveCamera& camera = scene.camera;
    Image image(camera.width(), camera.height());
    for (int j = 0; j < image.height; ++j)
        for (int i = 0; i < image.width; ++i) image.at(i, j) = traceRay(scene, camera.generateRay(i, j));
    return image;
}

}  // namespace raycast
